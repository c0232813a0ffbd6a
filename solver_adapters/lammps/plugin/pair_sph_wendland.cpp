// pair_style sph/wendland: see pair_sph_wendland.h and solver_adapters/lammps/README.md.
// Equation numbers refer to Yang et al. 2024 (Chem. Eng. Sci. 288, 119788).
#include "pair_sph_wendland.h"
#include "pair_sph_wendland_threads.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "utils.h"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;

namespace {
constexpr double GAMMA = 7.0;           // Tait exponent, eq. 14
constexpr double ETA2_FACTOR = 0.01;    // 0.01 h^2 regulariser of eq. 17

// Gaussian elimination with partial pivoting on an n x n system (n <= 4) stored in a
// 4x4 row-major block; solves for nrhs right-hand sides in place. Returns det(a).
double solve_small(double a[4][4], double b[4][4], int n, int nrhs)
{
  double det = 1.0;
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    if (a[p][c] == 0.0) return 0.0;
    if (p != c) {
      for (int k = 0; k < n; k++) std::swap(a[p][k], a[c][k]);
      for (int k = 0; k < nrhs; k++) std::swap(b[p][k], b[c][k]);
      det = -det;
    }
    det *= a[c][c];
    for (int r = c + 1; r < n; r++) {
      const double f = a[r][c] / a[c][c];
      for (int k = c; k < n; k++) a[r][k] -= f * a[c][k];
      for (int k = 0; k < nrhs; k++) b[r][k] -= f * b[c][k];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    for (int k = 0; k < nrhs; k++) {
      double s = b[c][k];
      for (int j = c + 1; j < n; j++) s -= a[c][j] * b[j][k];
      b[c][k] = s / a[c][c];
    }
  }
  return det;
}
}    // namespace

/* ---------------------------------------------------------------------- */

PairSPHWendland::PairSPHWendland(LAMMPS *lmp) :
    Pair(lmp), rho0(0.0), c0(0.0), dp(0.0), coefh(1.0), delta(0.1), gravity{0.0, 0.0, 0.0},
    diffusion(DIFF_FOURTAKAS), wall_model(WALL_DBC), hbp(0), sps(0), mu0(-1.0), K(0.0), n_index(1.0),
    tau_y(0.0), m_papa(0.0), mu_max(0.0), cs_smag(0.12), ci_sps(0.0066), det_min(1.0e-3),
    sps_length(SPS_SMAGORINSKY), sps_damping(0), sps_form(SPS_STRESS), wall_function(0), wf_kappa(0.41),
    wf_b(5.2), wf_reach(std::numeric_limits<double>::infinity()), wf_y1(0.0), wf_y2(0.0), wf_tau(0.0),
    damp_aplus(26.0), damp_utau(0.0), scheme(SCHEME_WCSPH), bql(1), tvf(1), zero_mean(0), porosity(0),
    ieps(-1), ideps(-1), eps(nullptr), edac_alpha(0.5), pb_factor(1.0), shift_u(0.0), shift_factor(1.0),
    shift_cap(0.5), ale_form(ALE_GRADIENT), h(0.0), cut(0.0), alpha(0.0), fscale(0.0), B(0.0), hdiff(0.0),
    reach(0.0), dim(3), ighost{-1, -1, -1}, nmax_work(0), pressure(nullptr), mu(nullptr), gammadot(nullptr),
    shepard(nullptr), vol(nullptr), lsq(nullptr), muw(nullptr), vstar(nullptr), grad(nullptr), tau(nullptr),
    node(nullptr), pass_sums(nullptr), pavg(nullptr), nsum(nullptr), ahat(nullptr), dshift(nullptr),
    comm_stage(FWD_WALL), nthreads(1), ncapped(0.0), nfallback(0.0), rate_output(0), shepard_output(0),
    compact(1), lists_built(-1), keep_j(nullptr), step_kept(false)
{
  restartinfo = 0;
  single_enable = 1;
  one_coeff = 1;
  comm_forward = 7;
  comm_reverse = NODE;
  nextra = 2;    // compute pair: [1] capped viscosities, [2] mDBC Shepard fallbacks
  pvector = new double[nextra];
}

PairSPHWendland::~PairSPHWendland()
{
  delete[] pvector;
  memory->destroy(pressure);
  memory->destroy(mu);
  memory->destroy(gammadot);
  memory->destroy(shepard);
  memory->destroy(vol);
  memory->destroy(lsq);
  memory->destroy(muw);
  memory->destroy(vstar);
  memory->destroy(grad);
  memory->destroy(tau);
  memory->destroy(node);
  memory->destroy(pass_sums);
  memory->destroy(pavg);
  memory->destroy(nsum);
  memory->destroy(ahat);
  memory->destroy(dshift);
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
  }
}

/* ---------------------------------------------------------------------- */

void PairSPHWendland::settings(int narg, char **arg)
{
  auto need = [&](int iarg, int n, const char *kw) {
    if (iarg + n >= narg) error->all(FLERR, "Illegal pair_style sph/wendland {}: missing values", kw);
  };
  auto num = [&](int iarg) { return utils::numeric(FLERR, arg[iarg], false, lmp); };
  wall_types.clear();
  for (int iarg = 0; iarg < narg;) {
    const std::string kw = arg[iarg];
    if (kw == "rho0") {
      need(iarg, 1, "rho0");
      rho0 = num(iarg + 1);
      iarg += 2;
    } else if (kw == "c0") {
      need(iarg, 1, "c0");
      c0 = num(iarg + 1);
      iarg += 2;
    } else if (kw == "dp") {
      need(iarg, 1, "dp");
      dp = num(iarg + 1);
      iarg += 2;
    } else if (kw == "coefh") {
      need(iarg, 1, "coefh");
      coefh = num(iarg + 1);
      iarg += 2;
    } else if (kw == "delta") {
      need(iarg, 1, "delta");
      delta = num(iarg + 1);
      iarg += 2;
    } else if (kw == "diffusion") {
      need(iarg, 1, "diffusion");
      const std::string v = arg[iarg + 1];
      if (v == "none") diffusion = DIFF_NONE;
      else if (v == "molteni") diffusion = DIFF_MOLTENI;
      else if (v == "fourtakas") diffusion = DIFF_FOURTAKAS;
      else
        error->all(FLERR, "Illegal pair_style sph/wendland diffusion {}: use none, molteni or fourtakas", v);
      iarg += 2;
    } else if (kw == "gravity") {
      need(iarg, 3, "gravity");
      for (int k = 0; k < 3; k++) gravity[k] = num(iarg + 1 + k);
      iarg += 4;
    } else if (kw == "viscosity") {
      need(iarg, 1, "viscosity");
      const std::string v = arg[iarg + 1];
      if (v == "newtonian") {
        need(iarg, 2, "viscosity newtonian");
        hbp = 0;
        mu0 = num(iarg + 2);
        iarg += 3;
      } else if (v == "hbp") {
        need(iarg, 6, "viscosity hbp");
        hbp = 1;
        K = num(iarg + 2);
        n_index = num(iarg + 3);
        tau_y = num(iarg + 4);
        m_papa = num(iarg + 5);
        mu_max = num(iarg + 6);
        mu0 = K;
        iarg += 7;
      } else error->all(FLERR, "Illegal pair_style sph/wendland viscosity {}: use newtonian or hbp", v);
    } else if (kw == "sps") {
      need(iarg, 1, "sps");
      sps = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (kw == "sps_cs") {
      need(iarg, 1, "sps_cs");
      cs_smag = num(iarg + 1);
      iarg += 2;
    } else if (kw == "sps_ci") {
      need(iarg, 1, "sps_ci");
      ci_sps = num(iarg + 1);
      iarg += 2;
    } else if (kw == "sps_length") {
      need(iarg, 1, "sps_length");
      const std::string v = arg[iarg + 1];
      if (v == "smagorinsky") sps_length = SPS_SMAGORINSKY;
      else if (v == "nikuradse") sps_length = SPS_NIKURADSE;
      else
        error->all(FLERR, "Illegal pair_style sph/wendland sps_length {}: use smagorinsky or nikuradse", v);
      iarg += 2;
    } else if (kw == "sps_form") {
      need(iarg, 1, "sps_form");
      const std::string v = arg[iarg + 1];
      if (v == "stress") sps_form = SPS_STRESS;
      else if (v == "viscosity") sps_form = SPS_VISCOSITY;
      else error->all(FLERR, "Illegal pair_style sph/wendland sps_form {}: use stress or viscosity", v);
      iarg += 2;
    } else if (kw == "wall_function") {
      need(iarg, 1, "wall_function");
      const std::string v = arg[iarg + 1];
      if (v == "none") {
        wall_function = 0;
        iarg += 2;
      } else if (v == "spalding") {
        need(iarg, 3, "wall_function spalding");
        wall_function = 1;
        wf_kappa = num(iarg + 2);
        wf_b = num(iarg + 3);
        if (wf_kappa <= 0.0 || wf_kappa > 1.0)
          error->all(FLERR, "pair_style sph/wendland wall_function spalding needs 0 < kappa <= 1, got {}",
                     wf_kappa);
        if (wf_b < 0.0 || wf_b > 20.0)
          error->all(FLERR, "pair_style sph/wendland wall_function spalding needs 0 <= B <= 20, got {}",
                     wf_b);
        iarg += 4;
      } else error->all(FLERR, "Illegal pair_style sph/wendland wall_function {}: use none or spalding", v);
    } else if (kw == "wall_sample") {
      need(iarg, 2, "wall_sample");
      wf_y1 = num(iarg + 1);
      wf_y2 = num(iarg + 2);
      if (!(wf_y1 >= 0.0 && wf_y2 > wf_y1))
        error->all(FLERR, "pair_style sph/wendland needs wall_sample 0 <= Y1 < Y2, got {} {}", wf_y1, wf_y2);
      iarg += 3;
    } else if (kw == "wall_reach") {
      need(iarg, 1, "wall_reach");
      wf_reach = num(iarg + 1);
      if (!(wf_reach > 0.0))
        error->all(FLERR, "pair_style sph/wendland needs wall_reach > 0, got {}", wf_reach);
      iarg += 2;
    } else if (kw == "sps_damping") {
      need(iarg, 1, "sps_damping");
      const std::string v = arg[iarg + 1];
      if (v == "none") {
        sps_damping = 0;
        iarg += 2;
      } else if (v == "van_driest") {
        need(iarg, 3, "sps_damping van_driest");
        sps_damping = 1;
        damp_aplus = num(iarg + 2);
        damp_utau = num(iarg + 3);
        if (damp_aplus <= 0.0)
          error->all(FLERR, "pair_style sph/wendland sps_damping van_driest needs A+ > 0, got {}",
                     damp_aplus);
        if (damp_utau <= 0.0)
          error->all(FLERR, "pair_style sph/wendland sps_damping van_driest needs u_tau > 0, got {}",
                     damp_utau);
        iarg += 4;
      } else error->all(FLERR, "Illegal pair_style sph/wendland sps_damping {}: use none or van_driest", v);
    } else if (kw == "wall_cylinder") {
      cyl.parse(lmp, "pair_style sph/wendland", narg, arg, iarg);
      iarg += 5;
    } else if (kw == "shear_rate") {
      need(iarg, 1, "shear_rate");
      rate_output = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (kw == "shepard") {
      need(iarg, 1, "shepard");
      shepard_output = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (kw == "wall") {
      need(iarg, 1, "wall");
      const std::string v = arg[iarg + 1];
      if (v == "dbc") wall_model = WALL_DBC;
      else if (v == "mdbc") wall_model = WALL_MDBC;
      else error->all(FLERR, "Illegal pair_style sph/wendland wall {}: use dbc or mdbc", v);
      iarg += 2;
    } else if (kw == "wall_type") {
      need(iarg, 1, "wall_type");
      wall_types.push_back(utils::inumeric(FLERR, arg[iarg + 1], false, lmp));
      iarg += 2;
    } else if (kw == "lists") {
      need(iarg, 1, "lists");
      const std::string v = arg[iarg + 1];
      if (v == "compact") compact = 1;
      else if (v == "full") compact = 0;
      else error->all(FLERR, "Illegal pair_style sph/wendland lists {}: use compact or full", v);
      iarg += 2;
    } else if (kw == "mdbc_det") {
      need(iarg, 1, "mdbc_det");
      det_min = num(iarg + 1);
      iarg += 2;
    } else if (kw == "scheme") {
      need(iarg, 1, "scheme");
      const std::string v = arg[iarg + 1];
      if (v == "wcsph") scheme = SCHEME_WCSPH;
      else if (v == "edac") scheme = SCHEME_EDAC;
      else if (v == "deltaplus") scheme = SCHEME_DELTAPLUS;
      else error->all(FLERR, "Illegal pair_style sph/wendland scheme {}: use wcsph, edac or deltaplus", v);
      iarg += 2;
    } else if (kw == "shift_velocity") {
      need(iarg, 1, "shift_velocity");
      shift_u = num(iarg + 1);
      iarg += 2;
    } else if (kw == "shift_factor") {
      need(iarg, 1, "shift_factor");
      shift_factor = num(iarg + 1);
      iarg += 2;
    } else if (kw == "shift_cap") {
      need(iarg, 1, "shift_cap");
      shift_cap = num(iarg + 1);
      iarg += 2;
    } else if (kw == "shift_ale") {
      need(iarg, 1, "shift_ale");
      const std::string v = arg[iarg + 1];
      if (v == "gradient") ale_form = ALE_GRADIENT;
      else if (v == "conservative") ale_form = ALE_CONSERVATIVE;
      else if (v == "none") ale_form = ALE_NONE;
      else
        error->all(FLERR, "Illegal pair_style sph/wendland shift_ale {}: use gradient, conservative or none",
                   v);
      iarg += 2;
    } else if (kw == "edac_alpha") {
      need(iarg, 1, "edac_alpha");
      edac_alpha = num(iarg + 1);
      iarg += 2;
    } else if (kw == "background") {
      need(iarg, 1, "background");
      pb_factor = num(iarg + 1);
      iarg += 2;
    } else if (kw == "mean_pressure" || kw == "mean_density") {
      need(iarg, 1, kw.c_str());
      const std::string v = arg[iarg + 1];
      // `pinned` is `zero` for pair_style hybrid, which takes the word zero for pair style zero
      if (v == "zero" || v == "pinned") zero_mean = 1;
      else if (v == "free") zero_mean = 0;
      else error->all(FLERR, "Illegal pair_style sph/wendland {} {}: use zero (pinned) or free", kw, v);
      iarg += 2;
    } else if (kw == "porosity") {
      need(iarg, 1, "porosity");
      porosity = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (kw == "threads") {
      need(iarg, 1, "threads");
      nthreads = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (nthreads < 1 || nthreads > MAX_THREADS)
        error->all(FLERR, "Illegal pair_style sph/wendland threads {}: use 1 to {}", nthreads, MAX_THREADS);
#ifndef _OPENMP
      if (nthreads != 1)
        error->all(FLERR,
                   "Illegal pair_style sph/wendland threads {}: this build of the plugin has no OpenMP, "
                   "use 1",
                   nthreads);
#endif
      iarg += 2;
    } else if (kw == "bql") {
      need(iarg, 1, "bql");
      bql = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else error->all(FLERR, "Illegal pair_style sph/wendland keyword {}", kw);
  }
  if (rho0 <= 0.0) error->all(FLERR, "pair_style sph/wendland needs rho0 > 0, got {}", rho0);
  if (c0 <= 0.0) error->all(FLERR, "pair_style sph/wendland needs c0 > 0, got {}", c0);
  if (dp <= 0.0) error->all(FLERR, "pair_style sph/wendland needs dp > 0, got {}", dp);
  if (coefh <= 0.0) error->all(FLERR, "pair_style sph/wendland needs coefh > 0, got {}", coefh);
  if (delta < 0.0) error->all(FLERR, "pair_style sph/wendland needs delta >= 0, got {}", delta);
  if (mu0 < 0.0) error->all(FLERR, "pair_style sph/wendland needs a viscosity keyword with values >= 0");
  if (edac_alpha < 0.0)
    error->all(FLERR, "pair_style sph/wendland needs edac_alpha >= 0, got {}", edac_alpha);
  if (pb_factor < 0.0) error->all(FLERR, "pair_style sph/wendland needs background >= 0, got {}", pb_factor);
  tvf = scheme == SCHEME_EDAC && pb_factor > 0.0;
  if (scheme == SCHEME_DELTAPLUS && shift_u <= 0.0)
    error->all(FLERR,
               "pair_style sph/wendland scheme deltaplus needs shift_velocity > 0 (the flow's largest "
               "velocity), got {}",
               shift_u);
  if (shift_factor < 0.0)
    error->all(FLERR, "pair_style sph/wendland needs shift_factor >= 0, got {}", shift_factor);
  if (shift_cap <= 0.0) error->all(FLERR, "pair_style sph/wendland needs shift_cap > 0, got {}", shift_cap);
  if (sps_length == SPS_NIKURADSE && !sps)
    error->all(FLERR, "pair_style sph/wendland sps_length nikuradse needs sps yes");
  if (sps_length == SPS_NIKURADSE && cyl.axis < 0)
    error->all(FLERR, "pair_style sph/wendland sps_length nikuradse needs wall_cylinder x|y|z C1 C2 R");
  if (sps_form == SPS_VISCOSITY && !sps)
    error->all(FLERR, "pair_style sph/wendland sps_form viscosity needs sps yes");
  if (wall_function && !sps)
    error->all(FLERR, "pair_style sph/wendland wall_function spalding needs sps yes");
  if (wall_function && (hbp || mu0 <= 0.0))
    error->all(FLERR, "pair_style sph/wendland wall_function spalding needs a Newtonian viscosity > 0");
  if (wall_function && cyl.axis < 0)
    error->all(FLERR, "pair_style sph/wendland wall_function spalding needs wall_cylinder x|y|z C1 C2 R");
  if (!wall_function && std::isfinite(wf_reach))
    error->all(FLERR, "pair_style sph/wendland wall_reach needs wall_function spalding");
  if (!wall_function && wf_y2 > 0.0)
    error->all(FLERR, "pair_style sph/wendland wall_sample needs wall_function spalding");
  if (sps_damping && !sps) error->all(FLERR, "pair_style sph/wendland sps_damping van_driest needs sps yes");
  if (sps_damping && mu0 <= 0.0)
    error->all(FLERR, "pair_style sph/wendland sps_damping van_driest needs a viscosity > 0 for y+");
  if (sps_damping && cyl.axis < 0)
    error->all(FLERR, "pair_style sph/wendland sps_damping van_driest needs wall_cylinder x|y|z C1 C2 R");
  if (hbp && (n_index <= 0.0 || tau_y < 0.0 || m_papa < 0.0 || mu_max <= 0.0))
    error->all(FLERR, "pair_style sph/wendland viscosity hbp needs n > 0, tau_y >= 0, m >= 0, mu_max > 0");
}

void PairSPHWendland::allocate()
{
  allocated = 1;
  const int nt = atom->ntypes;
  memory->create(setflag, nt + 1, nt + 1, "pair:setflag");
  memory->create(cutsq, nt + 1, nt + 1, "pair:cutsq");
  for (int i = 0; i <= nt; i++)
    for (int j = 0; j <= nt; j++) setflag[i][j] = 0;
}

void PairSPHWendland::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "pair_coeff for sph/wendland takes only the two type ranges");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) setflag[i][j] = 1;
}

/* ---------------------------------------------------------------------- */

void PairSPHWendland::init_style()
{
  if (!atom->rho_flag || !atom->vest_flag)
    error->all(FLERR, "pair_style sph/wendland needs atom_style sph (alone or in hybrid)");
  dim = domain->dimension;
  h = coefh * std::sqrt(static_cast<double>(dim)) * dp;
  cut = 2.0 * h;
  // eq. 11: alpha_D = 7/(4 pi h^2) in 2D, 21/(16 pi h^3) in 3D
  alpha = (dim == 2) ? 7.0 / (4.0 * M_PI * h * h) : 21.0 / (16.0 * M_PI * h * h * h);
  // dW/dr / r = -5 alpha (1 - q/2)^3 / h^2, so grad_a W_ab = fscale (1-q/2)^3 r_ab
  fscale = -5.0 * alpha / (h * h);
  B = c0 * c0 * rho0 / GAMMA;
  hdiff = 2.0 * delta * h * c0;

  is_wall.assign(atom->ntypes + 1, 0);
  for (int t : wall_types) {
    if (t < 1 || t > atom->ntypes)
      error->all(FLERR, "pair_style sph/wendland wall_type {} is not an atom type (1-{})", t, atom->ntypes);
    is_wall[t] = 1;
  }
  // wall velocities enter continuity, the viscous term and mDBC for ghost walls too
  if (!wall_types.empty() && !comm->ghost_velocity)
    error->all(FLERR, "pair_style sph/wendland with wall_type needs comm_modify vel yes");
  reach = 0.0;
  reach_type.assign(atom->ntypes + 1, 0.0);
  if (wall_model == WALL_MDBC && !wall_types.empty()) {
    const char *names[3] = {"mdbc_gx", "mdbc_gy", "mdbc_gz"};
    for (int k = 0; k < 3; k++) {
      int flag, cols;
      ighost[k] = atom->find_custom(names[k], flag, cols);
      if (ighost[k] < 0 || flag != 1 || cols != 0)
        error->all(FLERR,
                   "pair_style sph/wendland wall mdbc needs per-atom double d_{} "
                   "(fix property/atom d_mdbc_gx d_mdbc_gy d_mdbc_gz ghost yes)",
                   names[k]);
    }
    // per wall type, so that scenes giving deeper wall layers their own types keep the
    // (long) wall-fluid neighbour lists of the shallow layers short
    std::vector<double> local(atom->ntypes + 1, 0.0);
    for (int i = 0; i < atom->nlocal; i++) {
      if (!is_wall[atom->type[i]]) continue;
      double g2 = 0.0;
      for (int k = 0; k < 3; k++) g2 += atom->dvector[ighost[k]][i] * atom->dvector[ighost[k]][i];
      local[atom->type[i]] = std::max(local[atom->type[i]], std::sqrt(g2));
    }
    MPI_Allreduce(local.data(), reach_type.data(), atom->ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
    for (double r : reach_type) reach = std::max(reach, r);
  }
  if (scheme == SCHEME_EDAC && !wall_types.empty() && wall_model != WALL_MDBC)
    error->all(
        FLERR,
        "pair_style sph/wendland scheme edac needs wall mdbc (its wall pressure is the mDBC extrapolation)");
  if (porosity) {
    if (scheme == SCHEME_DELTAPLUS)
      error->all(FLERR,
                 "pair_style sph/wendland porosity yes is coupled to scheme wcsph or edac: "
                 "the delta+ ALE terms have no porosity form yet");
    int flag, cols;
    ieps = atom->find_custom("sph_eps", flag, cols);
    if (ieps < 0 || flag != 1 || cols != 0)
      error->all(FLERR,
                 "pair_style sph/wendland porosity yes needs per-atom double d_sph_eps "
                 "(fix property/atom d_sph_eps ghost yes, set by fix sph/dem/couple)");
    if (scheme == SCHEME_EDAC) {
      ideps = atom->find_custom("sph_deps", flag, cols);
      if (ideps < 0 || flag != 1 || cols != 0)
        error->all(FLERR,
                   "pair_style sph/wendland scheme edac porosity yes needs per-atom double d_sph_deps "
                   "(fix property/atom d_sph_deps, set by fix sph/dem/couple)");
    }
  }
  neighbor->add_request(this);
  if (comm->me == 0)
    utils::logmesg(
        lmp, "sph/wendland: dim {} h {:.8g} support {:.8g} B {:.8g} mDBC reach {:.8g} threads {}{}\n", dim, h,
        cut, B, reach, nthreads,
        hbp ? fmt::format(" HBP K {} n {} tau_y {} m {} viscosity cap {}", K, n_index, tau_y, m_papa, mu_max)
            : std::string());
}

double PairSPHWendland::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "pair_coeff for sph/wendland not set for types {} {}", i, j);
  // wall-fluid pairs reach from the wall particle's ghost node, 2h beyond it
  if (wall_model == WALL_MDBC && is_wall[i] != is_wall[j]) return cut + reach_type[is_wall[i] ? i : j];
  return cut;
}

/* ----------------------------------------------------------------------
   compact lists: LAMMPS rebuilds the lists before any atom has moved skin/2, so a pair (or a
   fluid particle and a fixed ghost node) farther apart than 2h + skin at the build cannot come
   within 2h before the next build. Filtering once per build leaves every pass only the pairs
   it may use, instead of rejecting the long wall-fluid entries (cutoff 2h + |g|max) each step.
------------------------------------------------------------------------- */

void PairSPHWendland::compact_lists()
{
  double **x = atom->x;
  const int *type = atom->type;
  const int *ilist = list->ilist;
  const int inum = list->inum;
  const int nall = atom->nlocal + atom->nghost;
  const bool nodes = wall_model == WALL_MDBC && !wall_types.empty();
  const double reachsq = (cut + neighbor->skin) * (cut + neighbor->skin);
  near_first.assign(inum + 1, 0);
  node_first.assign(inum + 1, 0);
  near_j.clear();
  node_j.clear();
  // a wall particle farther than 2h + skin from every fluid particle is read by no pass before
  // the next build: its ghost-node sums are skipped (its fields keep their last values)
  wall_used.assign(nall, 0.0);
  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const int iwall = is_wall[type[i]];
    near_first[ii] = static_cast<int>(near_j.size());
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const int jwall = is_wall[type[j]];
      if (iwall && jwall) continue;    // no pass uses wall-wall pairs
      double rsq = 0.0;
      for (int k = 0; k < 3; k++) rsq += (x[i][k] - x[j][k]) * (x[i][k] - x[j][k]);
      if (rsq >= reachsq) continue;
      near_j.push_back(j);
      if (iwall != jwall) wall_used[iwall ? i : j] = 1.0;
    }
  }
  near_first[inum] = static_cast<int>(near_j.size());
  if (nodes) {
    // the pair of an owned wall and a fluid particle may be listed on another process only
    comm_stage = REV_USED;
    comm->reverse_comm(this, 1);
    comm_stage = FWD_USED;
    comm->forward_comm(this, 1);
  }
  for (int ii = 0; ii < inum && nodes; ii++) {
    const int i = ilist[ii];
    const int iwall = is_wall[type[i]];
    node_first[ii] = static_cast<int>(node_j.size());
    const int *jlist = list->firstneigh[i];
    for (int jj = 0; jj < list->numneigh[i]; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      if (iwall == is_wall[type[j]]) continue;
      const int w = iwall ? i : j, f = iwall ? j : i;
      if (wall_used[w] == 0.0) continue;
      double ysq = 0.0;
      for (int k = 0; k < 3; k++) {
        const double y = x[f][k] - (x[w][k] + atom->dvector[ighost[k]][w]);
        ysq += y * y;
      }
      if (ysq < reachsq) node_j.push_back(j);
    }
  }
  node_first[inum] = static_cast<int>(node_j.size());
  lists_built = neighbor->ncalls;
}

PairSPHWendland::Span PairSPHWendland::near_pairs(int ii, int i) const
{
  if (!compact) return {list->firstneigh[i], list->numneigh[i]};
  if (step_kept) return {kept_j.data() + near_first[ii], kept_n[ii]};
  return {near_j.data() + near_first[ii], near_first[ii + 1] - near_first[ii]};
}

// before the first pair pass of a step; nothing is kept for a step of one pass, nor with full
// lists (`lists full`)
void PairSPHWendland::begin_step_pairs(bool later_passes)
{
  step_kept = false;
  keep_j = nullptr;
  if (!compact || !later_passes) return;
  if (kept_j.size() < near_j.size()) kept_j.resize(near_j.size());
  kept_n.resize(list->inum);
  keep_j = kept_j.data();
}

// after the pass that kept the pairs: the later passes of this step read them
void PairSPHWendland::end_keep_pairs()
{
  if (!keep_j) return;
  keep_j = nullptr;
  step_kept = true;
}

PairSPHWendland::Span PairSPHWendland::node_pairs(int ii, int i) const
{
  if (!compact) return {list->firstneigh[i], list->numneigh[i]};
  return {node_j.data() + node_first[ii], node_first[ii + 1] - node_first[ii]};
}

double PairSPHWendland::kernel_w(double r) const
{
  const double q = r / h;
  if (q >= 2.0) return 0.0;
  const double u = 1.0 - 0.5 * q;
  return alpha * u * u * u * u * (2.0 * q + 1.0);
}

double PairSPHWendland::kernel_f(double r) const
{
  const double q = r / h;
  if (q >= 2.0) return 0.0;
  const double u = 1.0 - 0.5 * q;
  return fscale * u * u * u;
}

// pair_write hook: energy column = W(r), force column = -dW/dr
double PairSPHWendland::single(int, int, int, int, double rsq, double, double, double &fforce)
{
  const double r = std::sqrt(rsq);
  fforce = -kernel_f(r);
  return kernel_w(r);
}

/* ---------------------------------------------------------------------- */

double PairSPHWendland::mass_of(int i) const
{
  return atom->rmass ? atom->rmass[i] : atom->mass[atom->type[i]];
}

void PairSPHWendland::grow_work()
{
  if (atom->nmax <= nmax_work) return;
  nmax_work = atom->nmax;
  memory->destroy(pressure);
  memory->destroy(mu);
  memory->destroy(gammadot);
  memory->destroy(shepard);
  memory->destroy(vol);
  memory->destroy(lsq);
  memory->destroy(muw);
  memory->destroy(vstar);
  memory->destroy(grad);
  memory->destroy(tau);
  memory->destroy(node);
  memory->destroy(pass_sums);
  memory->create(lsq, nmax_work, "sph/wendland:lsq");
  memory->create(muw, nmax_work, "sph/wendland:muw");
  if (scheme != SCHEME_EDAC) memory->create(pass_sums, 8 * nmax_work, "sph/wendland:pass_sums");
  memory->create(pressure, nmax_work, "sph/wendland:pressure");
  memory->create(mu, nmax_work, "sph/wendland:mu");
  memory->create(gammadot, nmax_work, "sph/wendland:gammadot");
  memory->create(shepard, nmax_work, "sph/wendland:shepard");
  memory->create(vol, nmax_work, "sph/wendland:vol");
  memory->create(vstar, nmax_work, 3, "sph/wendland:vstar");
  memory->create(grad, nmax_work, GRAD, "sph/wendland:grad");
  memory->create(tau, nmax_work, 6, "sph/wendland:tau");
  memory->create(node, nmax_work, NODE, "sph/wendland:node");
  if (scheme == SCHEME_EDAC) {
    memory->destroy(pavg);
    memory->destroy(nsum);
    memory->destroy(ahat);
    memory->create(pavg, nmax_work, "sph/wendland:pavg");
    memory->create(nsum, nmax_work, "sph/wendland:nsum");
    // columns 3 and 4: the average pressure's sums, beside G_a so that a pair scatters one row
    memory->create(ahat, nmax_work, 5, "sph/wendland:ahat");
  }
  if (scheme == SCHEME_DELTAPLUS) {
    memory->destroy(dshift);
    memory->create(dshift, nmax_work, 3, "sph/wendland:dshift");
  }
}

void PairSPHWendland::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  grow_work();
  const int nall = atom->nlocal + atom->nghost;
  const int *type = atom->type;
  double **v = atom->v;
  ncapped = nfallback = 0.0;
  if (compact && (lists_built != neighbor->ncalls || (int)near_first.size() != list->inum + 1))
    compact_lists();
  const bool gradients = hbp || sps || rate_output || shepard_output;
  begin_step_pairs(scheme != SCHEME_WCSPH || gradients);
  if (scheme == SCHEME_EDAC) {
    edac_compute();
    if (vflag_fdotr) virial_fdotr_compute();
    return;
  }

  if (wall_model == WALL_MDBC && !wall_types.empty()) wall_density_and_velocity();
  else
    for (int i = 0; i < nall; i++)
      if (is_wall[type[i]]) std::memcpy(vstar[i], v[i], 3 * sizeof(double));

  const double *rho = atom->rho;
  eps = porosity ? atom->dvector[ieps] : nullptr;
#pragma omp parallel for num_threads(nthreads) if (nthreads > 1) schedule(static)
  for (int i = 0; i < nall; i++) {
    const double x = rho[i] / (rho0 * (eps ? eps[i] : 1.0)), x2 = x * x, x4 = x2 * x2;
    pressure[i] = B * (x4 * x2 * x - 1.0);    // eq. 14, gamma = 7 without pow()
    gammadot[i] = 0.0;
    shepard[i] = 0.0;
    mu[i] = mu0;
  }
  if (gradients) velocity_gradients();
  pack_state(true);
  pair_forces();
  if (scheme == SCHEME_DELTAPLUS) deltaplus_compute();

  pvector[0] = ncapped;
  pvector[1] = nfallback;
  if (vflag_fdotr) virial_fdotr_compute();
}

/* ----------------------------------------------------------------------
   mDBC (English et al. 2022): each wall particle's density is extrapolated, to first order,
   from the fluid around its ghost node (wall position + the scene's vector to the node), and
   its velocity for the viscous term mirrors the ghost-node fluid velocity: 2 v_wall - v_node.
------------------------------------------------------------------------- */

void PairSPHWendland::wall_density_and_velocity()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  double **x = atom->x;
  double **vest = atom->vest;
  const double *rho = atom->rho;
  // the extrapolated wall field: the density (WCSPH, pressure from the EOS) or the EDAC pressure
  const double *field = scheme == SCHEME_EDAC ? atom->esph : atom->rho;
  const double *e = porosity ? atom->dvector[ieps] : nullptr;    // walls keep eps = 1
  const int *type = atom->type;
  const double *gv[3] = {atom->dvector[ighost[0]], atom->dvector[ighost[1]], atom->dvector[ighost[2]]};
  const double cutsq_k = cut * cut;

  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int newton = force->newton_pair;
  const double inv_h = 1.0 / h;
  for (int i = 0; i < nall; i++) {
    std::memset(node[i], 0, NODE * sizeof(double));
    vol[i] = (rmass ? rmass[i] : mass[type[i]]) / rho[i];
  }
  const SumTarget sums[1] = {{node[0], NODE, true}};
  threaded_rows(node_offsets(), 1, sums, [&](int ii0, int ii1, double *const *out) {
    double *nodes = out[0];
    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const int iwall = is_wall[type[i]];
      // a wall row sums into its own node locally; a fluid row adds to each wall neighbour's
      double own[NODE] = {};
      const Span js = node_pairs(ii, i);
      for (int jj = 0; jj < js.n; jj++) {
        const int j = js.j[jj] & NEIGHMASK;
        if (iwall == is_wall[type[j]]) continue;
        const int w = iwall ? i : j;
        const int f = iwall ? j : i;
        if (w >= nlocal && !newton) continue;
        double y[3], rsq = 0.0;
        for (int k = 0; k < 3; k++) {
          y[k] = x[f][k] - (x[w][k] + gv[k][w]);
          rsq += y[k] * y[k];
        }
        if (rsq >= cutsq_k) continue;
        const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q, u3 = u * u * u;
        const double wv = alpha * u3 * u * (2.0 * q + 1.0) * vol[f];
        // scaled by h so every matrix entry is O(1) and det_min is dimensionless
        const double fg = -fscale * u3 * h * vol[f];
        double *s = iwall ? own : nodes + static_cast<size_t>(w) * NODE;
        const double ff = e ? field[f] / e[f] : field[f];
        const double *vf = vest[f];
        s[0] += wv;
        s[16] += ff * wv;
        for (int c = 0; c < 3; c++) s[20 + 4 * c] += vf[c] * wv;
        for (int k = 0; k < 3; k++) {
          const double yh = y[k] * inv_h, gk = fg * y[k];
          s[1 + k] += yh * wv;
          s[4 * (1 + k)] += gk;
          s[17 + k] += ff * gk;
          for (int c = 0; c < 3; c++) s[21 + 4 * c + k] += vf[c] * gk;
          for (int l = 0; l < 3; l++) s[4 * (1 + k) + 1 + l] += gk * y[l] * inv_h;
        }
      }
      if (iwall)
        for (int k = 0; k < NODE; k++) nodes[static_cast<size_t>(i) * NODE + k] += own[k];
    }
  });
  if (force->newton_pair) {
    comm_stage = REV_NODE;
    comm->reverse_comm(this, NODE);
  }
  for (int i = 0; i < nlocal; i++)
    if (is_wall[type[i]] && (!compact || wall_used[i] != 0.0)) solve_wall_node(i);
  comm_stage = FWD_WALL;
  comm->forward_comm(this, 4);
}

void PairSPHWendland::solve_wall_node(int i)
{
  const double *s = node[i];
  double **v = atom->v;
  const int n = dim + 1;
  // 2D uses rows/columns x, y of the 4x4 layout (indices 0, 1, 2)
  double a[4][4] = {}, b[4][4] = {};
  for (int r = 0; r < n; r++) {
    for (int c = 0; c < n; c++) a[r][c] = s[4 * r + c];
    b[r][0] = s[16 + r];
    for (int c = 0; c < 3; c++) b[r][1 + c] = s[20 + 4 * c + r];
  }
  const double shep = s[0];
  double gvec[3];
  for (int k = 0; k < 3; k++) gvec[k] = atom->dvector[ighost[k]][i];
  const double det = solve_small(a, b, n, 4);
  const bool edac_p = scheme == SCHEME_EDAC;
  double rho_node, grad_term = 0.0, vnode[3];
  if (std::fabs(det) > det_min) {
    rho_node = b[0][0];
    // the EDAC wall pressure is the node's (zero normal gradient, as Adami et al. 2012 without
    // a wall-normal body force): carrying a noisy pressure gradient the ghost vector's length
    // (up to 2 nw dp) back to the deep layers set off a pressure instability there
    if (!edac_p)
      for (int k = 0; k < dim; k++) grad_term -= b[1 + k][0] * gvec[k] / h;
    for (int c = 0; c < 3; c++) vnode[c] = b[0][1 + c];
  } else if (shep > 0.0) {
    // ill-conditioned (few fluid neighbours): zeroth-order Shepard interpolation
    nfallback += 1.0;
    rho_node = s[16] / shep;
    for (int c = 0; c < 3; c++) vnode[c] = s[20 + 4 * c] / shep;
  } else {
    rho_node = edac_p ? 0.0 : rho0;
    for (int c = 0; c < 3; c++) vnode[c] = v[i][c];
  }
  (edac_p ? atom->esph : atom->rho)[i] = rho_node + grad_term;
  for (int c = 0; c < 3; c++) vstar[i][c] = 2.0 * v[i][c] - vnode[c];
}

/* ----------------------------------------------------------------------
   velocity gradient (grad v)_kl = sum_b V_b (v_b - v_a)_k (grad_a W_ab)_l, then the shear
   rate sqrt(2 D:D), the effective viscosity (eq. 16) and the SPS stress (eq. 18)
------------------------------------------------------------------------- */

void PairSPHWendland::velocity_gradients()
{
  const bool walls = !wall_types.empty();
  if (shepard_output) {
    if (dim == 2) walls ? gradient_sums<true, 2, true>() : gradient_sums<false, 2, true>();
    else walls ? gradient_sums<true, 3, true>() : gradient_sums<false, 3, true>();
  } else {
    if (dim == 2) walls ? gradient_sums<true, 2, false>() : gradient_sums<false, 2, false>();
    else walls ? gradient_sums<true, 3, false>() : gradient_sums<false, 3, false>();
  }
  if (force->newton_pair) {
    comm_stage = REV_GRAD;
    comm->reverse_comm(this, NGRAD);
  }
  const int *type = atom->type;
  if (sps) sps_lengths();
  const int nlocal = atom->nlocal;
  int capped = 0;
#pragma omp parallel for num_threads(nthreads) if (nthreads > 1) schedule(static) reduction(+ : capped)
  for (int i = 0; i < nlocal; i++) {
    shepard[i] = grad[i][6];
    if (!is_wall[type[i]]) capped += effective_viscosity(i);
  }
  ncapped += capped;
  if (wall_function) wall_viscosities();
  // ghosts need only what the force pass reads: the HBP or eddy viscosity, the SPS stress and
  // the wall pairs' viscosity (the wall function's, or the laminar part of the eddy form's)
  const int nvisc = (mu_varies() ? 1 : 0) + (sps_stress() ? 6 : 0) + (wall_pair_viscosity() ? 1 : 0);
  if (nvisc == 0) return;
  comm_stage = FWD_VISC;
  comm->forward_comm(this, nvisc);
}

// The strain rate D = sym(grad v), with (grad v)_kl = Sum_b V_b (v_b - v_a)_k (grad_a W_ab)_l,
// into grad[a][0..5] (xx yy zz xy xz yz), and the Shepard sum (self included) into grad[a][6].
// Only D is needed (shear rate, SPS), which halves the per-pair stores of a full gradient.
// Walls use their no-slip velocity. Blocked like the force pass (pair_forces_t).
template <bool WALLS, int DIM, bool SHEP> void PairSPHWendland::gradient_sums()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton = force->newton_pair;
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, fs = fscale, a = alpha;
  // stored components: 2D xx yy xy (slots 0 1 3), 3D all six
  constexpr int NC = DIM == 2 ? 3 : 6;
  constexpr int slot[6] = {0, 1, DIM == 2 ? 3 : 2, 3, 4, 5};
  pack_state(scheme != SCHEME_EDAC);
  const State *st = state.data();
  const unsigned char *wall = wall_atom.data();
  for (int i = 0; i < nall; i++) std::memset(grad[i], 0, GRAD * sizeof(double));

  const SumTarget sums[1] = {{grad[0], GRAD, false}};
  int *const keep = keep_j;
  threaded_rows(near_offsets(), 1, sums, [&](int ii0, int ii1, double *const *out) {
    double *grads = out[0];
    alignas(64) double dx[BLOCK], dy[BLOCK], dz[BLOCK], ux[BLOCK], uy[BLOCK], uz[BLOCK];
    alignas(64) double volj[BLOCK], use[BLOCK], p[NC + 1][BLOCK];
    int jidx[BLOCK];
    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const State &si = st[i];
      const int iwall = WALLS ? wall[i] : 0;
      const double voli = si.m * si.inv_rho;
      double gi[NC + 1] = {};
      if (SHEP) gi[NC] = alpha * voli;
      const Span js = near_pairs(ii, i);
      int *kept = keep ? keep + near_first[ii] : nullptr, nkept = 0;
      for (int j0 = 0; j0 < js.n; j0 += BLOCK) {
        const int nb = std::min(BLOCK, js.n - j0);
        for (int k = 0; k < nb; k++) {
          const int j = js.j[j0 + k] & NEIGHMASK;
          const State &sj = st[j];
          jidx[k] = j;
          dx[k] = si.x - sj.x;
          dy[k] = si.y - sj.y;
          dz[k] = si.z - sj.z;
          ux[k] = sj.vvx - si.vvx;
          uy[k] = sj.vvy - si.vvy;
          uz[k] = sj.vvz - si.vvz;
          volj[k] = sj.m * sj.inv_rho;
          use[k] = (WALLS && iwall && wall[j]) ? 0.0 : 1.0;
        }
        for (int k = nb; k < BLOCK; k++)
          dx[k] = dy[k] = dz[k] = ux[k] = uy[k] = uz[k] = volj[k] = use[k] = 0.0;
        for (int k = 0; k < BLOCK; k++) {
          const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
          const double inside = rsq < cutsq_k ? use[k] : 0.0;
          use[k] = inside;
          const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q, u3 = u * u * u * inside;
          const double F = fs * u3;
          const double fx = ux[k] * F, fy = uy[k] * F;
          p[0][k] = fx * dx[k];
          p[1][k] = fy * dy[k];
          if (DIM == 2) {
            p[2][k] = 0.5 * (fx * dy[k] + fy * dx[k]);
          } else {
            const double fz = uz[k] * F;
            p[2][k] = fz * dz[k];
            p[3][k] = 0.5 * (fx * dy[k] + fy * dx[k]);
            p[4][k] = 0.5 * (fx * dz[k] + fz * dx[k]);
            p[5][k] = 0.5 * (fy * dz[k] + fz * dy[k]);
          }
          if (SHEP) p[NC][k] = a * u3 * u * (2.0 * q + 1.0);
        }
        for (int k = 0; k < nb; k++) {
          for (int c = 0; c < NC + SHEP; c++) gi[c] += volj[k] * p[c][k];
          const int j = jidx[k];
          if (kept) {
            kept[nkept] = j;
            nkept += use[k] != 0.0;
          }
          if (newton || j < nlocal) {
            double *gj = grads + static_cast<size_t>(j) * GRAD;
            for (int c = 0; c < NC; c++) gj[slot[c]] += voli * p[c][k];
            if (SHEP) gj[6] += voli * p[NC][k];
          }
        }
      }
      double *g = grads + static_cast<size_t>(i) * GRAD;
      for (int c = 0; c < NC; c++) g[slot[c]] += gi[c];
      g[6] += gi[NC];
      if (kept) kept_n[ii] = nkept;
    }
  });
  end_keep_pairs();
}

// l^2 of the SPS length per local atom, once per step, not per pair: C_s dp (smagorinsky) or
// Nikuradse's pipe mixing length R (0.14 - 0.08 xi^2 - 0.06 xi^4), xi = r/R (0 beyond the wall),
// either times van Driest's 1 - exp(-y+/A+), y the distance inside the wall cylinder and
// y+ = y u_tau / nu with the laminar viscosity mu0 / rho0
void PairSPHWendland::sps_lengths()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  const double smag = cs_smag * dp;
  const double scale = sps_damping ? damp_utau * rho0 / (mu0 * damp_aplus) : 0.0;
  for (int i = 0; i < nlocal; i++) {
    double l = smag;
    if (sps_length == SPS_NIKURADSE || sps_damping) {
      const double r = cyl.radius(x[i]);
      if (sps_length == SPS_NIKURADSE) {
        const double xi2 = std::min(r / cyl.r, 1.0) * std::min(r / cyl.r, 1.0);
        l = cyl.r * (0.14 - 0.08 * xi2 - 0.06 * xi2 * xi2);
      }
      if (sps_damping) l *= -std::expm1(-std::max(cyl.r - r, 0.0) * scale);
    }
    lsq[i] = l * l;
  }
}

// u+ of Spalding's law where y+ u+ = re (= u y / nu): Newton on g(u+) = u+ y+(u+) - re, y+(u+)
// Spalding's, increasing in u+, from the sublayer's u+ = sqrt(re), which lies above the root
static double spalding_uplus(double re, double kappa, double b)
{
  const double kb = std::exp(-kappa * b);
  double up = std::sqrt(re);
  for (int it = 0; it < 50; it++) {
    const double k = kappa * up, ek = std::exp(k);
    const double yp = up + kb * (ek - 1.0 - k - 0.5 * k * k - k * k * k / 6.0);
    const double dyp = 1.0 + kb * kappa * (ek - 1.0 - k - 0.5 * k * k);
    const double step = (up * yp - re) / (yp + up * dyp);
    up -= step;
    if (std::fabs(step) < 1e-12 * up) break;
  }
  return up;
}

// The wall function: each local fluid atom's viscosity in its pairs with wall atoms (no eddy
// viscosity with `sps_form viscosity`); mu0 beyond `wall_reach`. The discrete viscous term gives
// a wall stress of about muw u / y at a particle's speed u along the wall and distance y.
// - Per particle (default): muw = mu0 y+/u+ (at least mu0), y+ and u+ of Spalding's law at the
//   particle's own u and y, so the stress is rho u_tau^2 where the first particles sit beyond
//   the viscous sublayer (y+ > 5).
// - `wall_sample Y1 Y2` (Schumann's model): one stress tau = rho0 u_tau^2 from Spalding's law at
//   the mean speed and distance of the fluid between Y1 and Y2 from the wall (all ranks), and
//   muw = tau y / max(u, U_m / 10) for each particle, so that every wall pair carries tau
//   whatever the speed of the particle next to the wall (SPH's near-wall particles run at the
//   kernel's average over a spacing, faster than the sublayer). Without fluid in the band, mu0.
void PairSPHWendland::wall_viscosities()
{
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  double **x = atom->x, **v = atom->vest;
  const double nu = mu0 / rho0;
  const int a = (cyl.axis + 1) % 3, b = (cyl.axis + 2) % 3;    // the two axes across the cylinder
  // the distance from the wall and the speed along it (the velocity less its radial part)
  auto wall_speed = [&](int i, double &y) {
    const double ya = x[i][a] - cyl.c[0], yb = x[i][b] - cyl.c[1], r = std::hypot(ya, yb);
    y = cyl.r - r;
    if (r <= 0.0) return 0.0;
    const double vr = (v[i][a] * ya + v[i][b] * yb) / r;
    return std::sqrt(std::max(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2] - vr * vr, 0.0));
  };
  const bool sampled = wf_y2 > 0.0;
  double um = 0.0;
  if (sampled) {
    double local[3] = {0.0, 0.0, 0.0}, all[3];    // speed, distance, count in the band
    for (int i = 0; i < nlocal; i++) {
      if (is_wall[type[i]]) continue;
      double y;
      const double u = wall_speed(i, y);
      if (y < wf_y1 || y > wf_y2) continue;
      local[0] += u;
      local[1] += y;
      local[2] += 1.0;
    }
    MPI_Allreduce(local, all, 3, MPI_DOUBLE, MPI_SUM, world);
    wf_tau = 0.0;
    if (all[2] > 0.0) {
      um = all[0] / all[2];
      const double re = um * (all[1] / all[2]) / nu;
      if (re > 0.0) {
        const double utau = um / spalding_uplus(re, wf_kappa, wf_b);
        wf_tau = rho0 * utau * utau;
      }
    }
  }
  for (int i = 0; i < nlocal; i++) {
    muw[i] = mu0;
    if (is_wall[type[i]]) continue;
    double y;
    const double u = wall_speed(i, y);
    if (y <= 0.0 || y > wf_reach) continue;
    if (sampled) {
      if (wf_tau > 0.0) muw[i] = wf_tau * y / std::max(u, 0.1 * um);
      continue;
    }
    const double re = u * y / nu;    // y+ u+ = u y / nu
    if (re <= 25.0) continue;    // y+ <= 5: the viscous sublayer, u+ = y+
    const double up = spalding_uplus(re, wf_kappa, wf_b);
    muw[i] = mu0 * std::max(re / (up * up), 1.0);
  }
}

// returns 1 where the HBP viscosity was capped at mu_max
int PairSPHWendland::effective_viscosity(int i)
{
  int capped = 0;
  const double *g = grad[i];
  const double D[3][3] = {{g[0], g[3], g[4]}, {g[3], g[1], g[5]}, {g[4], g[5], g[2]}};
  double dd = 0.0;
  for (int k = 0; k < 3; k++)
    for (int l = 0; l < 3; l++) dd += D[k][l] * D[k][l];
  // sqrt(2 D:D) is the true shear rate in simple shear
  const double rate = std::sqrt(2.0 * dd);
  gammadot[i] = rate;
  if (hbp) {
    // eq. 16 with gamma_dot = sqrt(2 D:D): tau = K rate^n + tau_y (1 - exp(-m rate)), so the
    // paper's 1/2 (which goes with DualSPHysics' strain-rate norm) is not applied here
    double visc;
    if (rate > 0.0) visc = K * std::pow(rate, n_index - 1.0) - tau_y * std::expm1(-m_papa * rate) / rate;
    else
      visc = (n_index < 1.0 ? std::numeric_limits<double>::infinity() : (n_index == 1.0 ? K : 0.0)) +
          tau_y * m_papa;
    if (visc > mu_max) {
      visc = mu_max;
      capped = 1;
    }
    mu[i] = visc;
  }
  if (sps && sps_form == SPS_VISCOSITY) {
    // the eddy viscosity in the laminar term: mu_i = mu_i (laminar or HBP) + rho nu_SPS. Walls
    // carry none (as they carry no SPS stress): a fluid-wall pair takes the laminar part, muw
    const double r = atom->rho[i] / (porosity ? atom->dvector[ieps][i] : 1.0);
    muw[i] = hbp ? mu[i] : mu0;
    mu[i] = muw[i] + r * lsq[i] * rate;
  } else if (sps) {
    // eq. 18 with nu_SPS = l^2 |S|, |S| = sqrt(2 S:S); Voigt order xx yy zz xy xz yz. The
    // isotropic part C_I l^2 |S|^2 is the Smagorinsky closure's; a mixing length has none.
    const double nut = lsq[i] * rate;
    const double tr = (D[0][0] + D[1][1] + D[2][2]) / 3.0;
    const double iso =
        sps_length == SPS_SMAGORINSKY ? 2.0 / 3.0 * ci_sps / (cs_smag * cs_smag) * lsq[i] * rate * rate : 0.0;
    const double r = atom->rho[i] / (porosity ? atom->dvector[ieps][i] : 1.0);
    tau[i][0] = r * (2.0 * nut * (D[0][0] - tr) - iso);
    tau[i][1] = r * (2.0 * nut * (D[1][1] - tr) - iso);
    tau[i][2] = r * (2.0 * nut * (D[2][2] - tr) - iso);
    tau[i][3] = r * 2.0 * nut * D[0][1];
    tau[i][4] = r * 2.0 * nut * D[0][2];
    tau[i][5] = r * 2.0 * nut * D[1][2];
  }
  return capped;
}

/* ---------------------------------------------------------------------- */

namespace {
// binomial series coefficients of (1 + x)^(1/gamma): c_{k+1} = c_k (1/gamma - k) / (k + 1)
constexpr double binom_coeff(int k)
{
  double c = 1.0;
  for (int m = 0; m < k; m++) c *= (1.0 / GAMMA - m) / (m + 1);
  return c;
}

// (1 + x)^(1/gamma) - 1. Within 2h the argument rho0 g dz / (P + B) is a few 1e-3 for the
// pipe scenes, where pow() in the inner loop cost 40 % of the pair time; the 3-term series
// truncates at c4 x^4, below 3e-7 relative for |x| <= 1e-2 (3e-8 at the pipe scenes' 3e-3),
// far below what the diffusion term can feel: it multiplies a density step of order 1e-3 rho0.
constexpr double SERIES_MAX = 1.0e-2;
inline double tait_series(double x)
{
  constexpr double c1 = binom_coeff(1), c2 = binom_coeff(2), c3 = binom_coeff(3);
  return x * (c1 + x * (c2 + x * c3));
}

inline double tait_step(double x)
{
  if (std::fabs(x) > SERIES_MAX) return std::pow(1.0 + x, 1.0 / GAMMA) - 1.0;
  return tait_series(x);
}
}    // namespace

void PairSPHWendland::pair_forces()
{
  const bool walls = !wall_types.empty();
  const bool hydro =
      diffusion == DIFF_FOURTAKAS && (gravity[0] != 0.0 || gravity[1] != 0.0 || gravity[2] != 0.0);
  int diff = diffusion == DIFF_NONE ? 0 : (hydro ? 2 : 1);
  if (diff == 2) {
    // when every pair's argument is within the series' range, the inner loop needs no branch
    double pb_min = std::numeric_limits<double>::max();
    const int nall = atom->nlocal + atom->nghost;
    for (int i = 0; i < nall; i++) pb_min = std::min(pb_min, pressure[i] + B);
    const double gmax =
        rho0 * std::sqrt(gravity[0] * gravity[0] + gravity[1] * gravity[1] + gravity[2] * gravity[2]) * cut;
    if (pb_min <= 0.0 || gmax / pb_min > SERIES_MAX) diff = 3;
  }
  // deltaplus: the shifting sums are taken in the same pass (pair_sph_wendland_deltaplus.cpp)
  const bool shift = scheme == SCHEME_DELTAPLUS;
  // the branches that do not depend on j become template parameters of the inner loop
  const bool stress = sps_stress();
  if (porosity) {
    // the coupled scenes: walls or a periodic box, no SPS (WCSPH runs laminar coupled cases)
    if (walls)
      stress ? pair_forces_diff<true, true, true, false>(diff)
             : pair_forces_diff<true, false, true, false>(diff);
    else
      stress ? pair_forces_diff<false, true, true, false>(diff)
             : pair_forces_diff<false, false, true, false>(diff);
  } else if (shift) {
    if (walls)
      stress ? pair_forces_diff<true, true, false, true>(diff)
             : pair_forces_diff<true, false, false, true>(diff);
    else
      stress ? pair_forces_diff<false, true, false, true>(diff)
             : pair_forces_diff<false, false, false, true>(diff);
  } else if (walls) {
    if (stress) pair_forces_diff<true, true, false, false>(diff);
    else pair_forces_diff<true, false, false, false>(diff);
  } else {
    if (stress) pair_forces_diff<false, true, false, false>(diff);
    else pair_forces_diff<false, false, false, false>(diff);
  }
}

template <bool WALLS, bool SPS, bool POROUS, bool SHIFT> void PairSPHWendland::pair_forces_diff(int diff)
{
  // per-particle viscosity differs from mu0 (HBP, or the eddy viscosity of `sps_form viscosity`;
  // the stress form acts through tau), or a wall function's
  const bool var = var_viscosity();
  if (diff == 0)
    var ? pair_forces_t<WALLS, SPS, 0, true, POROUS, SHIFT>()
        : pair_forces_t<WALLS, SPS, 0, false, POROUS, SHIFT>();
  else if (diff == 1)
    var ? pair_forces_t<WALLS, SPS, 1, true, POROUS, SHIFT>()
        : pair_forces_t<WALLS, SPS, 1, false, POROUS, SHIFT>();
  else if (diff == 2)
    var ? pair_forces_t<WALLS, SPS, 2, true, POROUS, SHIFT>()
        : pair_forces_t<WALLS, SPS, 2, false, POROUS, SHIFT>();
  else
    var ? pair_forces_t<WALLS, SPS, 3, true, POROUS, SHIFT>()
        : pair_forces_t<WALLS, SPS, 3, false, POROUS, SHIFT>();
}

void PairSPHWendland::pack_state(bool wcsph)
{
  const int nall = atom->nlocal + atom->nghost;
  double **x = atom->x;
  double **v = atom->v;
  double **vest = atom->vest;
  const double *rho = atom->rho;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const double *e = porosity ? atom->dvector[ieps] : nullptr;
  if ((int)state.size() < nall) {
    state.resize(nall);
    wall_atom.resize(nall);
  }
#pragma omp parallel for num_threads(nthreads) if (nthreads > 1) schedule(static)
  for (int i = 0; i < nall; i++) {
    State &s = state[i];
    const int w = is_wall[type[i]];
    wall_atom[i] = w;
    const double *vv = w ? vstar[i] : vest[i];
    const double *vc = w ? v[i] : vest[i];
    s.x = x[i][0];
    s.y = x[i][1];
    s.z = x[i][2];
    s.m = rmass ? rmass[i] : mass[type[i]];
    s.vvx = vv[0];
    s.vvy = vv[1];
    s.vvz = vv[2];
    s.rho = rho[i];
    s.vcx = vc[0];
    s.vcy = vc[1];
    s.vcz = vc[2];
    s.inv_rho = 1.0 / rho[i];
    s.p = pressure[i];
    s.aux = wcsph ? 1.0 / (pressure[i] + B) : s.m * s.inv_rho;
    s.mu = mu[i];
    s.aux2 = wcsph ? (e ? rho[i] / e[i] : rho[i]) : 1.0 / s.m;
  }
}

// DIFF: 0 none, 1 Molteni-Colagrossi, 2 Fourtakas with the hydrostatic correction by the
// series alone, 3 Fourtakas with pow() where the series' range is exceeded. POROUS: rho is
// the superficial density eps rho (see the header).
// Each row's neighbours go in blocks of BLOCK: gathered into local arrays, the pair terms
// computed in a branch-free loop that the compiler vectorises (pairs beyond 2h and wall-wall
// pairs get F = 0), then summed into i and scattered to j in list order. SHIFT: also the delta+
// shifting sums into dshift, sum_b [1 + R (W_ab/W(dp))^n] grad_a W_ab V_b over fluid and wall
// neighbours, for fluid particles only.
template <bool WALLS, bool SPS, int DIFF, bool VARVISC, bool POROUS, bool SHIFT>
void PairSPHWendland::pair_forces_t()
{
  const int nlocal = atom->nlocal;
  const State *st = state.data();
  const unsigned char *wall = wall_atom.data();
  const int newton = force->newton_pair;
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, inv_rho0 = 1.0 / rho0;
  const double eta2 = ETA2_FACTOR * h * h;
  const double visc0 = 4.0 * mu0 * inv_rho0;    // 4 nu0 of eq. 17
  const double *muwall = wall_pair_viscosity() ? muw : mu;    // a fluid's viscosity in its wall pairs
  const double g[3] = {rho0 * gravity[0], rho0 * gravity[1], rho0 * gravity[2]};
  const double fs = fscale, hd = hdiff, a = alpha;
  const double inv_wdp = SHIFT ? 1.0 / kernel_w(dp) : 0.0;

  // the pass's sums per atom in one row of NA (force, density rate, SHIFT: shifting sum), so that
  // a scattered pair touches one cache line; added to f, drho and dshift after the rows
  constexpr int NA = SHIFT ? 8 : 4;
  const int nall = nlocal + atom->nghost;
  double *const acc = pass_sums;
  std::memset(acc, 0, sizeof(double) * NA * nall);
  const SumTarget sums[1] = {{acc, NA, false}};
  int *const keep = keep_j;
  threaded_rows(near_offsets(), 1, sums, [&](int ii0, int ii1, double *const *out) {
    double *const sum = out[0];
    Block b;
    alignas(64) double auxj[BLOCK], trj[BLOCK], epj[BLOCK], v4[BLOCK], dcx[BLOCK], dcy[BLOCK], dcz[BLOCK];
    alignas(64) double use[BLOCK], fluid[BLOCK], t[6][BLOCK];
    alignas(64) double ofx[BLOCK], ofy[BLOCK], ofz[BLOCK], odi[BLOCK], odj[BLOCK];
    alignas(64) double osi[BLOCK], osj[BLOCK];    // SHIFT: the shifting sums' factors for i and j
    int jfluid[BLOCK];

    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const State &si = st[i];
      const int iwall = WALLS ? wall[i] : 0;
      // walls: no-slip velocity in the viscous term, their own velocity in continuity
      const double rhoi = si.rho, inv_rhoi = si.inv_rho, pi = si.p;
      const double epsi = POROUS ? eps[i] : 1.0, trhoi = si.aux2;
      const double mi = si.m, voli = mi * inv_rhoi;
      const double inv_pbi = si.aux;
      const double mui = si.mu, muwi = muwall[i];
      const double *taui = tau[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, drhoi = 0.0, sxi = 0.0, syi = 0.0, szi = 0.0;
      const Span js = near_pairs(ii, i);
      int *kept = keep ? keep + near_first[ii] : nullptr, nkept = 0;
      for (int j0 = 0; j0 < js.n; j0 += BLOCK) {
        const int nb = std::min(BLOCK, js.n - j0);
        for (int k = 0; k < nb; k++) {
          const int j = js.j[j0 + k] & NEIGHMASK;
          const State &sj = st[j];
          const int jwall = WALLS ? wall[j] : 0;
          b.gather(k, j, si, sj);
          if (DIFF >= 2) auxj[k] = sj.aux;
          // without walls or porosity the two velocities and the two densities are the same
          if (POROUS) trj[k] = sj.aux2;
          epj[k] = POROUS ? eps[j] : 1.0;
          if (WALLS) {
            dcx[k] = si.vcx - sj.vcx;
            dcy[k] = si.vcy - sj.vcy;
            dcz[k] = si.vcz - sj.vcz;
          }
          use[k] = (WALLS && iwall && jwall) ? 0.0 : 1.0;
          fluid[k] = (iwall || jwall) ? 0.0 : 1.0;
          if (SHIFT) jfluid[k] = !jwall;
          if (VARVISC) {
            // per-particle viscosity: 4 nu0 -> 2 (mu_i + mu_j) / rho0; a fluid-wall pair takes
            // the fluid's wall viscosity (its own without a wall function)
            v4[k] = 4.0 * inv_rho0 * (jwall ? muwi : (iwall ? muwall[j] : 0.5 * (mui + sj.mu)));
          }
          if (SPS) {
            // walls carry no SPS stress
            for (int c = 0; c < 6; c++) t[c][k] = (iwall ? 0.0 : taui[c]) + (jwall ? 0.0 : tau[j][c]);
          }
        }
        for (int k = nb; k < BLOCK; k++) {
          b.pad(k);
          dcx[k] = dcy[k] = dcz[k] = auxj[k] = v4[k] = use[k] = fluid[k] = 0.0;
          trj[k] = epj[k] = 1.0;
          if (SPS)
            for (int c = 0; c < 6; c++) t[c][k] = 0.0;
        }
        for (int k = 0; k < BLOCK; k++) {
          const double r2 = b.dx[k] * b.dx[k] + b.dy[k] * b.dy[k] + b.dz[k] * b.dz[k];
          const double q = std::sqrt(r2) * inv_h, u = 1.0 - 0.5 * q;
          // grad_i W_ij = F (x_i - x_j)
          const double inside = r2 < cutsq_k ? use[k] : 0.0;
          use[k] = inside;
          const double F = fs * u * u * u * inside;
          const double rr = inv_rhoi * b.irj[k];
          // eq. 15 symmetric pressure term
          const double fpair = -(pi + b.pj[k]) * rr * F;
          // eq. 17 first term; POROUS: 2 / (eps_i + eps_j) turns eps div tau of the
          // superficial sums into div tau
          const double visc = (VARVISC ? v4[k] : visc0) * F * r2 / ((rhoi + b.rhoj[k]) * (r2 + eta2)) *
              (POROUS ? 2.0 / (epsi + epj[k]) : 1.0);
          double fx = fpair * b.dx[k] + visc * b.dvx[k];
          double fy = fpair * b.dy[k] + visc * b.dvy[k];
          double fz = fpair * b.dz[k] + visc * b.dvz[k];
          if (SPS) {
            // eq. 17 second term, (tau_a + tau_b) / (rho_a rho_b) . grad W
            const double sc = rr * F;
            fx += sc * (t[0][k] * b.dx[k] + t[3][k] * b.dy[k] + t[4][k] * b.dz[k]);
            fy += sc * (t[3][k] * b.dx[k] + t[1][k] * b.dy[k] + t[5][k] * b.dz[k]);
            fz += sc * (t[4][k] * b.dx[k] + t[5][k] * b.dy[k] + t[2][k] * b.dz[k]);
          }
          const double mm = mi * b.mj[k];
          ofx[k] = mm * fx;
          ofy[k] = mm * fy;
          ofz[k] = mm * fz;
          // eq. 12 first term
          const double vdx = WALLS ? dcx[k] * b.dx[k] + dcy[k] * b.dy[k] + dcz[k] * b.dz[k]
                                   : b.dvx[k] * b.dx[k] + b.dvy[k] * b.dy[k] + b.dvz[k] * b.dz[k];
          double drho_i = b.mj[k] * F * vdx, drho_j = mi * F * vdx;
          if (DIFF > 0) {
            // eq. 12-13 density diffusion between fluid particles; (x_b - x_a).grad_a W = -F r^2.
            // The hydrostatic density step is the Tait EOS's answer to the pressure step of
            // eq. 13, about each particle's own state: rho_a [(1 + dP/(P_a + B))^(1/gamma) - 1].
            // A hydrostatic Tait column is then an exact fixed point; the form about rho0 pulls
            // the density towards a linear profile.
            double hji = 0.0, hij = 0.0;
            if (DIFF >= 2) {
              const double gdx = g[0] * b.dx[k] + g[1] * b.dy[k] + g[2] * b.dz[k];    // P^H_j - P^H_i = -gdx
              if (DIFF == 2) {
                hji = trhoi * tait_series(-gdx * inv_pbi);
                hij = (POROUS ? trj[k] : b.rhoj[k]) * tait_series(gdx * auxj[k]);    // aux = 1 / (P_j + B)
              } else {
                hji = trhoi * tait_step(-gdx * inv_pbi);
                hij = (POROUS ? trj[k] : b.rhoj[k]) * tait_step(gdx * auxj[k]);
              }
            }
            // POROUS: the true density diffuses; eps turns its rate into the superficial one's
            const double volj = b.mj[k] * b.irj[k];
            const double hdf = hd * F * fluid[k];
            const double trhoj = POROUS ? trj[k] : b.rhoj[k];
            drho_i -= hdf * (trhoj - trhoi - hji) * volj * epsi;
            drho_j -= hdf * (trhoi - trhoj - hij) * voli * epj[k];
          }
          odi[k] = drho_i;
          odj[k] = drho_j;
          if (SHIFT) {
            const double u3 = u * u * u;
            const double ratio = a * u3 * u * (2.0 * q + 1.0) * inv_wdp, rw2 = ratio * ratio;
            const double gs = (1.0 + SHIFT_R * rw2 * rw2) * fs * u3 * inside;    // weighted F
            osi[k] = gs * b.mj[k] * b.irj[k];
            osj[k] = gs * voli;
          }
        }
        for (int k = 0; k < nb; k++) {
          fxi += ofx[k];
          fyi += ofy[k];
          fzi += ofz[k];
          drhoi += odi[k];
          const int j = b.jidx[k];
          if (kept) {
            kept[nkept] = j;
            nkept += use[k] != 0.0;
          }
          if (SHIFT) {
            sxi += osi[k] * b.dx[k];
            syi += osi[k] * b.dy[k];
            szi += osi[k] * b.dz[k];
          }
          if (newton || j < nlocal) {
            double *sj = sum + NA * static_cast<size_t>(j);
            sj[0] -= ofx[k];
            sj[1] -= ofy[k];
            sj[2] -= ofz[k];
            sj[3] += odj[k];
            if (SHIFT && jfluid[k]) {
              sj[4] -= osj[k] * b.dx[k];
              sj[5] -= osj[k] * b.dy[k];
              sj[6] -= osj[k] * b.dz[k];
            }
          }
        }
      }
      double *s = sum + NA * static_cast<size_t>(i);
      if (SHIFT && !iwall) {    // walls are never shifted
        s[4] += sxi;
        s[5] += syi;
        s[6] += szi;
      }
      s[0] += fxi;
      s[1] += fyi;
      s[2] += fzi;
      s[3] += drhoi;
      if (kept) kept_n[ii] = nkept;
    }
  });
  end_keep_pairs();
  double **f = atom->f;
  double *drho = atom->drho;
#pragma omp parallel for num_threads(nthreads) if (nthreads > 1) schedule(static)
  for (int i = 0; i < nall; i++) {
    const double *s = acc + NA * static_cast<size_t>(i);
    f[i][0] += s[0];
    f[i][1] += s[1];
    f[i][2] += s[2];
    drho[i] += s[3];
    if (SHIFT) {
      dshift[i][0] = s[4];
      dshift[i][1] = s[5];
      dshift[i][2] = s[6];
    }
  }
}

/* ---------------------------------------------------------------------- */

int PairSPHWendland::pack_forward_comm(int n, int *list_, double *buf, int, int *)
{
  int m = 0;
  for (int ii = 0; ii < n; ii++) {
    const int j = list_[ii];
    if (comm_stage == FWD_WALL) {
      buf[m++] = (scheme == SCHEME_EDAC ? atom->esph : atom->rho)[j];
      for (int k = 0; k < 3; k++) buf[m++] = vstar[j][k];
    } else if (comm_stage == FWD_RHO) {
      buf[m++] = atom->rho[j];
    } else if (comm_stage == FWD_USED) {
      buf[m++] = wall_used[j];
    } else if (comm_stage == FWD_SHIFT) {
      for (int k = 0; k < 3; k++) buf[m++] = dshift[j][k];
    } else {
      if (mu_varies()) buf[m++] = mu[j];
      if (sps_stress())
        for (int k = 0; k < 6; k++) buf[m++] = tau[j][k];
      if (wall_pair_viscosity()) buf[m++] = muw[j];
    }
  }
  return m;
}

void PairSPHWendland::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    if (comm_stage == FWD_WALL) {
      (scheme == SCHEME_EDAC ? atom->esph : atom->rho)[i] = buf[m++];
      for (int k = 0; k < 3; k++) vstar[i][k] = buf[m++];
    } else if (comm_stage == FWD_RHO) {
      atom->rho[i] = buf[m++];
    } else if (comm_stage == FWD_USED) {
      wall_used[i] = buf[m++];
    } else if (comm_stage == FWD_SHIFT) {
      for (int k = 0; k < 3; k++) dshift[i][k] = buf[m++];
    } else {
      if (mu_varies()) mu[i] = buf[m++];
      if (sps_stress())
        for (int k = 0; k < 6; k++) tau[i][k] = buf[m++];
      if (wall_pair_viscosity()) muw[i] = buf[m++];
    }
  }
}

int PairSPHWendland::pack_reverse_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++) {
    if (comm_stage == REV_NODE)
      for (int k = 0; k < NODE; k++) buf[m++] = node[i][k];
    else if (comm_stage == REV_SUM) buf[m++] = nsum[i];
    else if (comm_stage == REV_USED) buf[m++] = wall_used[i];
    else if (comm_stage == REV_AHAT || comm_stage == REV_GSUM)
      for (int k = 0; k < (comm_stage == REV_GSUM ? 5 : 3); k++) buf[m++] = ahat[i][k];
    else if (comm_stage == REV_RATE) buf[m++] = (scheme == SCHEME_EDAC ? atom->desph : atom->drho)[i];
    else if (comm_stage == REV_SHIFT)
      for (int k = 0; k < 3; k++) buf[m++] = dshift[i][k];
    else
      for (int k = 0; k < NGRAD; k++) buf[m++] = grad[i][k];
  }
  return m;
}

void PairSPHWendland::unpack_reverse_comm(int n, int *list_, double *buf)
{
  int m = 0;
  for (int ii = 0; ii < n; ii++) {
    const int j = list_[ii];
    if (comm_stage == REV_NODE)
      for (int k = 0; k < NODE; k++) node[j][k] += buf[m++];
    else if (comm_stage == REV_SUM) nsum[j] += buf[m++];
    else if (comm_stage == REV_USED) wall_used[j] += buf[m++];
    else if (comm_stage == REV_AHAT || comm_stage == REV_GSUM)
      for (int k = 0; k < (comm_stage == REV_GSUM ? 5 : 3); k++) ahat[j][k] += buf[m++];
    else if (comm_stage == REV_RATE) (scheme == SCHEME_EDAC ? atom->desph : atom->drho)[j] += buf[m++];
    else if (comm_stage == REV_SHIFT)
      for (int k = 0; k < 3; k++) dshift[j][k] += buf[m++];
    else
      for (int k = 0; k < NGRAD; k++) grad[j][k] += buf[m++];
  }
}

/* ---------------------------------------------------------------------- */

double PairSPHWendland::output(int i, int which) const
{
  switch (which) {
    case RHO: return atom->rho[i];
    case PRESSURE: return pressure[i];
    case MU_EFF: return is_wall[atom->type[i]] ? 0.0 : mu[i];
    case SHEAR_RATE: return gammadot[i];
    case SPS_NUT: return (!sps || is_wall[atom->type[i]]) ? 0.0 : lsq[i] * gammadot[i];
    default: return shepard[i];
  }
}

void *PairSPHWendland::extract_peratom(const char *name, int &ncol)
{
  ncol = 0;
  if (strcmp(name, "pressure") == 0) return pressure;
  if (strcmp(name, "mu_eff") == 0) return mu;
  if (strcmp(name, "shear_rate") == 0) return gammadot;
  if (strcmp(name, "shepard") == 0) return shepard;
  if (strcmp(name, "sps_length2") == 0) return lsq;
  if (strcmp(name, "wall_viscosity") == 0) return muw;
  if (strcmp(name, "pressure_average") == 0) return pavg;
  return nullptr;
}

double PairSPHWendland::memory_usage()
{
  const double lists = near_first.capacity() + near_j.capacity() + node_first.capacity() + node_j.capacity();
  const int edac_cols = scheme == SCHEME_EDAC ? 7 : (scheme == SCHEME_DELTAPLUS ? 3 : 0);
  const int sum_cols = scheme == SCHEME_EDAC ? 0 : 8;
  return static_cast<double>(nmax_work) * (7 + 3 + GRAD + 6 + NODE + edac_cols + sum_cols) * sizeof(double) +
      lists * sizeof(int) + static_cast<double>(state.capacity()) * (sizeof(State) + 1) +
      static_cast<double>(wall_used.capacity()) * sizeof(double);
}
