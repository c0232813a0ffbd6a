// fix sph/dem/couple: see fix_sph_dem_couple.h and solver_adapters/lammps/README.md.
#include "fix_sph_dem_couple.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_sph_wendland.h"
#include "update.h"
#include "utils.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr double W3D = 21.0 / (16.0 * M_PI);    // Wendland C2, 3D, support 2h

double wendland1(double q)
{
  if (q >= 2.0) return 0.0;
  const double u = 1.0 - 0.5 * q;
  return W3D * u * u * u * u * (2.0 * q + 1.0);
}

// kappa = int int W(x) W(y) / |x - y| dx dy for h = 1: the W-weighted mean of the Stokes
// velocity that a force F spread as F W(y) drives is kappa F / (6 pi mu h) (isotropic Oseen
// tensor (4/3) / (8 pi mu r) = 1 / (6 pi mu r)). Radial quadrature of the potential of W.
double self_interaction()
{
  const int n = 20000;
  const double dr = 2.0 / n;
  std::vector<double> inner(n + 1, 0.0), outer(n + 1, 0.0);
  // inner(r) = int_0^r W s^2 ds, outer(r) = int_r^2 W s ds (trapezoid)
  for (int k = 1; k <= n; k++) {
    const double a = (k - 1) * dr, b = k * dr;
    inner[k] = inner[k - 1] + 0.5 * dr * (wendland1(a) * a * a + wendland1(b) * b * b);
  }
  for (int k = n - 1; k >= 0; k--) {
    const double a = k * dr, b = (k + 1) * dr;
    outer[k] = outer[k + 1] + 0.5 * dr * (wendland1(a) * a + wendland1(b) * b);
  }
  double kappa = 0.0;
  for (int k = 1; k <= n; k++) {
    const double r = k * dr;
    const double phi = 4.0 * M_PI * (inner[k] / r + outer[k]);
    kappa += (k == n ? 0.5 : 1.0) * dr * wendland1(r) * phi * 4.0 * M_PI * r * r;
  }
  return kappa;
}

// g(k, R) = int_{-1}^{1} (1 - c^2) / (k^2 + c^2 R^2) dc, the angular part of the Oseen
// response along a force parallel to the stream (R = 0: the Stokes 4 / (3 k^2)).
double oseen_angular(double k, double re)
{
  const double x = re / k;    // 1 / a, a = k / R
  if (x < 1e-2) return 4.0 / (3.0 * k * k) * (1.0 - x * x / 5.0 + 3.0 * x * x * x * x / 35.0);
  const double a = k / re;
  return 2.0 / (re * re) * ((1.0 + a * a) * std::atan(x) / a - 1.0);
}

// Composite Simpson weights on n + 1 (n even) equal steps h.
double simpson_weight(int i, int n, double h)
{
  return h / 3.0 * ((i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0));
}

// What(k) = int W1(r) sin(kr) / (kr) 4 pi r^2 dr, the transform of the unit-hc kernel.
double kernel_transform(double k)
{
  const int nr = 2000;
  const double dr = 2.0 / nr;
  double what = 0.0;
  for (int j = 1; j <= nr; j++) {
    const double r = j * dr, kr = k * r;
    const double sinc = kr < 1e-4 ? 1.0 - kr * kr / 6.0 : std::sin(kr) / kr;
    what += simpson_weight(j, nr, dr) * wendland1(r) * sinc * 4.0 * M_PI * r * r;
  }
  return what;
}

// The log-k grid of the Oseen integrals (k in units of 1 / hc, 1e-8 to 100) and its weights
// What(k)^2 k^3 / (4 pi^2) x Simpson's in log k (d k = k d t).
constexpr int NK = 2000;
void log_k_grid(std::vector<double> &k, std::vector<double> &w2k3)
{
  const double t0 = std::log(1e-8), t1 = std::log(100.0), dt = (t1 - t0) / NK;
  k.resize(NK + 1);
  w2k3.resize(NK + 1);
  for (int i = 0; i <= NK; i++) {
    k[i] = std::exp(t0 + i * dt);
    const double what = kernel_transform(k[i]);
    w2k3[i] = simpson_weight(i, NK, dt) * what * what * k[i] * k[i] * k[i] / (4.0 * M_PI * M_PI);
  }
}

// The Percus-Yevick structure factor of hard spheres at volume fraction eta and q = k d:
// S = 1 / (1 - n c(q)), n c(q) = 24 eta int_0^1 c(x) x^2 sin(qx) / (qx) dx with the direct
// correlation c(x) = -l1 - 6 eta l2 x - (eta / 2) l1 x^3 inside the sphere (Wertheim 1963).
// The moments J_n = int_0^1 x^n sin(qx) / (qx) dx by their series below q = 2 (the closed
// forms cancel there), else in closed form.
double py_structure(double q, double eta)
{
  const double l1 = (1.0 + 2.0 * eta) * (1.0 + 2.0 * eta) / std::pow(1.0 - eta, 4);
  const double l2 = -(1.0 + 0.5 * eta) * (1.0 + 0.5 * eta) / std::pow(1.0 - eta, 4);
  double j2 = 0.0, j3 = 0.0, j5 = 0.0;
  if (q < 2.0) {
    double t = 1.0;    // (-1)^m q^2m / (2m + 1)!
    for (int m = 0; m < 24; m++) {
      j2 += t / (2 * m + 3);
      j3 += t / (2 * m + 4);
      j5 += t / (2 * m + 6);
      t *= -q * q / ((2 * m + 2) * (2 * m + 3));
    }
  } else {
    const double sn = std::sin(q), cs = std::cos(q), q2 = q * q;
    j2 = (sn - q * cs) / (q2 * q);
    j3 = (2.0 * q * sn - (q2 - 2.0) * cs - 2.0) / (q2 * q2);
    j5 = ((4.0 * q2 * q - 24.0 * q) * sn - (q2 * q2 - 12.0 * q2 + 24.0) * cs + 24.0) / (q2 * q2 * q2);
  }
  const double nc = 24.0 * eta * (-l1 * j2 - 6.0 * eta * l2 * j3 - 0.5 * eta * l1 * j5);
  return 1.0 / (1.0 - nc);
}
}    // namespace

// The Oseen-regularised mobility: a force F spread as F W(y, hc) in a stream of slip U drives
// the W-weighted mean disturbance u = F / (mu hc) (1 / 4 pi^2) int k^2 What(k)^2 g(k, Re_h) dk
// along F (Oseen's linearisation about the slip, Re_h = U hc / nu, What the transform of the
// unit kernel), which is kappa / (6 pi) at Re_h = 0; phi(Re_h) = u(Re_h) / u(0) is tabulated in
// log Re_h. Returns 6 pi u(0), the Fourier-space kappa, to check against self_interaction().
double FixSPHDEMCouple::oseen_table()
{
  std::vector<double> k, w2k3;
  log_k_grid(k, w2k3);
  auto u = [&](double re) {
    double s = 0.0;
    for (int i = 0; i <= NK; i++)
      s += w2k3[i] * (re > 0.0 ? oseen_angular(k[i], re) : 4.0 / (3.0 * k[i] * k[i]));
    return s;
  };
  const double u0 = u(0.0);
  u0_table = u0;
  phi.resize(PHI_N + 1);
  for (int i = 0; i <= PHI_N; i++) phi[i] = u(std::exp(phi_lo + i * (phi_hi - phi_lo) / PHI_N)) / u0;
  return 6.0 * M_PI * u0;
}

// phi(Re_h), interpolated linearly in log Re_h; below the table linearly in Re_h from phi(0) = 1,
// above it as the Oseen far limit phi ~ 1 / Re_h.
double FixSPHDEMCouple::oseen_factor(double re) const
{
  const double lo = std::exp(phi_lo), hi = std::exp(phi_hi);
  if (re <= lo) return 1.0 + (phi[0] - 1.0) * re / lo;
  if (re >= hi) return phi[PHI_N] * hi / re;
  const double s = (std::log(re) - phi_lo) / (phi_hi - phi_lo) * PHI_N;
  const int i = std::min(PHI_N - 1, static_cast<int>(s));
  return phi[i] + (phi[i + 1] - phi[i]) * (s - i);
}

// The suspension's mean disturbance over the lone sphere's Stokes one, u_S(phi, Re_h) / u0 with
// u_S = (1 / 4 pi^2) int k^2 What(k)^2 S(k d / hc, phi) g(k, Re_h) dk, on the solid fractions
// 0, 0.01 .. 0.55 and the Re_h points of the Oseen table (phi = 0 is that table).
void FixSPHDEMCouple::suspension_table(double d)
{
  std::vector<double> k, w2k3, s(NK + 1);
  log_k_grid(k, w2k3);
  psi.assign(static_cast<size_t>(PSI_N + 1) * (PHI_N + 1), 0.0);
  for (int a = 0; a <= PSI_N; a++) {
    const double solid = 0.01 * a;
    for (int i = 0; i <= NK; i++) s[i] = w2k3[i] * py_structure(k[i] * d / hc, solid);
    for (int j = 0; j <= PHI_N; j++) {
      const double re = std::exp(phi_lo + j * (phi_hi - phi_lo) / PHI_N);
      double u = 0.0;
      for (int i = 0; i <= NK; i++) u += s[i] * oseen_angular(k[i], re);
      psi[static_cast<size_t>(a) * (PHI_N + 1) + j] = u / u0_table;
    }
  }
  psi_d = d;
}

// u_S / u0 at solid fraction `solid` (clamped to the table) and Re_h, bilinear in solid fraction
// and log Re_h; below and above the Re_h table it scales as the Oseen factor does.
double FixSPHDEMCouple::suspension_factor(double solid, double re) const
{
  const double sa = std::min(static_cast<double>(PSI_N), std::max(0.0, solid / 0.01));
  const int a = std::min(PSI_N - 1, static_cast<int>(sa));
  const double ta = sa - a;
  const double lo = std::exp(phi_lo), hi = std::exp(phi_hi);
  const double rc = std::min(hi, std::max(lo, re));
  const double s = (std::log(rc) - phi_lo) / (phi_hi - phi_lo) * PHI_N;
  const int i = std::min(PHI_N - 1, static_cast<int>(s));
  const double t = s - i;
  auto at = [&](int aa) {
    const double *row = &psi[static_cast<size_t>(aa) * (PHI_N + 1)];
    return row[i] + (row[i + 1] - row[i]) * t;
  };
  const double tab = at(a) + (at(a + 1) - at(a)) * ta;
  return tab * oseen_factor(re) / oseen_factor(rc);
}

// The part of the coupling kernel's volume inside the cylinder r < cyl.r, as a function of the
// distance rho of its centre from the axis: the projected kernel K(s) = int W(sqrt(t^2 + s^2)) dt
// over the axial coordinate, times the angle of the circle of radius s about the centre that
// lies inside the disc, integrated over s (Simpson in t and in s). Tabulated on WALL_N + 1
// points from wall_lo = cyl.r - 2 hc to cyl.r; the unit-normalised kernel must give 1 at
// wall_lo (checked).
void FixSPHDEMCouple::wall_table()
{
  const int ns = 4000, nt = 400;
  const double ds = cut / ns;
  std::vector<double> proj(ns + 1, 0.0);
  for (int j = 0; j <= ns; j++) {
    const double s = j * ds, tmax = std::sqrt(std::max(0.0, cut * cut - s * s)), dt = tmax / nt;
    double k = 0.0;
    for (int i = 0; i <= nt; i++) {
      const double t = i * dt;
      k += simpson_weight(i, nt, dt) * w(std::sqrt(t * t + s * s));
    }
    proj[j] = 2.0 * k;
  }
  wall_lo = cyl.r - cut;
  auto fraction = [&](double rho) {
    double f = 0.0;
    for (int j = 1; j <= ns; j++) {
      const double s = j * ds;
      const double c = (cyl.r * cyl.r - rho * rho - s * s) / (2.0 * rho * s);
      const double angle = 2.0 * M_PI - 2.0 * std::acos(std::min(1.0, std::max(-1.0, c)));
      f += simpson_weight(j, ns, ds) * proj[j] * angle * s;
    }
    return f;
  };
  wall_frac.resize(WALL_N + 1);
  for (int i = 0; i <= WALL_N; i++) wall_frac[i] = fraction(wall_lo + i * cut / WALL_N);
  if (std::fabs(wall_frac[0] - 1.0) > 1e-6)
    error->all(FLERR, "fix sph/dem/couple: the wall table's kernel integral is {}, not 1", wall_frac[0]);
}

// The kernel's part inside the cylinder at point p: 1 in the core, the table near the wall,
// and the table's value at the wall for a point beyond it.
bool FixSPHDEMCouple::image_of(const double *p, double img[3], double &scale) const
{
  const int a = (cyl.axis + 1) % 3, b = (cyl.axis + 2) % 3;
  const double da = p[a] - cyl.c[0], db = p[b] - cyl.c[1], rho = std::hypot(da, db);
  if (rho <= cyl.r - cut || rho >= cyl.r) return false;    // beyond the wall (a periodic copy): none
  const double k = (2.0 * cyl.r - rho) / rho;
  img[cyl.axis] = p[cyl.axis];
  img[a] = cyl.c[0] + da * k;
  img[b] = cyl.c[1] + db * k;
  scale = k;
  return true;
}

double FixSPHDEMCouple::inside_fraction(const double *p) const
{
  if (wall_correction != WALL_RENORMALISE) return 1.0;
  const double rho = cyl.radius(p);
  if (rho <= wall_lo) return 1.0;
  const double u = std::min(static_cast<double>(WALL_N), (rho - wall_lo) / cut * WALL_N);
  const int i = std::min(WALL_N - 1, static_cast<int>(u));
  return wall_frac[i] + (wall_frac[i + 1] - wall_frac[i]) * (u - i);
}

FixSPHDEMCouple::FixSPHDEMCouple(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fluid_bit(0), solid_bit(0), self_correction(SUSPENSION), hc(0.0), rho_f(0.0),
    eps_min(0.2), cut(0.0), alpha(0.0), kappa(0.0), u0_table(0.0), phi_lo(std::log(1e-3)),
    phi_hi(std::log(1e4)), psi_d(0.0), wall_correction(WALL_NONE), wall_lo(0.0), ieps(-1), ideps(-1),
    stage(FWD_EPS), nmax(0), pair(nullptr), fdens(nullptr), fmu(nullptr), fvol(nullptr), react(nullptr), out{}
{
  auto need = [&](int iarg, const char *kw) {
    if (iarg + 1 >= narg) error->all(FLERR, "Illegal fix sph/dem/couple {}: missing value", kw);
  };
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string kw = arg[iarg];
    need(iarg, arg[iarg]);
    if (kw == "wall_cylinder") {
      cyl.parse(lmp, "fix sph/dem/couple", narg, arg, iarg);
      iarg += 3;
    } else if (kw == "wall_correction") {
      const std::string v = arg[iarg + 1];
      if (v == "none") wall_correction = WALL_NONE;
      else if (v == "renormalise") wall_correction = WALL_RENORMALISE;
      else if (v == "mirror") wall_correction = WALL_MIRROR;
      else
        error->all(FLERR, "fix sph/dem/couple wall_correction must be none, renormalise or mirror, got {}",
                   v);
    } else if (kw == "fluid" || kw == "solid") {
      const int g = group->find(arg[iarg + 1]);
      if (g < 0) error->all(FLERR, "fix sph/dem/couple {}: no group {}", kw, arg[iarg + 1]);
      (kw == "fluid" ? fluid_bit : solid_bit) = group->bitmask[g];
    } else if (kw == "hc") hc = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "rho_f") rho_f = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "eps_min") eps_min = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "self_correction") {
      const std::string v = arg[iarg + 1];
      if (v == "own" || v == "yes") self_correction = OWN;
      else if (v == "suspension") self_correction = SUSPENSION;
      else if (v == "no") self_correction = NONE;
      else
        error->all(FLERR,
                   "fix sph/dem/couple self_correction must be suspension, own, yes (= own) or no, got {}",
                   v);
    } else error->all(FLERR, "Illegal fix sph/dem/couple keyword {}", kw);
  }
  if (!fluid_bit || !solid_bit) error->all(FLERR, "fix sph/dem/couple needs fluid GROUP and solid GROUP");
  if (fluid_bit == solid_bit)
    error->all(FLERR, "fix sph/dem/couple: fluid and solid must be different groups");
  if (hc <= 0.0) error->all(FLERR, "fix sph/dem/couple needs hc > 0, got {}", hc);
  if (rho_f <= 0.0) error->all(FLERR, "fix sph/dem/couple needs rho_f > 0, got {}", rho_f);
  if (eps_min <= 0.0 || eps_min >= 1.0)
    error->all(FLERR, "fix sph/dem/couple needs 0 < eps_min < 1, got {}", eps_min);
  if (wall_correction != WALL_NONE && cyl.axis < 0)
    error->all(FLERR, "fix sph/dem/couple wall_correction {} needs wall_cylinder x|y|z C1 C2 R",
               wall_correction == WALL_MIRROR ? "mirror" : "renormalise");
  if (wall_correction != WALL_NONE && cyl.r <= 2.0 * hc)
    error->all(FLERR,
               "fix sph/dem/couple wall_correction needs a wall_cylinder radius above the "
               "support 2 hc = {}, got {}",
               2.0 * hc, cyl.r);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->rho_flag)
    error->all(FLERR, "fix sph/dem/couple needs atom_style hybrid sph sphere");
  cut = 2.0 * hc;
  alpha = W3D / (hc * hc * hc);
  kappa = self_interaction();
  if (wall_correction == WALL_RENORMALISE) wall_table();
  // the Fourier-space Stokes limit of the Oseen table must be the radial kappa
  const double kappa_fourier = oseen_table();
  if (std::fabs(kappa_fourier - kappa) > 1e-6 * kappa)
    error->all(FLERR, "fix sph/dem/couple: Oseen table kappa {} differs from the radial kappa {}",
               kappa_fourier, kappa);
  comm_forward = 5;
  comm_reverse = 3;
  vector_flag = 1;
  size_vector = 8;
  // per-atom (3 columns): the coupling force on each sphere, the reaction on each fluid particle
  peratom_flag = 1;
  size_peratom_cols = 3;
  peratom_freq = 1;
  extvector = 0;
  global_freq = 1;
}

FixSPHDEMCouple::~FixSPHDEMCouple()
{
  memory->destroy(fdens);
  memory->destroy(fmu);
  memory->destroy(fvol);
  memory->destroy(react);
}

int FixSPHDEMCouple::setmask()
{
  return PRE_FORCE | POST_FORCE;
}

void FixSPHDEMCouple::init()
{
  pair = dynamic_cast<PairSPHWendland *>(force->pair_match("sph/wendland", 1));
  if (!pair || !pair->porous())
    error->all(FLERR, "fix sph/dem/couple needs pair sph/wendland with porosity yes (alone or in hybrid)");
  int flag, cols;
  ieps = atom->find_custom("sph_eps", flag, cols);
  if (ieps < 0 || flag != 1 || cols != 0)
    error->all(FLERR,
               "fix sph/dem/couple needs per-atom double d_sph_eps (fix property/atom d_sph_eps ghost yes)");
  ideps = atom->find_custom("sph_deps", flag, cols);
  if (ideps >= 0 && (flag != 1 || cols != 0))
    error->all(FLERR, "fix sph/dem/couple: custom sph_deps must be a per-atom double d_sph_deps");
  // it reads the pair's force on the fluid: no fix may have added to it before
  for (int k = 0; k < modify->nfix && modify->fix[k] != this; k++)
    if (modify->fmask[k] & POST_FORCE)
      error->all(FLERR, "fix sph/dem/couple must be defined before fix {} ({}), which adds a force",
                 modify->fix[k]->id, modify->fix[k]->style);
  const double need = cut + neighbor->skin;
  if (comm->get_comm_cutoff() < need)
    error->all(FLERR, "fix sph/dem/couple needs ghost atoms within 2 hc + skin = {}: comm_modify cutoff {}",
               need, need);
  if (self_correction == SUSPENSION) {
    // the structure factor is that of spheres of one diameter
    double dlo = std::numeric_limits<double>::max(), dhi = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & solid_bit) {
        dlo = std::min(dlo, 2.0 * atom->radius[i]);
        dhi = std::max(dhi, 2.0 * atom->radius[i]);
      }
    double loc[2] = {-dlo, dhi}, glob[2];
    MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, world);
    dlo = -glob[0];
    dhi = glob[1];
    if (dhi <= 0.0)
      error->all(FLERR, "fix sph/dem/couple self_correction suspension: the solid group has no sphere");
    if (dhi - dlo > 1e-9 * dhi)
      error->all(FLERR,
                 "fix sph/dem/couple self_correction suspension needs spheres of one diameter, got {} to {}",
                 dlo, dhi);
    if (psi_d != dhi) suspension_table(dhi);
    // the series of py_structure at q = 0 must give the closed-form PY compressibility
    for (double eta : {0.1, 0.3}) {
      const double s0 = py_structure(0.0, eta), exact = std::pow(1.0 - eta, 4) / std::pow(1.0 + 2.0 * eta, 2);
      if (std::fabs(s0 - exact) > 1e-12)
        error->all(FLERR, "fix sph/dem/couple: PY S(0) {} at {} differs from {}", s0, eta, exact);
    }
  }
  if (comm->me == 0) {
    static const char *names[] = {"no", "own", "suspension"};
    utils::logmesg(
        lmp,
        "sph/dem/couple: hc {:.8g} support {:.8g} self_correction {} kappa {:.12g} kappa_fourier {:.12g} "
        "oseen phi(Re_h 0.1 1 10 100) {:.10g} {:.10g} {:.10g} {:.10g}\n",
        hc, cut, names[self_correction], kappa, 6.0 * M_PI * u0_table, oseen_factor(0.1), oseen_factor(1.0),
        oseen_factor(10.0), oseen_factor(100.0));
    if (wall_correction == WALL_MIRROR)
      utils::logmesg(lmp, "sph/dem/couple: wall_correction mirror cylinder radius {:.8g}\n", cyl.r);
    if (wall_correction == WALL_RENORMALISE) {
      // the table's last point is the wall, its point 3/4 lies 0.5 hc inside (support 2 hc)
      utils::logmesg(lmp,
                     "sph/dem/couple: wall_correction renormalise cylinder radius {:.8g} kernel inside at "
                     "the wall {:.10g} at 0.5 hc from it {:.10g}\n",
                     cyl.r, wall_frac[WALL_N], wall_frac[3 * WALL_N / 4]);
    }
    if (self_correction == SUSPENSION)
      utils::logmesg(lmp,
                     "sph/dem/couple: suspension d/hc {:.10g} u_S/u0 at Re_h 0.001 for solid 0.1 0.3 "
                     "{:.10g} {:.10g} at Re_h 1 {:.10g} {:.10g}\n",
                     psi_d / hc, suspension_factor(0.1, 1e-3), suspension_factor(0.3, 1e-3),
                     suspension_factor(0.1, 1.0), suspension_factor(0.3, 1.0));
  }
}

// the rate of eps keeps its last step's value over a new run's setup: the positions have not
// moved since (it is 0 before the first step, as property/atom starts it)
void FixSPHDEMCouple::setup_pre_force(int)
{
  porosity(false);
}

void FixSPHDEMCouple::setup(int vflag)
{
  post_force(vflag);
}

double FixSPHDEMCouple::w(double r) const
{
  return alpha / W3D * wendland1(r / hc);
}

void FixSPHDEMCouple::grow()
{
  if (atom->nmax <= nmax) return;
  nmax = atom->nmax;
  memory->destroy(fdens);
  memory->destroy(fmu);
  memory->destroy(fvol);
  memory->destroy(react);
  memory->create(fdens, nmax, 3, "sph/dem/couple:fdens");
  memory->create(fmu, nmax, "sph/dem/couple:fmu");
  memory->create(fvol, nmax, "sph/dem/couple:fvol");
  memory->create(react, nmax, 3, "sph/dem/couple:react");
  array_atom = react;
}

/* ---------------------------------------------------------------------- */

void FixSPHDEMCouple::bounds(double *lo, double *hi) const
{
  double **x = atom->x;
  const int nall = atom->nlocal + atom->nghost;
  for (int k = 0; k < 3; k++) {
    lo[k] = std::numeric_limits<double>::max();
    hi[k] = -lo[k];
  }
  for (int i = 0; i < nall; i++)
    for (int k = 0; k < 3; k++) {
      lo[k] = std::min(lo[k], x[i][k]);
      hi[k] = std::max(hi[k], x[i][k]);
    }
}

void FixSPHDEMCouple::Cells::build(double **x, int nall, const int *mask, int bit, double cell, double *blo,
                                   double *bhi)
{
  size = cell;
  long total = 1;
  for (int k = 0; k < 3; k++) {
    lo[k] = blo[k];
    n[k] = std::max(1, static_cast<int>((bhi[k] - blo[k]) / cell) + 1);
    total *= n[k];
  }
  head.assign(total, -1);
  next.assign(nall, -1);
  int d[3];
  for (int i = 0; i < nall; i++) {
    if (!(mask[i] & bit)) continue;
    const int c = index(x[i], d);
    next[i] = head[c];
    head[c] = i;
  }
}

int FixSPHDEMCouple::Cells::index(const double *p, int d[3]) const
{
  for (int k = 0; k < 3; k++) d[k] = std::min(n[k] - 1, std::max(0, static_cast<int>((p[k] - lo[k]) / size)));
  return (d[2] * n[1] + d[1]) * n[0] + d[0];
}

// visit every atom of cells within one cell of point p
template <class Fn>
static void near(const FixSPHDEMCouple *, const double *p, const int *n, const double *lo, double size,
                 const std::vector<int> &head, const std::vector<int> &next, Fn fn)
{
  int d[3];
  for (int k = 0; k < 3; k++) d[k] = std::min(n[k] - 1, std::max(0, static_cast<int>((p[k] - lo[k]) / size)));
  for (int cz = std::max(0, d[2] - 1); cz <= std::min(n[2] - 1, d[2] + 1); cz++)
    for (int cy = std::max(0, d[1] - 1); cy <= std::min(n[1] - 1, d[1] + 1); cy++)
      for (int cx = std::max(0, d[0] - 1); cx <= std::min(n[0] - 1, d[0] + 1); cx++)
        for (int j = head[(cz * n[1] + cy) * n[0] + cx]; j >= 0; j = next[j]) fn(j);
}

void FixSPHDEMCouple::porosity(bool rate)
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  double *eps = atom->dvector[ieps];
  double lo[3], hi[3];
  bounds(lo, hi);
  solid_cells.build(x, nall, mask, solid_bit, cut, lo, hi);
  const bool mirror = wall_correction == WALL_MIRROR;
  if (mirror) {
    img_x.clear();
    img_v.clear();
    for (int p = 0; p < nall; p++) {
      double im[3], k;
      if (!(mask[p] & solid_bit) || !image_of(x[p], im, k)) continue;
      img_x.insert(img_x.end(), im, im + 3);
      img_v.push_back(4.0 / 3.0 * M_PI * radius[p] * radius[p] * radius[p] * k);
    }
    img_rows.resize(img_v.size());
    for (size_t n = 0; n < img_v.size(); n++) img_rows[n] = &img_x[3 * n];
    const std::vector<int> all(img_v.size(), 1);
    image_cells.build(img_rows.data(), static_cast<int>(img_v.size()), all.data(), 1, cut, lo, hi);
  }
  const double cutsq = cut * cut;
  double emin = 1.0, emax = 0.0, clamped = 0.0;
  double *deps = ideps >= 0 ? atom->dvector[ideps] : nullptr;
  const double inv_dt = 1.0 / update->dt;
  for (int i = 0; i < nall; i++)
    if (i >= nlocal || !(mask[i] & fluid_bit)) eps[i] = 1.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluid_bit)) continue;
    double solid = 0.0;
    near(this, x[i], solid_cells.n, solid_cells.lo, solid_cells.size, solid_cells.head, solid_cells.next,
         [&](int p) {
           double rsq = 0.0;
           for (int k = 0; k < 3; k++) rsq += (x[i][k] - x[p][k]) * (x[i][k] - x[p][k]);
           if (rsq >= cutsq) return;
           const double r3 = radius[p] * radius[p] * radius[p];
           solid += 4.0 / 3.0 * M_PI * r3 * w(std::sqrt(rsq));
         });
    if (mirror && !img_v.empty())
      near(this, x[i], image_cells.n, image_cells.lo, image_cells.size, image_cells.head, image_cells.next,
           [&](int n) {
             const double *q = img_rows[n];
             double rsq = 0.0;
             for (int k = 0; k < 3; k++) rsq += (x[i][k] - q[k]) * (x[i][k] - q[k]);
             if (rsq < cutsq) solid += img_v[n] * w(std::sqrt(rsq));
           });
    double e = 1.0 - solid / inside_fraction(x[i]);
    if (e < eps_min) {
      e = eps_min;
      clamped += 1.0;
    }
    if (deps && rate) deps[i] = (e - eps[i]) * inv_dt;
    eps[i] = e;
    emin = std::min(emin, e);
    emax = std::max(emax, e);
  }
  double loc[3] = {-emin, emax, clamped}, glob[3];
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(loc + 2, glob + 2, 1, MPI_DOUBLE, MPI_SUM, world);
  out[0] = -glob[0];
  out[1] = glob[1];
  out[2] = glob[2];
  stage = FWD_EPS;
  comm->forward_comm(this, 1);
}

void FixSPHDEMCouple::pre_force(int)
{
  porosity(true);
}

/* ---------------------------------------------------------------------- */

void FixSPHDEMCouple::difelice(const double wv[3], double e, double d, double rho, double mu, double f[3])
{
  const double wn = std::sqrt(wv[0] * wv[0] + wv[1] * wv[1] + wv[2] * wv[2]);
  if (wn == 0.0) {
    f[0] = f[1] = f[2] = 0.0;
    return;
  }
  // eq. 21-24 with u_sup = e w: Re_p = rho d |u_sup| / mu, and C_d |u_sup| written without the
  // division by Re_p, so that the creeping limit is exact: (0.63 sqrt|u| + 4.8 sqrt(mu/(rho d)))^2
  const double us = e * wn;
  const double re = std::max(rho * d * us / mu, 1e-300);
  const double chi = 3.7 - 0.65 * std::exp(-0.5 * (1.5 - std::log10(re)) * (1.5 - std::log10(re)));
  const double root = 0.63 * std::sqrt(us) + 4.8 * std::sqrt(mu / (rho * d));
  const double c = M_PI / 8.0 * d * d * rho * root * root * std::pow(e, -chi) * e;    // times e w
  for (int k = 0; k < 3; k++) f[k] = c * wv[k];
}

void FixSPHDEMCouple::post_force(int)
{
  grow();
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const double *rho = atom->rho, *rmass = atom->rmass, *radius = atom->radius;
  const double *eps = atom->dvector[ieps];
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  for (int i = 0; i < nlocal; i++) {
    fdens[i][0] = fdens[i][1] = fdens[i][2] = fmu[i] = fvol[i] = 0.0;
    if (!(mask[i] & fluid_bit)) continue;
    // (-grad P + div tau) = the pair's force over the particle's volume m / rho: with porosity
    // the pair gives each particle its whole volume's stress divergence (the reaction of the
    // spheres' share leaves the fluid with eps of it), so the force density has no 1/eps
    const double s = rho[i] / rmass[i];
    for (int k = 0; k < 3; k++) fdens[i][k] = s * f[i][k];
    fmu[i] = pair->output(i, PairSPHWendland::MU_EFF);
    fvol[i] = rmass[i] / rho[i];
  }
  stage = FWD_FLUID;
  comm->forward_comm(this, 5);

  double lo[3], hi[3];
  bounds(lo, hi);
  fluid_cells.build(x, nall, mask, fluid_bit, cut, lo, hi);
  const bool suspension = self_correction == SUSPENSION;
  for (int i = 0; i < nall; i++) react[i][0] = react[i][1] = react[i][2] = 0.0;
  const double cutsq = cut * cut;
  double total[3] = {0.0, 0.0, 0.0}, slip_max = 0.0, uncorrected = 0.0;
  std::vector<int> nb;
  std::vector<double> wt;
  for (int p = 0; p < nlocal; p++) {
    if (!(mask[p] & solid_bit)) continue;
    nb.clear();
    wt.clear();
    double S = 0.0, uf[3] = {0, 0, 0}, fd[3] = {0, 0, 0}, e = 0.0, mu = 0.0, own = 0.0;
    double img[3], img_scale = 0.0;
    const bool has_image = wall_correction == WALL_MIRROR && image_of(x[p], img, img_scale);
    near(this, x[p], fluid_cells.n, fluid_cells.lo, fluid_cells.size, fluid_cells.head, fluid_cells.next,
         [&](int b) {
           double rsq = 0.0;
           for (int k = 0; k < 3; k++) rsq += (x[p][k] - x[b][k]) * (x[p][k] - x[b][k]);
           if (rsq >= cutsq) return;
           const double wr = w(std::sqrt(rsq)), wb = fvol[b] * wr;
           nb.push_back(b);
           double share = wr / inside_fraction(x[b]);    // the sphere's share of eps_b
           if (has_image) {
             double isq = 0.0;
             for (int k = 0; k < 3; k++) isq += (img[k] - x[b][k]) * (img[k] - x[b][k]);
             if (isq < cutsq) share += img_scale * w(std::sqrt(isq));
           }
           own += wb * share;
           wt.push_back(wb);
           S += wb;
           for (int k = 0; k < 3; k++) {
             uf[k] += wb * v[b][k];
             fd[k] += wb * fdens[b][k];
           }
           e += wb * eps[b];
           mu += wb * fmu[b];
         });
    if (S <= 0.0) continue;    // no fluid within 2 hc: no coupling force (react[p] stays 0)
    for (int k = 0; k < 3; k++) {
      uf[k] /= S;
      fd[k] /= S;
    }
    const double d = 2.0 * radius[p], vp = M_PI / 6.0 * d * d * d;
    // the drag's voidage is the suspension's around the sphere: its own volume, which the
    // fluid's eps holds at V_p W(r_pb), is given back (else a lone sphere sees 1 - V_p W(0))
    e = std::min(1.0, (e + vp * own) / S);
    mu /= S;
    double fb[3], fc[3], wv[3], drag[3];
    for (int k = 0; k < 3; k++) {
      fb[k] = vp * fd[k];
      wv[k] = uf[k] - v[p][k];
    }
    difelice(wv, e, d, rho_f, mu, drag);
    // undisturbed slip w = w0 + M(|w|) (f_b + beta(|w|) w), w0 = u_f - v_p, M = kappa phi(Re_h)
    // / (6 pi mu hc) (`suspension`: phi is u_S / u0 at the solid fraction 1 - e), Re_h = rho_f |w|
    // hc / mu: w is parallel to b = w0 + M f_b and |w| (1 - M beta) = |b|, solved for |w| by
    // bracketing and bisection. Where M beta reaches 1 (the sphere's disturbance would match its
    // slip) there is no such w (returns false).
    const double m0 = kappa / (6.0 * M_PI * mu * hc);
    auto solve = [&](double ws[3]) {
      double dir[3];
      auto excess = [&](double sl) {
        const double re_h = rho_f * sl * hc / mu;
        const double m = m0 * (suspension ? suspension_factor(1.0 - e, re_h) : oseen_factor(re_h));
        double bn = 0.0;
        for (int k = 0; k < 3; k++) {
          dir[k] = wv[k] + m * fb[k];
          bn += dir[k] * dir[k];
        }
        bn = std::sqrt(bn);
        if (bn > 0.0)
          for (int k = 0; k < 3; k++) dir[k] /= bn;
        double wk[3] = {dir[0] * sl, dir[1] * sl, dir[2] * sl}, fk[3];
        difelice(wk, e, d, rho_f, mu, fk);
        const double beta = sl > 0.0 ? std::sqrt(fk[0] * fk[0] + fk[1] * fk[1] + fk[2] * fk[2]) / sl : 0.0;
        return sl * (1.0 - m * beta) - bn;
      };
      // |b| <= |w0| + m0 |f_b| (phi <= 1): the bracket starts there
      double w0 = 0.0, fbn = 0.0;
      for (int k = 0; k < 3; k++) {
        w0 += wv[k] * wv[k];
        fbn += fb[k] * fb[k];
      }
      double lo = 0.0, hi = std::max(std::sqrt(w0) + m0 * std::sqrt(fbn), 1e-300);
      bool found = excess(hi) > 0.0;
      for (int it = 0; it < 80 && !found; it++) {
        lo = hi;
        hi *= 2.0;
        found = excess(hi) > 0.0;
      }
      if (!found) return false;
      for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; it++) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) > 0.0 ? hi : lo) = mid;
      }
      const double sl = 0.5 * (lo + hi);
      excess(sl);    // its direction
      for (int k = 0; k < 3; k++) ws[k] = dir[k] * sl;
      return true;
    };
    if (self_correction != NONE) {
      double ws[3];
      if (solve(ws)) {
        for (int k = 0; k < 3; k++) wv[k] = ws[k];
        difelice(wv, e, d, rho_f, mu, drag);
      } else uncorrected += 1.0;
    }
    double s2 = 0.0;
    for (int k = 0; k < 3; k++) {
      fc[k] = fb[k] + drag[k];
      f[p][k] += fc[k];
      react[p][k] = fc[k];    // the per-atom output (fluid rows get the reaction below)
      total[k] += fc[k];
      s2 += wv[k] * wv[k];
    }
    slip_max = std::max(slip_max, std::sqrt(s2));
    const double inv = 1.0 / S;
    for (size_t n = 0; n < nb.size(); n++)
      for (int k = 0; k < 3; k++) react[nb[n]][k] -= fc[k] * wt[n] * inv;
  }
  stage = REV_REACTION;
  comm->reverse_comm(this);
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & fluid_bit)
      for (int k = 0; k < 3; k++) f[i][k] += react[i][k];
  MPI_Allreduce(total, out + 3, 3, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&slip_max, out + 6, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&uncorrected, out + 7, 1, MPI_DOUBLE, MPI_SUM, world);
}

double FixSPHDEMCouple::compute_vector(int n)
{
  return (n >= 0 && n < 8) ? out[n] : 0.0;
}

/* ---------------------------------------------------------------------- */

int FixSPHDEMCouple::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  const double *eps = atom->dvector[ieps];
  for (int ii = 0; ii < n; ii++) {
    const int j = list[ii];
    if (stage == FWD_EPS) buf[m++] = eps[j];
    else {
      for (int k = 0; k < 3; k++) buf[m++] = fdens[j][k];
      buf[m++] = fmu[j];
      buf[m++] = fvol[j];
    }
  }
  return m;
}

void FixSPHDEMCouple::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  double *eps = atom->dvector[ieps];
  for (int i = first; i < first + n; i++) {
    if (stage == FWD_EPS) eps[i] = buf[m++];
    else {
      for (int k = 0; k < 3; k++) fdens[i][k] = buf[m++];
      fmu[i] = buf[m++];
      fvol[i] = buf[m++];
    }
  }
}

int FixSPHDEMCouple::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < 3; k++) buf[m++] = react[i][k];
  return m;
}

void FixSPHDEMCouple::unpack_reverse_comm(int n, int *list, double *buf)
{
  int m = 0;
  for (int ii = 0; ii < n; ii++)
    for (int k = 0; k < 3; k++) react[list[ii]][k] += buf[m++];
}

double FixSPHDEMCouple::memory_usage()
{
  return static_cast<double>(nmax) * 8 * sizeof(double);
}
