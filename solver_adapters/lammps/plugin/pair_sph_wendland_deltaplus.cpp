// pair_style sph/wendland scheme deltaplus: the paper's WCSPH passes (Tait EOS, continuity with
// density diffusion, viscosity, mDBC walls) plus the delta+-SPH particle shifting velocity with
// its ALE terms (Sun et al. 2017 CMAME 315, Sun et al. 2019 for the ALE-consistent form),
// for internal flows (no free surface):
//   du_a = -shift_factor 2h U sum_b [1 + R (W_ab/W(dp))^n] grad_a W_ab V_b, R 0.2, n 4,
//          over fluid and wall neighbours, |du_a| capped at shift_cap U (U: shift_velocity);
//   the fix drifts each fluid particle with v + du; v keeps its momentum equation, to which the
//   ALE terms add what the extra drift carries:
//   shift_ale gradient (default): d rho_a/dt += du_a . grad rho_a and dv_a/dt += (du_a . grad) v_a,
//     grad f_a = sum_b (f_b - f_a) grad_a W_ab V_b (the convective change along the shift of a
//     particle of fixed mass);
//   shift_ale conservative: Antuono et al. 2021's divergence forms, d rho_a/dt +=
//     -rho_a div(du) + div(rho du), dv_a/dt += [div(rho v (x) du) - v div(rho du)]/rho_a, with
//     div A_a = sum_b (A_a + A_b) . grad_a W_ab V_b; the momentum part reduces to
//     sum_b m_b/rho_a (v_b - v_a)(du_b . grad_a W_ab), the density part keeps a term
//     2 rho_a du_a . sum_b grad_a W_ab V_b that a fixed-mass particle cannot conserve;
//   shift_ale none: plain shifting (the control).
// `mean_density zero` then removes the fluid's mean density rate: the mean density of a closed
// or periodic domain is its mass over its volume, and the shift (plain or with either ALE form)
// otherwise lets it drift upwards at a steady rate while the density spread stays put.
// Walls are never shifted and get no ALE terms; their no-slip velocity (mDBC mirror) enters
// the velocity gradient as in the viscous term.
#include "pair_sph_wendland.h"

#include "atom.h"
#include "comm.h"
#include "force.h"
#include "neigh_list.h"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

void PairSPHWendland::deltaplus_compute()
{
  shifting_velocities();
  if (ale_form == ALE_GRADIENT) ale_terms_t<ALE_GRADIENT>();
  else if (ale_form == ALE_CONSERVATIVE) ale_terms_t<ALE_CONSERVATIVE>();
  if (zero_mean) remove_mean_rate();
}

// the shifting sums of the force pass (pair_forces_t) into the shifting velocity of every local
// fluid atom, then forwarded to ghosts
void PairSPHWendland::shifting_velocities()
{
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  if (newton) {
    comm_stage = REV_SHIFT;
    comm->reverse_comm(this, 3);
  }
  const int *type = atom->type;
  const double scale = -shift_factor * 2.0 * h * shift_u, cap = shift_cap * shift_u;
  for (int i = 0; i < nlocal; i++) {
    double *d = dshift[i];
    if (is_wall[type[i]]) {
      d[0] = d[1] = d[2] = 0.0;
      continue;
    }
    for (int k = 0; k < 3; k++) d[k] *= scale;
    const double mag = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (mag > cap)
      for (int k = 0; k < 3; k++) d[k] *= cap / mag;
  }
  comm_stage = FWD_SHIFT;
  comm->forward_comm(this, 3);
}

// The ALE terms of shift_ale FORM into drho and f (see the head of this file). A pair adds to j
// only where j is a fluid particle, owned here or a ghost that newton's reverse comm folds back.
template <int FORM> void PairSPHWendland::ale_terms_t()
{
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  double **f = atom->f;
  double *drho = atom->drho;
  const State *st = state.data();
  const unsigned char *wall = wall_atom.data();
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, fs = fscale;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const State &si = st[i];
    const int iwall = wall[i];
    const double voli = si.m * si.inv_rho, rhoi = si.rho;
    const double *dui = dshift[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, dri = 0.0;
    const Span js = near_pairs(ii, i);
    for (int jj = 0; jj < js.n; jj++) {
      const int j = js.j[jj] & NEIGHMASK;
      const int jwall = wall[j];
      if (iwall && jwall) continue;
      const State &sj = st[j];
      const double dx = si.x - sj.x, dy = si.y - sj.y, dz = si.z - sj.z;
      const double rsq = dx * dx + dy * dy + dz * dz;
      if (rsq >= cutsq_k) continue;
      const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q;
      const double F = fs * u * u * u;    // grad_i W_ij = F r_ij
      const double *duj = dshift[j];
      const double rdi = F * (dui[0] * dx + dui[1] * dy + dui[2] * dz);    // du_i . grad_i W_ij
      const double rdj = F * (duj[0] * dx + duj[1] * dy + duj[2] * dz);    // du_j . grad_i W_ij
      const double wx = sj.vvx - si.vvx, wy = sj.vvy - si.vvy, wz = sj.vvz - si.vvz;
      const double volj = sj.m * sj.inv_rho, drho_ji = sj.rho - rhoi;
      double ci, cj, ai, aj;    // density rates and velocity-difference factors for i and j
      if (FORM == ALE_GRADIENT) {
        ci = drho_ji * volj * rdi;
        cj = drho_ji * voli * rdj;
        ai = volj * rdi;
        aj = voli * rdj;
      } else {
        ci = volj * (drho_ji * rdj + 2.0 * rhoi * rdi);
        cj = voli * (drho_ji * rdi - 2.0 * sj.rho * rdj);
        ai = sj.m / rhoi * rdj;
        aj = si.m / sj.rho * rdi;
      }
      if (!iwall) {
        dri += ci;
        fxi += ai * wx;
        fyi += ai * wy;
        fzi += ai * wz;
      }
      if (!jwall && (newton || j < nlocal)) {
        drho[j] += cj;
        const double mj = sj.m * aj;
        f[j][0] += mj * wx;
        f[j][1] += mj * wy;
        f[j][2] += mj * wz;
      }
    }
    if (iwall) continue;
    drho[i] += dri;
    f[i][0] += si.m * fxi;
    f[i][1] += si.m * fyi;
    f[i][2] += si.m * fzi;
  }
}
