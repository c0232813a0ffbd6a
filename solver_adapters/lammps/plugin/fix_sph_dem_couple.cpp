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
constexpr int PROBES = 6;
constexpr double probe_rho[PROBES] = {0.0, 1.0, 2.0, 4.0, 6.0, 8.0};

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

// The angular factors of the pair mobility at x = k r: j0(x) - j1(x) / x (along I) and j2(x)
// (along r_hat r_hat), by their power series below x = 0.5, where the closed forms cancel.
void pair_angular(double x, double &iso, double &aniso)
{
  if (x < 0.5) {
    // j_n(x) / x^n = sum_k (-x^2/2)^k / (k! (2n + 2k + 1)!!)
    const double y = -0.5 * x * x;
    double t0 = 1.0, t1 = 1.0 / 3.0, t2 = 1.0 / 15.0, s0 = 0.0, s1 = 0.0, s2 = 0.0;
    for (int k = 0; k < 8; k++) {
      s0 += t0;
      s1 += t1;
      s2 += t2;
      t0 *= y / ((k + 1) * (2 * k + 3));
      t1 *= y / ((k + 1) * (2 * k + 5));
      t2 *= y / ((k + 1) * (2 * k + 7));
    }
    iso = s0 - s1;
    aniso = s2 * x * x;
    return;
  }
  const double sn = std::sin(x), cs = std::cos(x);
  const double j0 = sn / x, j1 = sn / (x * x) - cs / x;
  iso = j0 - j1 / x;
  aniso = (3.0 / (x * x) - 1.0) * sn / x - 3.0 * cs / (x * x);
}

// The pair mobility of the coupling kernel: a force F spread as F W(y - x_q, hc) drives the
// Stokes velocity whose W-weighted mean around x_p = x_q + r is M(r) F, M = A I + B r_hat r_hat,
// 6 pi mu hc A = (3 / pi) int What(s)^2 (j0 - j1 / x) ds, 6 pi mu hc B = (3 / pi) int What(s)^2
// j2 ds at x = s r / hc (the Oseen tensor (I - k_hat k_hat) / (mu k^2) averaged over the
// directions of k). A(0) is the self term kappa / (6 pi mu hc); beyond 4 hc (the support of
// W * W) M is the Stokeslet (I + r_hat r_hat) / (8 pi mu r) plus its exact degenerate quadrupole.
struct PairQuadrature {
  static constexpr int NS = 6000;
  static constexpr double SMAX = 60.0;
  std::vector<double> weight;    // Simpson weight x What^2 x 3 / pi
  PairQuadrature() : weight(NS + 1)
  {
    const double ds = SMAX / NS;
    for (int i = 0; i <= NS; i++) {
      const double what = kernel_transform(i * ds);
      weight[i] = simpson_weight(i, NS, ds) * what * what * 3.0 / M_PI;
    }
  }
  void operator()(double rho, double &a, double &b) const
  {
    a = b = 0.0;
    const double ds = SMAX / NS;
    for (int i = 0; i <= NS; i++) {
      double iso, aniso;
      pair_angular(i * ds * rho, iso, aniso);
      a += weight[i] * iso;
      b += weight[i] * aniso;
    }
  }
};
}    // namespace

// The Oseen-regularised mobility: a force F spread as F W(y, hc) in a stream of slip U drives
// the W-weighted mean disturbance u = F / (mu hc) (1 / 4 pi^2) int k^2 What(k)^2 g(k, Re_h) dk
// along F (Oseen's linearisation about the slip, Re_h = U hc / nu, What the transform of the
// unit kernel), which is kappa / (6 pi) at Re_h = 0; phi(Re_h) = u(Re_h) / u(0) is tabulated in
// log Re_h. Returns 6 pi u(0), the Fourier-space kappa, to check against self_interaction().
double FixSPHDEMCouple::oseen_table()
{
  const int nk = 2000;
  const double t0 = std::log(1e-8), t1 = std::log(100.0), dt = (t1 - t0) / nk;
  std::vector<double> k(nk + 1), w2k3(nk + 1);
  for (int i = 0; i <= nk; i++) {
    k[i] = std::exp(t0 + i * dt);
    const double what = kernel_transform(k[i]);
    // d k = k d t: the integrand in log k carries k^3
    w2k3[i] = simpson_weight(i, nk, dt) * what * what * k[i] * k[i] * k[i] / (4.0 * M_PI * M_PI);
  }
  auto u = [&](double re) {
    double s = 0.0;
    for (int i = 0; i <= nk; i++) s += w2k3[i] * (re > 0.0 ? oseen_angular(k[i], re) : 4.0 / (3.0 * k[i] * k[i]));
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

// 6 pi mu hc A(r) and 6 pi mu hc B(r), interpolated linearly in the table (r < pair_cut hc).
void FixSPHDEMCouple::pair_mobility(double r, double &a, double &b) const
{
  const double s = r / hc * PAIR_PER_HC;
  const int i = std::min(static_cast<int>(pair_a.size()) - 2, static_cast<int>(s));
  const double t = s - i;
  a = pair_a[i] + (pair_a[i + 1] - pair_a[i]) * t;
  b = pair_b[i] + (pair_b[i + 1] - pair_b[i]) * t;
}


FixSPHDEMCouple::FixSPHDEMCouple(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), fluid_bit(0), solid_bit(0), self_correction(OWN), hc(0.0), rho_f(0.0),
    eps_min(0.2), pair_cut(2.5), pair_limit(2.0), pair_relax(0.05), cut(0.0), alpha(0.0), kappa(0.0), u0_table(0.0), phi_lo(std::log(1e-3)),
    phi_hi(std::log(1e4)), fprev(nullptr), ieps(-1), stage(FWD_EPS), nmax(0),
    pair(nullptr), fdens(nullptr), fmu(nullptr), fvol(nullptr), react(nullptr), out{}
{
  auto need = [&](int iarg, const char *kw) {
    if (iarg + 1 >= narg) error->all(FLERR, "Illegal fix sph/dem/couple {}: missing value", kw);
  };
  for (int iarg = 3; iarg < narg; iarg += 2) {
    const std::string kw = arg[iarg];
    need(iarg, arg[iarg]);
    if (kw == "fluid" || kw == "solid") {
      const int g = group->find(arg[iarg + 1]);
      if (g < 0) error->all(FLERR, "fix sph/dem/couple {}: no group {}", kw, arg[iarg + 1]);
      (kw == "fluid" ? fluid_bit : solid_bit) = group->bitmask[g];
    } else if (kw == "hc") hc = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "rho_f") rho_f = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "eps_min") eps_min = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "pair_cut") pair_cut = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "pair_limit") pair_limit = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "pair_relax") pair_relax = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    else if (kw == "self_correction") {
      const std::string v = arg[iarg + 1];
      if (v == "pairs") self_correction = PAIRS;
      else if (v == "own" || v == "yes") self_correction = OWN;
      else if (v == "no") self_correction = NONE;
      else error->all(FLERR, "fix sph/dem/couple self_correction must be pairs, own, yes (= own) or no, got {}", v);
    }
    else error->all(FLERR, "Illegal fix sph/dem/couple keyword {}", kw);
  }
  if (!fluid_bit || !solid_bit) error->all(FLERR, "fix sph/dem/couple needs fluid GROUP and solid GROUP");
  if (fluid_bit == solid_bit) error->all(FLERR, "fix sph/dem/couple: fluid and solid must be different groups");
  if (hc <= 0.0) error->all(FLERR, "fix sph/dem/couple needs hc > 0, got {}", hc);
  if (rho_f <= 0.0) error->all(FLERR, "fix sph/dem/couple needs rho_f > 0, got {}", rho_f);
  if (eps_min <= 0.0 || eps_min >= 1.0) error->all(FLERR, "fix sph/dem/couple needs 0 < eps_min < 1, got {}", eps_min);
  if (pair_cut <= 0.0 || pair_cut > 16.0)
    error->all(FLERR, "fix sph/dem/couple needs 0 < pair_cut <= 16 (units of hc), got {}", pair_cut);
  if (pair_relax <= 0.0 || pair_relax > 1.0)
    error->all(FLERR, "fix sph/dem/couple needs 0 < pair_relax <= 1, got {}", pair_relax);
  if (pair_limit <= 0.0) error->all(FLERR, "fix sph/dem/couple needs pair_limit > 0, got {}", pair_limit);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->rho_flag)
    error->all(FLERR, "fix sph/dem/couple needs atom_style hybrid sph sphere");
  cut = 2.0 * hc;
  alpha = W3D / (hc * hc * hc);
  kappa = self_interaction();
  // the Fourier-space Stokes limit of the Oseen table must be the radial kappa
  const double kappa_fourier = oseen_table();
  if (std::fabs(kappa_fourier - kappa) > 1e-6 * kappa)
    error->all(FLERR, "fix sph/dem/couple: Oseen table kappa {} differs from the radial kappa {}",
               kappa_fourier, kappa);
  const PairQuadrature quadrature;
  const int npair = static_cast<int>(std::ceil(pair_cut * PAIR_PER_HC)) + 2;
  pair_a.resize(npair);
  pair_b.resize(npair);
  for (int i = 0; i < npair; i++) quadrature(static_cast<double>(i) / PAIR_PER_HC, pair_a[i], pair_b[i]);
  for (int i = 0; i < PROBES; i++) quadrature(probe_rho[i], probe_a[i], probe_b[i]);
  // (3 / rho_c^3) int_0^rho_c (A + B / 3) rho^2 d rho, trapezoid on the table
  pair_mean = 0.0;
  {
    const int nc = static_cast<int>(std::floor(pair_cut * PAIR_PER_HC));
    auto g = [&](int i) { const double r = static_cast<double>(i) / PAIR_PER_HC; return (pair_a[i] + pair_b[i] / 3.0) * r * r; };
    for (int i = 1; i <= nc; i++) pair_mean += 0.5 * (g(i - 1) + g(i)) / PAIR_PER_HC;
    const double tail = pair_cut - static_cast<double>(nc) / PAIR_PER_HC;
    pair_mean += tail * g(nc);
    pair_mean *= 3.0 / (pair_cut * pair_cut * pair_cut);
  }
  FixSPHDEMCouple::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  for (int i = 0; i < atom->nmax; i++)
    for (int k = 0; k < 6; k++) fprev[i][k] = 0.0;
  maxexchange = 6;
  comm_forward = 5;
  comm_reverse = 3;
  vector_flag = 1;
  size_vector = 10;
  extvector = 0;
  global_freq = 1;
}

FixSPHDEMCouple::~FixSPHDEMCouple()
{
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(fprev);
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
    error->all(FLERR, "fix sph/dem/couple needs per-atom double d_sph_eps (fix property/atom d_sph_eps ghost yes)");
  // it reads the pair's force on the fluid: no fix may have added to it before
  for (int k = 0; k < modify->nfix && modify->fix[k] != this; k++)
    if (modify->fmask[k] & POST_FORCE)
      error->all(FLERR, "fix sph/dem/couple must be defined before fix {} ({}), which adds a force",
                 modify->fix[k]->id, modify->fix[k]->style);
  const double reach = std::max(cut, self_correction == PAIRS ? pair_cut * hc : 0.0);
  const double need = reach + neighbor->skin;
  if (comm->get_comm_cutoff() < need)
    error->all(FLERR, "fix sph/dem/couple needs ghost atoms within max(2, pair_cut) hc + skin = {}: "
               "comm_modify cutoff {}", need, need);
  if (comm->me == 0) {
    static const char *names[] = {"no", "own", "pairs"};
    std::string probes;
    for (int i = 0; i < PROBES; i++) probes += fmt::format(" {:.12g} {:.12g}", probe_a[i], probe_b[i]);
    utils::logmesg(lmp, "sph/dem/couple: hc {:.8g} support {:.8g} pair_cut {:.8g} pair_relax {:.8g} pair_limit {:.8g} self_correction {} "
                   "pair mobility 6 pi mu hc (A B) at r/hc 0 1 2 4 6 8{} ball mean {:.12g} kappa {:.12g} kappa_fourier {:.12g} "
                   "oseen phi(Re_h 0.1 1 10 100) {:.10g} {:.10g} {:.10g} {:.10g}\n",
                   hc, cut, pair_cut, pair_relax, pair_limit, names[self_correction], probes, pair_mean, kappa, 6.0 * M_PI * u0_table,
                   oseen_factor(0.1), oseen_factor(1.0), oseen_factor(10.0), oseen_factor(100.0));
  }
}

void FixSPHDEMCouple::setup_pre_force(int vflag)
{
  pre_force(vflag);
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

void FixSPHDEMCouple::Cells::build(double **x, int nall, const int *mask, int bit, double cell,
                                   double *blo, double *bhi)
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
template <class Fn> static void near(const FixSPHDEMCouple *, const double *p, const int *n,
                                     const double *lo, double size, const std::vector<int> &head,
                                     const std::vector<int> &next, Fn fn)
{
  int d[3];
  for (int k = 0; k < 3; k++) d[k] = std::min(n[k] - 1, std::max(0, static_cast<int>((p[k] - lo[k]) / size)));
  for (int cz = std::max(0, d[2] - 1); cz <= std::min(n[2] - 1, d[2] + 1); cz++)
    for (int cy = std::max(0, d[1] - 1); cy <= std::min(n[1] - 1, d[1] + 1); cy++)
      for (int cx = std::max(0, d[0] - 1); cx <= std::min(n[0] - 1, d[0] + 1); cx++)
        for (int j = head[(cz * n[1] + cy) * n[0] + cx]; j >= 0; j = next[j]) fn(j);
}

void FixSPHDEMCouple::porosity()
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  double *eps = atom->dvector[ieps];
  double lo[3], hi[3];
  bounds(lo, hi);
  solid_cells.build(x, nall, mask, solid_bit, cut, lo, hi);
  const double cutsq = cut * cut;
  double emin = 1.0, emax = 0.0, clamped = 0.0;
  for (int i = 0; i < nall; i++) eps[i] = 1.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & fluid_bit)) continue;
    double solid = 0.0;
    near(this, x[i], solid_cells.n, solid_cells.lo, solid_cells.size, solid_cells.head,
         solid_cells.next, [&](int p) {
           double rsq = 0.0;
           for (int k = 0; k < 3; k++) rsq += (x[i][k] - x[p][k]) * (x[i][k] - x[p][k]);
           if (rsq >= cutsq) return;
           const double r3 = radius[p] * radius[p] * radius[p];
           solid += 4.0 / 3.0 * M_PI * r3 * w(std::sqrt(rsq));
         });
    double e = 1.0 - solid;
    if (e < eps_min) {
      e = eps_min;
      clamped += 1.0;
    }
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
  porosity();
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
    // (-grad P + div tau) = true density x the pair's acceleration (pair porosity yes)
    const double s = rho[i] / (eps[i] * rmass[i]);
    for (int k = 0; k < 3; k++) fdens[i][k] = s * f[i][k];
    fmu[i] = pair->output(i, PairSPHWendland::MU_EFF);
    fvol[i] = rmass[i] / rho[i];
  }
  stage = FWD_FLUID;
  comm->forward_comm(this, 5);

  double lo[3], hi[3];
  bounds(lo, hi);
  fluid_cells.build(x, nall, mask, fluid_bit, cut, lo, hi);
  const bool pairs = self_correction == PAIRS;
  const double pcut = pair_cut * hc, pcutsq = pcut * pcut;
  if (pairs) {
    stage = FWD_FORCE;
    comm->forward_comm(this, 3);
    pair_cells.build(x, nall, mask, solid_bit, pcut, lo, hi);
  }
  for (int i = 0; i < nall; i++) react[i][0] = react[i][1] = react[i][2] = 0.0;
  const double cutsq = cut * cut;
  double total[3] = {0.0, 0.0, 0.0}, slip_max = 0.0, uncorrected = 0.0, npairs = 0.0, dropped = 0.0;
  std::vector<int> nb;
  std::vector<double> wt, fnew(6 * static_cast<size_t>(nlocal), 0.0);
  for (int p = 0; p < nlocal; p++) {
    if (!(mask[p] & solid_bit)) continue;
    nb.clear();
    wt.clear();
    double S = 0.0, uf[3] = {0, 0, 0}, fd[3] = {0, 0, 0}, e = 0.0, mu = 0.0, own = 0.0;
    near(this, x[p], fluid_cells.n, fluid_cells.lo, fluid_cells.size, fluid_cells.head,
         fluid_cells.next, [&](int b) {
           double rsq = 0.0;
           for (int k = 0; k < 3; k++) rsq += (x[p][k] - x[b][k]) * (x[p][k] - x[b][k]);
           if (rsq >= cutsq) return;
           const double wr = w(std::sqrt(rsq)), wb = fvol[b] * wr;
           nb.push_back(b);
           own += wb * wr;
           wt.push_back(wb);
           S += wb;
           for (int k = 0; k < 3; k++) {
             uf[k] += wb * v[b][k];
             fd[k] += wb * fdens[b][k];
           }
           e += wb * eps[b];
           mu += wb * fmu[b];
         });
    if (S <= 0.0) continue;    // no fluid within 2 hc: no coupling force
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
    // the other spheres' disturbance of u_f from their last forces: sum_q (M(x_p - x_q) - Mbar) f_q,
    // Mbar the mean of M over the ball: a uniform distribution of neighbours drives no flow
    // (the suspension's back-flow balances it), only their departures from it do
    double pv[3] = {0.0, 0.0, 0.0};
    if (pairs) {
      const double scale = 1.0 / (6.0 * M_PI * mu * hc);
      near(this, x[p], pair_cells.n, pair_cells.lo, pair_cells.size, pair_cells.head, pair_cells.next,
           [&](int q) {
             if (q == p) return;
             double dx[3], rsq = 0.0;
             for (int k = 0; k < 3; k++) {
               dx[k] = x[p][k] - x[q][k];
               rsq += dx[k] * dx[k];
             }
             if (rsq >= pcutsq || rsq == 0.0) return;
             const double r = std::sqrt(rsq);
             double a, b;
             pair_mobility(r, a, b);
             const double along = (dx[0] * fprev[q][0] + dx[1] * fprev[q][1] + dx[2] * fprev[q][2]) / rsq;
             for (int k = 0; k < 3; k++) pv[k] += scale * ((a - pair_mean) * fprev[q][k] + b * along * dx[k]);
             npairs += 1.0;
           });
      // relaxed in time towards the sum of the neighbours' lagged forces
      for (int k = 0; k < 3; k++) pv[k] = fprev[p][3 + k] + pair_relax * (pv[k] - fprev[p][3 + k]);
    }
    // undisturbed slip w = w0 + add + M(|w|) (f_b + beta(|w|) w), w0 = u_f - v_p, M = kappa
    // phi(Re_h) / (6 pi mu hc), Re_h = rho_f |w| hc / mu: w is parallel to b = w0 + add + M f_b
    // and |w| (1 - M beta) = |b|, solved for |w| by bracketing and bisection. Where M beta reaches
    // 1 (a dense suspension with hc near d_p: the sphere's own disturbance would match its slip)
    // there is no such w (returns false).
    const double m0 = kappa / (6.0 * M_PI * mu * hc);
    auto solve = [&](const double add[3], double ws[3]) {
      double dir[3];
      auto excess = [&](double sl) {
        const double m = m0 * oseen_factor(rho_f * sl * hc / mu);
        double bn = 0.0;
        for (int k = 0; k < 3; k++) {
          dir[k] = wv[k] + add[k] + m * fb[k];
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
      double start = 0.0;
      for (int k = 0; k < 3; k++) start += (wv[k] + add[k]) * (wv[k] + add[k]);
      double lo = 0.0, hi = std::max(std::sqrt(start), 1e-300);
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
      const double none[3] = {0.0, 0.0, 0.0};
      double own[3], both[3];
      if (solve(none, own)) {
        // the lagged pair term corrects the slip, it is not its source: where it exceeds
        // pair_limit times the own-corrected slip, or the solve with it has no root (a cluster in
        // which the neighbours' mobilities times their drag reach 1), it is dropped and counted
        double pn = 0.0, on = 0.0;
        for (int k = 0; k < 3; k++) {
          pn += pv[k] * pv[k];
          on += own[k] * own[k];
        }
        const bool use = pairs && pn <= pair_limit * pair_limit * on && solve(pv, both);
        if (pairs && !use) dropped += 1.0;
        for (int k = 0; k < 3; k++) wv[k] = use ? both[k] : own[k];
        difelice(wv, e, d, rho_f, mu, drag);
      } else
        uncorrected += 1.0;
    }
    double s2 = 0.0;
    for (int k = 0; k < 3; k++) {
      fc[k] = fb[k] + drag[k];
      fnew[6 * p + k] = fc[k];
      fnew[6 * p + 3 + k] = pv[k];
      f[p][k] += fc[k];
      total[k] += fc[k];
      s2 += wv[k] * wv[k];
    }
    slip_max = std::max(slip_max, std::sqrt(s2));
    const double inv = 1.0 / S;
    for (size_t n = 0; n < nb.size(); n++)
      for (int k = 0; k < 3; k++) react[nb[n]][k] -= fc[k] * wt[n] * inv;
  }
  // every sphere read the others' last forces above; now they become this step's
  for (int p = 0; p < nlocal; p++)
    if (mask[p] & solid_bit)
      for (int k = 0; k < 6; k++) fprev[p][k] = fnew[6 * p + k];
  stage = REV_REACTION;
  comm->reverse_comm(this);
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & fluid_bit)
      for (int k = 0; k < 3; k++) f[i][k] += react[i][k];
  MPI_Allreduce(total, out + 3, 3, MPI_DOUBLE, MPI_SUM, world);
  MPI_Allreduce(&slip_max, out + 6, 1, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&uncorrected, out + 7, 1, MPI_DOUBLE, MPI_SUM, world);
  double counts[2] = {npairs, dropped};
  MPI_Allreduce(counts, out + 8, 2, MPI_DOUBLE, MPI_SUM, world);
}

double FixSPHDEMCouple::compute_vector(int n)
{
  return (n >= 0 && n < 10) ? out[n] : 0.0;
}

/* ---------------------------------------------------------------------- */

void FixSPHDEMCouple::grow_arrays(int n)
{
  memory->grow(fprev, n, 6, "sph/dem/couple:fprev");
}

void FixSPHDEMCouple::copy_arrays(int i, int j, int)
{
  for (int k = 0; k < 6; k++) fprev[j][k] = fprev[i][k];
}

int FixSPHDEMCouple::pack_exchange(int i, double *buf)
{
  for (int k = 0; k < 6; k++) buf[k] = fprev[i][k];
  return 6;
}

int FixSPHDEMCouple::unpack_exchange(int nlocal, double *buf)
{
  for (int k = 0; k < 6; k++) fprev[nlocal][k] = buf[k];
  return 6;
}

/* ---------------------------------------------------------------------- */

int FixSPHDEMCouple::pack_forward_comm(int n, int *list, double *buf, int, int *)
{
  int m = 0;
  const double *eps = atom->dvector[ieps];
  for (int ii = 0; ii < n; ii++) {
    const int j = list[ii];
    if (stage == FWD_EPS) buf[m++] = eps[j];
    else if (stage == FWD_FORCE)
      for (int k = 0; k < 3; k++) buf[m++] = fprev[j][k];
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
    else if (stage == FWD_FORCE)
      for (int k = 0; k < 3; k++) fprev[i][k] = buf[m++];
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
  return static_cast<double>(nmax) * 8 * sizeof(double) + static_cast<double>(atom->nmax) * 6 * sizeof(double);
}
