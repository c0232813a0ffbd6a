// fix sph/wendland/integrate. Scheme per step of length dt, with a = f/m and D the rate of the
// pressure field (the density rho for WCSPH, the pressure esph for pair scheme edac):
//   v(n+1/2) = v(n) + dt/2 a(n);  vest = v(n) + dt a(n);  x(n+1) = x(n) + dt v(n+1/2)
//   half (default): rho(n+1/2) = rho(n) + dt/2 D(n);  forces and D at x(n+1), vest, rho(n+1/2);
//                   rho(n+1) = rho(n+1/2) + dt/2 D(n+1)
//   predict:        rho* = rho(n) + dt D(n);  forces and D at x(n+1), vest, rho*;
//                   rho(n+1) = rho(n) + dt/2 (D(n) + D(n+1))   (D(n) kept in the unused cv slot)
//   v(n+1) = v(n+1/2) + dt/2 a(n+1)
// vest predicts v(n+1) so the viscous term sees velocities at the force time. The half update
// lags the pressure of the force by dt/2, which amplifies a sound wave of frequency omega at
// omega^2 dt/4 (tests/test_sph_plugin.py, standing wave): the density diffusion must outweigh
// it. `predict` removes the lag. With scheme edac a transport velocity, where the pair has one,
// drifts the position by dt^2 ahat(n) on top (Adami et al. 2013: advection velocity v + dt ahat);
// with scheme deltaplus the particle moves with v + du(n), the pair's shifting velocity.
// hold_volume D: in a closed domain (periodic with walls) the fluid's mean density is its mass
// over its volume, but continuity does not conserve sum m / rho, and nothing restores a uniform
// drift of it (SPH-DEM: the porous continuity, README "SPH-DEM pipe adapter"); after each step
// rho is scaled by one factor over the group so that sum m eps / rho = sum m / (rho0 (1 + D))
// (eps the pair's porosity, 1 without): the mean true density held at rho0 (1 + D), a background
// pressure of about rho0 c0^2 D, and the density differences left alone.
#include "fix_sph_wendland_integrate.h"

#include "atom.h"
#include "error.h"
#include "force.h"
#include "pair_sph_wendland.h"
#include "update.h"
#include "utils.h"

#include <mpi.h>

#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

FixSPHWendlandIntegrate::FixSPHWendlandIntegrate(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), dtv(0.0), dtf(0.0), last_scale(0.0), density_only(0), predict(0), edac(0),
    hold_volume(0), ieps(-1), rho0(0.0), offset(0.0), pair(nullptr)
{
  for (int iarg = 3; iarg < narg; iarg++) {
    if (strcmp(arg[iarg], "density_only") == 0) density_only = 1;
    else if (strcmp(arg[iarg], "predict") == 0) predict = 1;
    else if (strcmp(arg[iarg], "hold_volume") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Illegal fix sph/wendland/integrate hold_volume: needs a value");
      hold_volume = 1;
      offset = utils::numeric(FLERR, arg[++iarg], false, lmp);
      if (!(offset >= 0.0 && offset <= 0.01))
        error->all(FLERR, "fix sph/wendland/integrate hold_volume {} must be between 0 and 0.01", offset);
    } else
      error->all(FLERR,
                 "Illegal fix sph/wendland/integrate keyword {}: use density_only, predict or hold_volume D",
                 arg[iarg]);
  }
  if (hold_volume && density_only)
    error->all(FLERR,
               "fix sph/wendland/integrate hold_volume is for fluid particles, not density_only walls");
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  if (!atom->rho_flag || !atom->vest_flag)
    error->all(FLERR, "fix sph/wendland/integrate needs atom_style sph (alone or in hybrid)");
  if (predict && !atom->cv_flag)
    error->all(FLERR, "fix sph/wendland/integrate predict needs the per-atom cv of atom_style sph");
  time_integrate = density_only ? 0 : 1;
}

int FixSPHWendlandIntegrate::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE;
}

void FixSPHWendlandIntegrate::init()
{
  reset_dt();
  pair = dynamic_cast<PairSPHWendland *>(force->pair_match("sph/wendland", 1));
  edac = pair && pair->edac();
  if (edac && density_only)
    error->all(FLERR, "fix sph/wendland/integrate density_only has no use with scheme edac");
  if (hold_volume) {
    if (!pair || edac)
      error->all(FLERR,
                 "fix sph/wendland/integrate hold_volume needs pair sph/wendland with the WCSPH density "
                 "(not scheme edac, whose density is a summation)");
    rho0 = pair->reference_density();
    ieps = -1;
    if (pair->porous()) {
      int flag = 0, cols = 0;
      ieps = atom->find_custom("sph_eps", flag, cols);
    }
  }
}

void FixSPHWendlandIntegrate::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

void FixSPHWendlandIntegrate::initial_integrate(int)
{
  double **x = atom->x, **v = atom->v, **f = atom->f, **vest = atom->vest;
  double *field = edac ? atom->esph : atom->rho, *rate = edac ? atom->desph : atom->drho;
  double *kept = atom->cv;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double **ahat = edac ? pair->transport_acceleration() : nullptr;
  double **dshift = pair ? pair->shifting_velocity() : nullptr;
  const double shift = dtv * dtv;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (predict) {
      kept[i] = rate[i];
      field[i] += dtv * rate[i];
    } else field[i] += 0.5 * dtv * rate[i];
    if (density_only) {
      for (int k = 0; k < 3; k++) vest[i][k] = v[i][k];
      continue;
    }
    const double m = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
    const double s = dtf / m;
    for (int k = 0; k < 3; k++) {
      vest[i][k] = v[i][k] + 2.0 * s * f[i][k];
      v[i][k] += s * f[i][k];
      x[i][k] += dtv * v[i][k];
    }
    if (ahat)
      for (int k = 0; k < 3; k++) x[i][k] += shift * ahat[i][k];
    if (dshift)
      for (int k = 0; k < 3; k++) x[i][k] += dtv * dshift[i][k];
  }
}

void FixSPHWendlandIntegrate::final_integrate()
{
  double **v = atom->v, **f = atom->f;
  double *field = edac ? atom->esph : atom->rho, *rate = edac ? atom->desph : atom->drho;
  const double *kept = atom->cv;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    field[i] += 0.5 * dtv * (predict ? rate[i] - kept[i] : rate[i]);
    if (density_only) continue;
    const double m = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
    const double s = dtf / m;
    for (int k = 0; k < 3; k++) v[i][k] += s * f[i][k];
  }
  if (hold_volume) hold_fluid_volume();
}

void FixSPHWendlandIntegrate::hold_fluid_volume()
{
  double *rho = atom->rho;
  const double *eps = ieps >= 0 ? atom->dvector[ieps] : nullptr;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  double local[2] = {0.0, 0.0}, sum[2] = {0.0, 0.0};    // sum m eps / rho, sum m
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double m = atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
    local[0] += m * (eps ? eps[i] : 1.0) / rho[i];
    local[1] += m;
  }
  MPI_Allreduce(local, sum, 2, MPI_DOUBLE, MPI_SUM, world);
  if (sum[1] <= 0.0) return;
  const double scale = sum[0] * rho0 * (1.0 + offset) / sum[1];
  last_scale = scale - 1.0;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) rho[i] *= scale;
}

double FixSPHWendlandIntegrate::compute_scalar()
{
  return last_scale;
}
