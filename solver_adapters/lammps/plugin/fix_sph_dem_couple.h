// fix sph/dem/couple: unresolved, locally averaged SPH-DEM coupling (Anderson & Jackson 1967
// model A, as Yang et al. 2024 eq. 19-24, porosity after Robinson, Ramaioli & Luding 2014).
//   fix ID all sph/dem/couple fluid FLUID solid SOLID hc HC rho_f RHO_F
//       [eps_min E] [self_correction own|yes|pairs|no] [pair_cut C] [pair_relax R] [pair_limit L]
// Before the pair force (pre_force) it sets each fluid particle's volume fraction
// eps_a = 1 - sum_p V_p W(r_ap, hc) (custom d_sph_eps, read by pair sph/wendland porosity yes),
// clamped at eps_min. After it (post_force) it gives each sphere
//   f_p = V_p (-grad P + div tau) + f_d   (Di Felice drag, eq. 21-24)
// from the fluid's force density, velocity, porosity and apparent viscosity interpolated at the
// sphere with Shepard-normalised weights V_b W(r_pb, hc) (the drag's voidage without the
// sphere's own volume), and spreads -f_p back on the same
// fluid particles with the same weights, so momentum balances to round-off. `self_correction`
// `own` (default; `yes` is the same) takes the sphere's own disturbance of the averaged fluid
// velocity out of the slip (the reaction spread over hc moves the fluid at the sphere by kappa
// phi(Re_h) f_p / (6 pi mu hc): kappa the kernel's self-interaction, phi the Oseen factor at
// Re_h = |slip| hc / nu, 1 in the Stokes limit; the approach of Horwitz & Mani 2016, J. Comput.
// Phys. 318, and Balachandar, Liu & Lakhote 2019, J. Comput. Phys. 376), which otherwise makes
// a sphere of d_p comparable to hc settle much too fast (lammps README, "SPH-DEM"). `pairs`
// also takes out the other spheres' disturbance (pair_cut 2.5, pair_relax 0.05, pair_limit 2 by default), the idea of
// the pairwise-interaction extended point-particle model (Akiki, Jackson & Balachandar 2017,
// J. Fluid Mech. 813) on the coupling kernel:
//   u_undisturbed = u_f + M(0) f_p + sum_{q != p, r_pq < pair_cut hc} (M(x_p - x_q) - Mbar) f_q,
// M(r) = A(r) I + B(r) r_hat r_hat the W-weighted mean Stokes velocity of a force spread as
// W(y - x_q) (tabulated at init from radial Fourier integrals of What^2), Mbar its mean over the
// ball (a uniform neighbourhood drives no flow: the suspension's back-flow balances it), f_q the
// coupling force of q's previous step (a per-atom array that migrates with q and is sent to
// ghosts), the sum relaxed in time by the fraction pair_relax a step and dropped (counted) where
// it exceeds pair_limit times the own-corrected slip. `no` corrects nothing. It must come
// before every other fix that adds a force: it reads the pair's force on the fluid. Output
// vector: min eps, max eps, fluid particles clamped, the total coupling force on the spheres
// (x y z), the largest slip, the spheres whose slip the self-correction could not correct, the
// sphere pairs within pair_cut hc, the spheres whose pair correction was dropped.
#ifndef PIPEBENCH_FIX_SPH_DEM_COUPLE_H
#define PIPEBENCH_FIX_SPH_DEM_COUPLE_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixSPHDEMCouple : public Fix {
 public:
  FixSPHDEMCouple(class LAMMPS *, int, char **);
  ~FixSPHDEMCouple() override;
  int setmask() override;
  void init() override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void pre_force(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // Di Felice drag on a sphere of diameter d at slip w (fluid minus sphere velocity), porosity
  // e, fluid density rho and viscosity mu; public so the verification can call the same law
  static void difelice(const double w[3], double e, double d, double rho, double mu, double out[3]);

 private:
  enum Stage { FWD_EPS, FWD_FLUID, FWD_FORCE, REV_REACTION };
  enum Correction { NONE, OWN, PAIRS };
  int fluid_bit, solid_bit, self_correction;
  double hc, rho_f, eps_min, pair_cut, pair_limit, pair_relax;    // pair_cut in units of hc
  double cut, alpha, kappa;    // support 2 hc, W normalisation, self-interaction
  static constexpr int PHI_N = 280;    // Oseen factor table, 40 points a decade of Re_h
  double u0_table, phi_lo, phi_hi;      // Stokes mean disturbance, log Re_h range of the table
  std::vector<double> phi;
  static constexpr int PAIR_PER_HC = 200;    // pair mobility table points per hc
  std::vector<double> pair_a, pair_b;         // 6 pi mu hc A, B at r = i hc / PAIR_PER_HC
  double pair_mean;                           // 6 pi mu hc x the mean of A + B/3 over the ball pair_cut hc
  double **fprev;    // per sphere: its coupling force of the last step (0-2), its pair term (3-5)
  double probe_a[6], probe_b[6];              // the quadrature at r/hc 0 1 2 4 6 8, for the log
  int ieps, stage, nmax;
  class PairSPHWendland *pair;
  double **fdens, *fmu, *fvol, **react;
  double out[10];

  // uniform cells of size cut over the local + ghost atoms of one group (head/next lists)
  struct Cells {
    double lo[3], size;
    int n[3];
    std::vector<int> head, next;
    void build(double **x, int nall, const int *mask, int bit, double cell, double *blo, double *bhi);
    int index(const double *p, int d[3]) const;
  };
  Cells solid_cells, fluid_cells, pair_cells;
  void bounds(double *lo, double *hi) const;
  double w(double r) const;
  double oseen_table();
  double oseen_factor(double re) const;
  void pair_mobility(double r, double &a, double &b) const;
  void porosity();
  void grow();
};

}    // namespace LAMMPS_NS

#endif
