// Registers the PipeBench SPH styles with a LAMMPS instance (`plugin load`, LAMMPS_PLUGIN_PATH
// or the lammps.plugins entry point).
#include "compute_sph_wendland_atom.h"
#include "fix_sph_dem_couple.h"
#include "fix_sph_wendland_integrate.h"
#include "pair_sph_wendland.h"
#include "pluginapi.h"

using namespace LAMMPS_NS;

namespace {
// must equal the LAMMPS_VERSION of the wheel's build, or LAMMPS refuses the plugin
constexpr const char *LAMMPS_VERSION_STRING = "22 Jul 2025";

void *pair_creator(void *lmp)
{
  return new PairSPHWendland(static_cast<LAMMPS *>(lmp));
}

void *fix_creator(void *lmp, int narg, char **arg)
{
  return new FixSPHWendlandIntegrate(static_cast<LAMMPS *>(lmp), narg, arg);
}

void *couple_creator(void *lmp, int narg, char **arg)
{
  return new FixSPHDEMCouple(static_cast<LAMMPS *>(lmp), narg, arg);
}

void *compute_creator(void *lmp, int narg, char **arg)
{
  return new ComputeSPHWendlandAtom(static_cast<LAMMPS *>(lmp), narg, arg);
}

void register_style(lammpsplugin_regfunc reg, void *lmp, void *handle, const char *style, const char *name,
                    const char *info, pipebench_factory1 *c1, pipebench_factory2 *c2)
{
  lammpsplugin_t plugin;
  plugin.version = LAMMPS_VERSION_STRING;
  plugin.style = style;
  plugin.name = name;
  plugin.info = info;
  plugin.author = "PipeBench";
  if (c1) plugin.creator.v1 = c1;
  else plugin.creator.v2 = c2;
  plugin.handle = handle;
  (*reg)(&plugin, lmp);
}
}    // namespace

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto reg = reinterpret_cast<lammpsplugin_regfunc>(regfunc);
  register_style(reg, lmp, handle, "pair", "sph/wendland",
                 "Wendland C2 WCSPH: Tait EOS, density diffusion, Lo-Shao/HBP/SPS, DBC/mDBC", &pair_creator,
                 nullptr);
  register_style(reg, lmp, handle, "fix", "sph/wendland/integrate",
                 "kick-drift-kick SPH integrator with half-step density", nullptr, &fix_creator);
  register_style(reg, lmp, handle, "fix", "sph/dem/couple",
                 "unresolved SPH-DEM coupling: porosity, Di Felice drag, -grad P + div tau", nullptr,
                 &couple_creator);
  register_style(reg, lmp, handle, "compute", "sph/wendland/atom",
                 "per-atom density, pressure, effective viscosity, shear rate, Shepard sum", nullptr,
                 &compute_creator);
}
