// pair_style sph/wendland scheme edac: the entropically damped artificial-compressibility
// scheme for internal flows (Ramachandran & Puri 2019, Computers & Fluids 179), on the same
// kernel, viscosity (Newtonian, HBP, SPS) and mDBC walls as the paper's WCSPH:
//   rho_a = sum_b m_b W_ab (summation density: volumes follow the particle arrangement)
//   dp_a/dt = sum_b (rho_a/rho_b) c0^2 m_b v_ab.grad_a W_ab
//             + sum_b (V_a^2 + V_b^2)/m_a eta_ab (x_ab.grad_a W_ab)/(r^2 + 0.01 h^2) (p_a - p_b)
//     with eta_ab = 2 nu_e rho_a rho_b/(rho_a + rho_b), nu_e = edac_alpha h c0 / 8
//   f_a = -sum_b (V_a^2 + V_b^2) p_ab grad_a W_ab + pavg_a G_a + viscous + SPS,
//     p_ab = (rho_b p_a + rho_a p_b)/(rho_a + rho_b), G_a = sum_b (V_a^2 + V_b^2) grad_a W_ab
//     (pavg_a G_a is the Basa-Quinlan-Lastiwka correction, p -> p - pavg, written so that the
//     pair term stays antisymmetric and ghosts need no average pressure)
//   transport velocity (Adami et al. 2013): ahat_a = -pb G_a / m_a, pb = background rho0 c0^2,
//     which fix sph/wendland/integrate adds to the drift as dt^2 ahat.
// `mean_pressure zero` removes the fluid's mean pressure rate every step: the pressure level of
// a closed incompressible flow is arbitrary, and the discrete divergence of a sheared,
// anisotropic particle arrangement is biased, which otherwise lets the mean pressure drift.
// The pressure lives in atom_style sph's esph (communicated every step with rho) and its rate
// in desph (reverse-communicated with drho); wall pressures are the mDBC extrapolation.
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

namespace {
constexpr double ETA2_FACTOR = 0.01;    // the 0.01 h^2 regulariser, as in the viscous term
}

void PairSPHWendland::edac_compute()
{
  const int nall = atom->nlocal + atom->nghost;
  summation_density();
  if (!wall_types.empty()) wall_density_and_velocity();    // init_style: walls are mDBC here
  const double *p = atom->esph;
  for (int i = 0; i < nall; i++) {
    pressure[i] = p[i];
    gammadot[i] = 0.0;
    shepard[i] = 0.0;
    mu[i] = mu0;
  }
  if (hbp || sps || rate_output || shepard_output) velocity_gradients();
  const bool gsum = bql || tvf;
  porosity ? edac_forces<true>() : edac_forces<false>();
  if (porosity) {
    // the averaged constraint's source, -rho0 c0^2 (1/eps) Deps/Dt (the pair sums hold div v)
    const double *e = atom->dvector[ieps], *de = atom->dvector[ideps];
    const unsigned char *fluid = fluid_rows();
    double *dp_dt = atom->desph;
    const double c2 = rho0 * c0 * c0;
    for (int i = 0; i < atom->nlocal; i++)
      if (fluid[i]) dp_dt[i] -= c2 * de[i] / e[i];
  }
  if (zero_mean) remove_mean_rate();
  if (!gsum) return;
  if (force->newton_pair) {
    comm_stage = bql ? REV_GSUM : REV_AHAT;
    comm->reverse_comm(this, bql ? 5 : 3);
  }
  // G_a complete for local atoms: the BQL force and the transport acceleration. pavg_a: the
  // plain mean pressure over the particle and its neighbours within 2h, fluid and wall (Basa
  // et al. 2009; PySPH's ComputeAveragePressure)
  double **f = atom->f;
  const int *type = atom->type;
  if (bql)
    for (int i = 0; i < atom->nlocal; i++)
      if (!is_wall[type[i]]) pavg[i] = (ahat[i][3] + p[i]) / (ahat[i][4] + 1.0);
  const double pb = pb_factor * rho0 * c0 * c0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (is_wall[type[i]]) continue;
    const double inv_m = 1.0 / mass_of(i);
    for (int k = 0; k < 3; k++) {
      if (bql) f[i][k] += pavg[i] * ahat[i][k];
      ahat[i][k] *= -pb * inv_m;
    }
  }
}

template <bool POROUS> void PairSPHWendland::edac_forces()
{
  // the average pressure is summed in the force pass: the BQL term needs it only afterwards
  const bool gsum = bql || tvf;
  if (sps_stress()) {
    if (var_viscosity())
      bql ? edac_forces_t<true, true, true, true, POROUS>()
          : (gsum ? edac_forces_t<true, true, true, false, POROUS>()
                  : edac_forces_t<true, true, false, false, POROUS>());
    else
      bql ? edac_forces_t<true, false, true, true, POROUS>()
          : (gsum ? edac_forces_t<true, false, true, false, POROUS>()
                  : edac_forces_t<true, false, false, false, POROUS>());
  } else {
    if (var_viscosity())
      bql ? edac_forces_t<false, true, true, true, POROUS>()
          : (gsum ? edac_forces_t<false, true, true, false, POROUS>()
                  : edac_forces_t<false, true, false, false, POROUS>());
    else
      bql ? edac_forces_t<false, false, true, true, POROUS>()
          : (gsum ? edac_forces_t<false, false, true, false, POROUS>()
                  : edac_forces_t<false, false, false, false, POROUS>());
  }
}

// The ghosts' rates are reverse-communicated after the pair (newton on): fold them in first,
// then clear them so that the atom style's reverse comm adds nothing twice. The rate is the
// pressure's (edac) or the density's (deltaplus, pair_sph_wendland_deltaplus.cpp).
const unsigned char *PairSPHWendland::fluid_rows()
{
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  fluid_row.assign(nlocal, 0);
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    if (i < nlocal && !is_wall[type[i]]) fluid_row[i] = 1;
  }
  return fluid_row.data();
}

void PairSPHWendland::remove_mean_rate()
{
  const int nlocal = atom->nlocal;
  const unsigned char *fluid = fluid_rows();
  double *dp_dt = scheme == SCHEME_EDAC ? atom->desph : atom->drho;
  if (force->newton_pair) {
    comm_stage = REV_RATE;
    comm->reverse_comm(this, 1);
    for (int i = nlocal; i < nlocal + atom->nghost; i++) dp_dt[i] = 0.0;
  }
  double local[2] = {0.0, 0.0}, total[2];
  for (int i = 0; i < nlocal; i++)
    if (fluid[i]) {
      local[0] += dp_dt[i];
      local[1] += 1.0;
    }
  MPI_Allreduce(local, total, 2, MPI_DOUBLE, MPI_SUM, world);
  if (total[1] <= 0.0) return;
  const double mean = total[0] / total[1];
  for (int i = 0; i < nlocal; i++)
    if (fluid[i]) dp_dt[i] -= mean;
}

// rho_a = sum_b m_b W_ab over fluid and wall neighbours and itself, for fluid particles; wall
// particles keep rho0 (their lattice volume). Ghosts get the new density by forward comm.
// Blocked like the force passes; a pair adds to j only where j is a fluid particle, owned here
// or a ghost that newton's reverse comm folds back.
void PairSPHWendland::summation_density()
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  double *rho = atom->rho;
  double **x = atom->x;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int *wall = is_wall.data();
  const int newton = force->newton_pair;
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, a = alpha;
  const double *ev = porosity ? atom->dvector[ieps] : nullptr;
  for (int i = 0; i < nall; i++) nsum[i] = 0.0;
  const SumTarget sums[1] = {{nsum, 1, false}};
  int *const keep = keep_j;
  threaded_rows(near_offsets(), 1, sums, [&](int ii0, int ii1, double *const *out) {
    double *ns = out[0];
    alignas(64) double dx[BLOCK], dy[BLOCK], dz[BLOCK], mj[BLOCK], mi_j[BLOCK], use[BLOCK], w[BLOCK];
    int jidx[BLOCK], toj[BLOCK];
    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const int iwall = wall[type[i]];
      const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
      const double mi = rmass ? rmass[i] : mass[type[i]];
      double si = 0.0;
      const Span js = near_pairs(ii, i);
      int *kept = keep ? keep + near_first[ii] : nullptr, nkept = 0;
      for (int j0 = 0; j0 < js.n; j0 += BLOCK) {
        const int nb = std::min(BLOCK, js.n - j0);
        for (int k = 0; k < nb; k++) {
          const int j = js.j[j0 + k] & NEIGHMASK;
          const int jwall = wall[type[j]];
          jidx[k] = j;
          toj[k] = !jwall && (newton || j < nlocal);
          dx[k] = xi - x[j][0];
          dy[k] = yi - x[j][1];
          dz[k] = zi - x[j][2];
          mj[k] = rmass ? rmass[j] : mass[type[j]];
          mi_j[k] = mi;
          if (ev) {
            // porosity: a wall particle stands for the suspension beyond the wall at the
            // fluid particle's eps, so its mass counts eps times in the superficial density
            if (jwall) mj[k] *= ev[i];
            if (iwall) mi_j[k] *= ev[j];
          }
          use[k] = (iwall && jwall) ? 0.0 : 1.0;
        }
        for (int k = nb; k < BLOCK; k++) dx[k] = dy[k] = dz[k] = mj[k] = use[k] = 0.0;
        for (int k = 0; k < BLOCK; k++) {
          const double rsq = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
          const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q, u2 = u * u;
          use[k] = rsq < cutsq_k ? use[k] : 0.0;
          w[k] = a * u2 * u2 * (2.0 * q + 1.0) * use[k];
        }
        for (int k = 0; k < nb; k++) {
          si += mj[k] * w[k];
          if (kept) {
            kept[nkept] = jidx[k];
            nkept += use[k] != 0.0;
          }
          if (toj[k]) ns[jidx[k]] += mi_j[k] * w[k];
        }
      }
      if (!iwall) ns[i] += si;
      if (kept) kept_n[ii] = nkept;
    }
  });
  end_keep_pairs();
  if (force->newton_pair) {
    comm_stage = REV_SUM;
    comm->reverse_comm(this, 1);
  }
  for (int i = 0; i < nlocal; i++)
    if (!is_wall[type[i]]) rho[i] = nsum[i] + mass_of(i) * alpha;    // alpha = W(0)
  comm_stage = FWD_RHO;
  comm->forward_comm(this, 1);
}

// GSUM: accumulate G_a (into ahat) for the BQL correction and the transport velocity; BQL:
// also the sums of the average pressure (ahat columns 3 and 4). Blocked like the WCSPH force pass
// (pair_forces_t): gather, a branch-free vectorised loop, then sums and scatters in list order.
// POROUS: superficial masses and densities (the header); the pressure equation's divergence
// takes the true density rho/eps, the viscous term the full div tau (2 / (eps_a + eps_b)).
template <bool SPS, bool VARVISC, bool GSUM, bool BQL, bool POROUS> void PairSPHWendland::edac_forces_t()
{
  const double *ev = POROUS ? atom->dvector[ieps] : nullptr;
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const int newton = force->newton_pair;
  const double cutsq_k = cut * cut, inv_h = 1.0 / h, inv_rho0 = 1.0 / rho0;
  const double eta2 = ETA2_FACTOR * h * h;
  const double visc0 = 4.0 * mu0 * inv_rho0;
  const double *muwall = wall_pair_viscosity() ? muw : mu;    // a fluid's viscosity in its wall pairs
  const double c2 = c0 * c0;
  const double nu_e2 = 2.0 * edac_alpha * h * c0 / 8.0;    // 2 nu_e of eta_ab
  const double fs = fscale;
  if (GSUM)
    for (int i = 0; i < nall; i++) ahat[i][0] = ahat[i][1] = ahat[i][2] = ahat[i][3] = ahat[i][4] = 0.0;
  pack_state(false);    // aux: the volume, aux2: 1/m
  const State *st = state.data();
  const unsigned char *wall = wall_atom.data();

  // ahat: G_a (columns 0-2) and the average pressure's sums (3, 4)
  const SumTarget sums[3] = {
      {atom->f[0], 3, false}, {atom->desph, 1, false}, {GSUM ? ahat[0] : nullptr, 5, false}};
  threaded_rows(near_offsets(), GSUM ? 3 : 2, sums, [&](int ii0, int ii1, double *const *out) {
    double *f = out[0], *dp_dt = out[1], *ah = GSUM ? out[2] : nullptr;
    Block b;
    alignas(64) double imj[BLOCK], volj[BLOCK], v4[BLOCK], use[BLOCK], t[6][BLOCK];
    alignas(64) double dcx[BLOCK], dcy[BLOCK], dcz[BLOCK];
    alignas(64) double ofx[BLOCK], ofy[BLOCK], ofz[BLOCK], odi[BLOCK], odj[BLOCK];
    alignas(64) double ogx[BLOCK], ogy[BLOCK], ogz[BLOCK], epj[BLOCK];
    int jfluid[BLOCK];

    for (int ii = ii0; ii < ii1; ii++) {
      const int i = list->ilist[ii];
      const State &si = st[i];
      const int iwall = wall[i];
      // viscous term: the no-slip wall velocity (vv); pressure equation: the wall's own (vc)
      const double rhoi = si.rho, inv_rhoi = si.inv_rho, pi = si.p, mui = si.mu, muwi = muwall[i];
      const double mi = si.m, voli = si.aux, inv_mi = 1.0 / mi;
      const double epsi = POROUS ? ev[i] : 1.0, inv_epsi = POROUS ? 1.0 / epsi : 1.0;
      const double *taui = tau[i];
      double fxi = 0.0, fyi = 0.0, fzi = 0.0, dpi = 0.0, gxi = 0.0, gyi = 0.0, gzi = 0.0;
      double pavgi = 0.0, ncounti = 0.0;
      const Span js = near_pairs(ii, i);
      for (int j0 = 0; j0 < js.n; j0 += BLOCK) {
        const int nb = std::min(BLOCK, js.n - j0);
        for (int k = 0; k < nb; k++) {
          const int j = js.j[j0 + k] & NEIGHMASK;
          const State &sj = st[j];
          const int jwall = wall[j];
          b.gather(k, j, si, sj);
          jfluid[k] = !jwall;
          imj[k] = sj.aux2;
          volj[k] = sj.aux;
          if (POROUS) epj[k] = ev[j];
          dcx[k] = si.vcx - sj.vcx;
          dcy[k] = si.vcy - sj.vcy;
          dcz[k] = si.vcz - sj.vcz;
          use[k] = (iwall && jwall) ? 0.0 : 1.0;
          if (VARVISC)    // a fluid-wall pair takes the fluid's wall viscosity (pair_forces_t)
            v4[k] = 4.0 * inv_rho0 * (jwall ? muwi : (iwall ? muwall[j] : 0.5 * (mui + sj.mu)));
          if (SPS)
            for (int c = 0; c < 6; c++) t[c][k] = (iwall ? 0.0 : taui[c]) + (jwall ? 0.0 : tau[j][c]);
        }
        for (int k = nb; k < BLOCK; k++) {
          b.pad(k);
          dcx[k] = dcy[k] = dcz[k] = v4[k] = use[k] = 0.0;
          imj[k] = volj[k] = 1.0;
          if (POROUS) epj[k] = 1.0;
          if (SPS)
            for (int c = 0; c < 6; c++) t[c][k] = 0.0;
        }
        for (int k = 0; k < BLOCK; k++) {
          const double rsq = b.dx[k] * b.dx[k] + b.dy[k] * b.dy[k] + b.dz[k] * b.dz[k];
          const double inside = rsq < cutsq_k ? use[k] : 0.0;
          const double q = std::sqrt(rsq) * inv_h, u = 1.0 - 0.5 * q;
          const double F = fs * u * u * u * inside;    // grad_i W_ij = F (x_i - x_j)
          const double vv = voli * voli + volj[k] * volj[k];
          // 1/(rho_a + rho_b) and 1/(r^2 + eta^2) from one division
          const double rsum = rhoi + b.rhoj[k], reg = rsq + eta2, inv_both = 1.0 / (rsum * reg);
          const double inv_rsum = reg * inv_both, inv_reg = rsum * inv_both;
          const double pij = (b.rhoj[k] * pi + rhoi * b.pj[k]) * inv_rsum;
          const double fpair = -vv * pij * F;
          const double mm = mi * b.mj[k];
          const double visc = mm * (VARVISC ? v4[k] : visc0) * F * rsq * inv_rsum * inv_reg *
              (POROUS ? 2.0 / (epsi + epj[k]) : 1.0);
          double fx = fpair * b.dx[k] + visc * b.dvx[k];
          double fy = fpair * b.dy[k] + visc * b.dvy[k];
          double fz = fpair * b.dz[k] + visc * b.dvz[k];
          if (SPS) {
            const double sc = mm * F * inv_rhoi * b.irj[k];
            fx += sc * (t[0][k] * b.dx[k] + t[3][k] * b.dy[k] + t[4][k] * b.dz[k]);
            fy += sc * (t[3][k] * b.dx[k] + t[1][k] * b.dy[k] + t[5][k] * b.dz[k]);
            fz += sc * (t[4][k] * b.dx[k] + t[5][k] * b.dy[k] + t[2][k] * b.dz[k]);
          }
          ofx[k] = fx;
          ofy[k] = fy;
          ofz[k] = fz;
          const double vdx = dcx[k] * b.dx[k] + dcy[k] * b.dy[k] + dcz[k] * b.dz[k];
          const double damp = nu_e2 * rhoi * b.rhoj[k] * inv_rsum * vv * F * rsq * inv_reg * (pi - b.pj[k]);
          const double cdiv = c2 * F * vdx;
          if (POROUS) {
            odi[k] = rhoi * inv_epsi * b.irj[k] * b.mj[k] * cdiv + damp * inv_mi;
            odj[k] = b.rhoj[k] / epj[k] * inv_rhoi * mi * cdiv - damp * imj[k];
          } else {
            odi[k] = rhoi * b.irj[k] * b.mj[k] * cdiv + damp * inv_mi;
            odj[k] = b.rhoj[k] * inv_rhoi * mi * cdiv - damp * imj[k];
          }
          if (GSUM) {
            ogx[k] = vv * F * b.dx[k];
            ogy[k] = vv * F * b.dy[k];
            ogz[k] = vv * F * b.dz[k];
          }
          if (BQL) use[k] = inside;    // the average pressure's pair count
        }
        for (int k = 0; k < nb; k++) {
          fxi += ofx[k];
          fyi += ofy[k];
          fzi += ofz[k];
          dpi += odi[k];
          if (BQL) {
            pavgi += use[k] * b.pj[k];
            ncounti += use[k];
          }
          if (GSUM) {
            gxi += ogx[k];
            gyi += ogy[k];
            gzi += ogz[k];
          }
          const int j = b.jidx[k];
          if (jfluid[k] && (newton || j < nlocal)) {
            double *fj = f + 3 * static_cast<size_t>(j);
            fj[0] -= ofx[k];
            fj[1] -= ofy[k];
            fj[2] -= ofz[k];
            dp_dt[j] += odj[k];
            if (GSUM) {
              double *aj = ah + 5 * static_cast<size_t>(j);
              aj[0] -= ogx[k];
              aj[1] -= ogy[k];
              aj[2] -= ogz[k];
              if (BQL) {
                aj[3] += use[k] * pi;
                aj[4] += use[k];
              }
            }
          }
        }
      }
      if (iwall) continue;    // wall particles carry no force, pressure rate or shift
      double *fi = f + 3 * static_cast<size_t>(i);
      fi[0] += fxi;
      fi[1] += fyi;
      fi[2] += fzi;
      dp_dt[i] += dpi;
      if (GSUM) {
        double *ai = ah + 5 * static_cast<size_t>(i);
        ai[0] += gxi;
        ai[1] += gyi;
        ai[2] += gzi;
        if (BQL) {
          ai[3] += pavgi;
          ai[4] += ncounti;
        }
      }
    }
  });
}
