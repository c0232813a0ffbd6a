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
#include "pair_sph_wendland_threads.h"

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
  const bool walls = !wall_types.empty();
  if (ale_form == ALE_GRADIENT)
    walls ? ale_terms_t<ALE_GRADIENT, true>() : ale_terms_t<ALE_GRADIENT, false>();
  else if (ale_form == ALE_CONSERVATIVE)
    walls ? ale_terms_t<ALE_CONSERVATIVE, true>() : ale_terms_t<ALE_CONSERVATIVE, false>();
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
// Blocked like the force pass (pair_forces_t).
template <int FORM, bool WALLS> void PairSPHWendland::ale_terms_t()
{
  const int nlocal = atom->nlocal;
  const int newton = force->newton_pair;
  const State *st = state.data();
  const unsigned char *wall = wall_atom.data();
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, fs = fscale;
  const SumTarget sums[2] = {{atom->f[0], 3, false}, {atom->drho, 1, false}};
  threaded_rows(near_offsets(), 2, sums, [&](int ii0, int ii1, double *const *out) {
    double *f = out[0], *drho = out[1];
    Block b;
    alignas(64) double dux[BLOCK], duy[BLOCK], duz[BLOCK], use[BLOCK];
    alignas(64) double oci[BLOCK], ocj[BLOCK], oai[BLOCK], oaj[BLOCK];
    int toj[BLOCK];
    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const State &si = st[i];
      const int iwall = WALLS ? wall[i] : 0;
      const double voli = si.m * si.inv_rho, rhoi = si.rho, mi = si.m, inv_rhoi = si.inv_rho;
      const double *dui = dshift[i];
      const double duix = dui[0], duiy = dui[1], duiz = dui[2];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, dri = 0.0;
      const Span js = near_pairs(ii, i);
      for (int j0 = 0; j0 < js.n; j0 += BLOCK) {
        const int nb = std::min(BLOCK, js.n - j0);
        for (int k = 0; k < nb; k++) {
          const int j = js.j[j0 + k] & NEIGHMASK;
          const State &sj = st[j];
          const int jwall = WALLS ? wall[j] : 0;
          b.gather(k, j, si, sj);
          const double *duj = dshift[j];
          dux[k] = duj[0];
          duy[k] = duj[1];
          duz[k] = duj[2];
          toj[k] = !jwall && (newton || j < nlocal);
          use[k] = (WALLS && iwall && jwall) ? 0.0 : 1.0;
        }
        for (int k = nb; k < BLOCK; k++) {
          b.pad(k);
          dux[k] = duy[k] = duz[k] = use[k] = 0.0;
        }
        for (int k = 0; k < BLOCK; k++) {
          const double rsq = b.dx[k] * b.dx[k] + b.dy[k] * b.dy[k] + b.dz[k] * b.dz[k];
          const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q;
          const double F = fs * u * u * u * (rsq < cutsq_k ? use[k] : 0.0);    // grad_i W_ij = F r_ij
          const double rdi = F * (duix * b.dx[k] + duiy * b.dy[k] + duiz * b.dz[k]);    // du_i . grad_i W_ij
          const double rdj =
              F * (dux[k] * b.dx[k] + duy[k] * b.dy[k] + duz[k] * b.dz[k]);    // du_j . grad_i W_ij
          const double volj = b.mj[k] * b.irj[k], drho_ji = b.rhoj[k] - rhoi;
          // density rates and velocity-difference factors for i and j
          if (FORM == ALE_GRADIENT) {
            oci[k] = drho_ji * volj * rdi;
            ocj[k] = drho_ji * voli * rdj;
            oai[k] = volj * rdi;
            oaj[k] = b.mj[k] * voli * rdj;
          } else {
            oci[k] = volj * (drho_ji * rdj + 2.0 * rhoi * rdi);
            ocj[k] = voli * (drho_ji * rdi - 2.0 * b.rhoj[k] * rdj);
            oai[k] = b.mj[k] * inv_rhoi * rdj;
            oaj[k] = b.mj[k] * mi * b.irj[k] * rdi;
          }
        }
        // the velocity difference v_j - v_i is -dv of the block
        for (int k = 0; k < nb; k++) {
          dri += oci[k];
          fxi -= oai[k] * b.dvx[k];
          fyi -= oai[k] * b.dvy[k];
          fzi -= oai[k] * b.dvz[k];
          if (toj[k]) {
            const int j = b.jidx[k];
            drho[j] += ocj[k];
            double *fj = f + 3 * static_cast<size_t>(j);
            fj[0] -= oaj[k] * b.dvx[k];
            fj[1] -= oaj[k] * b.dvy[k];
            fj[2] -= oaj[k] * b.dvz[k];
          }
        }
      }
      if (iwall) continue;
      drho[i] += dri;
      double *fi = f + 3 * static_cast<size_t>(i);
      fi[0] += mi * fxi;
      fi[1] += mi * fyi;
      fi[2] += mi * fzi;
    }
  });
}
