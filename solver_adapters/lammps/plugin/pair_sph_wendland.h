// pair_style sph/wendland: weakly compressible SPH after Yang et al. 2024, eq. 11-18.
// Wendland C2 kernel, Tait EOS, continuity with Molteni-Colagrossi or Fourtakas density
// diffusion, symmetric pressure term, Lo-Shao laminar viscosity with a per-particle
// effective viscosity (Newtonian or Herschel-Bulkley-Papanastasiou), optional SPS
// Smagorinsky stress, and DBC or mDBC wall particles. `scheme edac` replaces the Tait EOS and
// continuity by the entropically damped artificial-compressibility pressure equation with a
// summation density, the Basa-Quinlan-Lastiwka average-pressure correction and a transport
// velocity (pair_sph_wendland_edac.cpp). `scheme deltaplus` keeps the WCSPH passes and adds the
// delta+-SPH particle shifting velocity with its ALE terms in continuity and momentum
// (pair_sph_wendland_deltaplus.cpp). `porosity yes` (WCSPH and EDAC) reads a per-atom fluid volume
// fraction eps (custom d_sph_eps, set each step by fix sph/dem/couple) and treats rho as the
// superficial density eps rho: the Tait EOS, the density diffusion and the mDBC extrapolation
// see the true density rho/eps, the viscous and SPS terms are scaled to the full div tau, so
// that the coupling's reaction V_p (-grad P + div tau) leaves the fluid with eps of each
// (Anderson-Jackson model A). With EDAC the masses are superficial too (the summation density is
// eps rho, a wall neighbour's mass counted eps times), and the pressure equation holds the
// locally averaged constraint, dp/dt = -rho c0^2 (div v + (1/eps) Deps/Dt), its rate from the
// custom d_sph_deps that fix sph/dem/couple sets. `sps_length nikuradse` with `wall_cylinder x|y|z
// C1 C2 R` replaces the Smagorinsky length C_s dp by Nikuradse's pipe mixing length (a RANS
// closure, no isotropic part); `sps_damping van_driest A+ u_tau` with the same cylinder damps
// either near the wall by 1 - exp(-y+/A+); `wall_function spalding kappa B` with the cylinder sets
// each fluid particle's viscosity in its wall pairs so that the wall stress follows Spalding's law
// (`wall_reach Y`: only those within Y of the wall; `wall_sample Y1 Y2`: the stress from Spalding's
// law at the mean speed and distance of the fluid between Y1 and Y2 from the wall, the same for
// every particle, in place of each particle's own: Schumann's wall model).
// `sps_form viscosity` puts the eddy viscosity rho nu_SPS into the particle's viscosity (the
// laminar term's pair form, as HBP's) in place of the SPS stress tensor; walls carry none.
// Syntax: solver_adapters/lammps/README.md.
#ifndef PIPEBENCH_PAIR_SPH_WENDLAND_H
#define PIPEBENCH_PAIR_SPH_WENDLAND_H

#include "pair.h"
#include "wall_cylinder.h"

#include <vector>

namespace LAMMPS_NS {

class PairSPHWendland : public Pair {
 public:
  // per-atom outputs, valid for local atoms after a force evaluation
  enum Output { RHO, PRESSURE, MU_EFF, SHEAR_RATE, SHEPARD, SPS_NUT, NOUTPUT };

  PairSPHWendland(class LAMMPS *);
  ~PairSPHWendland() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  void *extract_peratom(const char *, int &) override;
  double memory_usage() override;

  double output(int i, int which) const;
  bool edac() const { return scheme == SCHEME_EDAC; }
  bool porous() const { return porosity; }
  double reference_density() const { return rho0; }
  // EDAC transport velocity: the background-pressure acceleration of each local atom at the
  // last force evaluation, which fix sph/wendland/integrate adds to the drift as dt^2 ahat
  double **transport_acceleration() const { return tvf ? ahat : nullptr; }
  // delta+ shifting velocity of each local atom at the last force evaluation, which fix
  // sph/wendland/integrate adds to the drift as dt dshift (zero for wall particles)
  double **shifting_velocity() const { return scheme == SCHEME_DELTAPLUS ? dshift : nullptr; }
  double kernel_w(double r) const;
  double kernel_f(double r) const;

 private:
  enum Scheme { SCHEME_WCSPH, SCHEME_EDAC, SCHEME_DELTAPLUS };
  enum AleForm { ALE_NONE, ALE_GRADIENT, ALE_CONSERVATIVE };
  enum Diffusion { DIFF_NONE, DIFF_MOLTENI, DIFF_FOURTAKAS };
  enum Wall { WALL_DBC, WALL_MDBC };
  enum CommStage {
    FWD_WALL,
    FWD_VISC,
    REV_NODE,
    REV_GRAD,
    REV_SUM,
    FWD_RHO,
    REV_AHAT,
    REV_GSUM,
    REV_RATE,
    REV_USED,
    FWD_USED,
    REV_SHIFT,
    FWD_SHIFT
  };
  static constexpr int NODE = 32;    // mDBC sums: 4x4 matrix, 4 density, 3x4 velocity
  static constexpr int NGRAD = 7;    // strain rate (6, Voigt order) and the Shepard sum
  static constexpr int GRAD = 8;    // their row, padded to 64 bytes: a pair's scatter touches one cache line

  // inputs
  double rho0, c0, dp, coefh, delta;
  double gravity[3];
  int diffusion, wall_model, hbp, sps;
  double mu0, K, n_index, tau_y, m_papa, mu_max;
  double cs_smag, ci_sps, det_min;
  // van Driest damping of the SPS length: A+ and the friction velocity of y+ = y u_tau / nu,
  // y measured from the wall cylinder cyl
  enum { SPS_SMAGORINSKY, SPS_NIKURADSE };
  int sps_length, sps_damping;
  enum { SPS_STRESS, SPS_VISCOSITY };
  int sps_form;
  // the SPS stress tensor enters the force pass; mu differs per particle (HBP, eddy viscosity);
  // fluid-wall pairs take muw (the wall function's, or the eddy form's laminar part), not mu;
  // the force pass takes per-pair viscosities
  bool sps_stress() const { return sps && sps_form == SPS_STRESS; }
  bool mu_varies() const { return hbp || (sps && sps_form == SPS_VISCOSITY); }
  bool wall_pair_viscosity() const { return wall_function || (sps && sps_form == SPS_VISCOSITY); }
  bool var_viscosity() const { return mu_varies() || wall_function; }
  // `wall_function spalding kappa B`: the fluid's viscosity in its wall pairs from Spalding's law,
  // for fluid particles within `wall_reach` of the wall cylinder (default: all)
  int wall_function;
  double wf_kappa, wf_b, wf_reach;
  // `wall_sample Y1 Y2` (Y2 > 0 when set): the band whose mean speed and distance give the wall
  // stress; wf_tau, the last one (rho u_tau^2, 0 before the first step or without a sample)
  double wf_y1, wf_y2, wf_tau;
  double damp_aplus, damp_utau;
  WallCylinder cyl;
  std::vector<int> wall_types;
  int scheme, bql, tvf, zero_mean;
  int porosity, ieps, ideps;    // `porosity yes`: index of the custom d_sph_eps (EDAC: and d_sph_deps)
  const double *eps;    // its array, fetched at each compute (atoms may have grown)
  double edac_alpha, pb_factor;
  double shift_u, shift_factor, shift_cap;    // deltaplus: reference velocity, scale, cap / shift_u
  int ale_form;

  // derived
  double h, cut, alpha, fscale, B, hdiff, reach;
  int dim;
  std::vector<int> is_wall;    // per type
  std::vector<double> reach_type;    // per wall type: longest vector to a ghost node
  int ighost[3];    // custom property indices of the mDBC ghost-node vector

  // per-atom work arrays sized nmax, rebuilt every step
  int nmax_work;
  double *pressure, *mu, *gammadot, *shepard, *vol;
  double *lsq;    // SPS: the squared length l^2 of nu_SPS = l^2 |S| of each local atom
  double *muw;    // wall function: each fluid atom's viscosity in its pairs with walls
  double **vstar, **grad, **tau, **node;
  double *pass_sums;    // the WCSPH force pass's sums, 8 doubles per atom (pair_forces_t)
  double *pavg, *nsum, **ahat;    // EDAC: average pressure, density sum, transport acceleration
  double **dshift;    // deltaplus: the shifting sum, then the shifting velocity
  int comm_stage;
  // OpenMP threads of the pair passes (pair_sph_wendland_threads.h): `threads N`, 1 = serial
  int nthreads;
  static constexpr int MAX_THREADS = 64;
  static constexpr int MAX_TARGETS = 3;
  struct SumTarget {
    double *base;    // nall rows of ncol doubles, contiguous
    int ncol;
    bool walls_only;
  };
  std::vector<std::vector<double>> thread_sums;    // thread t > 0: its copies of a pass's sums
  template <class Body>
  void threaded_rows(const int *first, int ntargets, const SumTarget *targets, Body body);
  const int *near_offsets() const { return compact ? near_first.data() : nullptr; }
  const int *node_offsets() const { return compact ? node_first.data() : nullptr; }
  // per-atom state of the pair passes packed into one 128-byte record per atom (owned and
  // ghost), so that a neighbour costs two cache lines instead of one per array; filled once
  // per pass from the fields that pass reads (aux: 1/(P + B) for WCSPH, the volume for EDAC;
  // aux2: the true density rho/eps for WCSPH, 1/m for EDAC)
  struct alignas(64) State {
    double x, y, z, m;
    double vvx, vvy, vvz, rho;    // velocity in the viscous term (walls: no-slip mirror)
    double vcx, vcy, vcz, inv_rho;    // velocity in continuity (walls: their own)
    double p, aux, mu, aux2;
  };
  std::vector<State> state;
  // a block of neighbours j of atom i for the blocked pair loops: the fields every force pass
  // reads, as arrays the vectorised loop runs over (the passes add their own beside it)
  static constexpr int BLOCK = 16;
  struct Block {
    alignas(64) double dx[BLOCK], dy[BLOCK], dz[BLOCK], rhoj[BLOCK], irj[BLOCK], pj[BLOCK];
    alignas(64) double mj[BLOCK], dvx[BLOCK], dvy[BLOCK], dvz[BLOCK];
    int jidx[BLOCK];
    void gather(int k, int j, const State &si, const State &sj)
    {
      jidx[k] = j;
      dx[k] = si.x - sj.x;
      dy[k] = si.y - sj.y;
      dz[k] = si.z - sj.z;
      rhoj[k] = sj.rho;
      irj[k] = sj.inv_rho;
      pj[k] = sj.p;
      mj[k] = sj.m;
      dvx[k] = si.vvx - sj.vvx;
      dvy[k] = si.vvy - sj.vvy;
      dvz[k] = si.vvz - sj.vvz;
    }
    // padding beyond the row's end: finite everywhere (the passes give it F = 0)
    void pad(int k)
    {
      jidx[k] = 0;
      dx[k] = dy[k] = dz[k] = dvx[k] = dvy[k] = dvz[k] = pj[k] = 0.0;
      rhoj[k] = irj[k] = mj[k] = 1.0;
    }
  };
  std::vector<unsigned char> wall_atom;    // per atom (owned and ghost): is a wall particle
  // per owned atom: a fluid particle of this pair (a row of its list, not a wall); under pair
  // hybrid the other styles' atoms (SPH-DEM's spheres) are not
  std::vector<unsigned char> fluid_row;
  const unsigned char *fluid_rows();
  void pack_state(bool wcsph);
  double ncapped, nfallback;
  int rate_output, shepard_output;

  // compact lists (CSR over the half list's ilist order), rebuilt with each neighbour build:
  // pairs within 2h + skin, and the wall-fluid pairs whose fluid particle lies within 2h +
  // skin of the wall particle's ghost node; wall-wall pairs dropped. The wall-fluid cutoff
  // 2h + |g|max keeps most list entries outside both.
  int compact;
  bigint lists_built;    // neighbor->ncalls at the last compaction
  std::vector<int> near_first, near_j, node_first, node_j;
  std::vector<double> wall_used;    // per atom: a wall particle within 2h + skin of a fluid one
  struct Span {
    const int *j;
    int n;
  };
  // pairs within 2h at this step: the first pair pass of a step (the strain rate, the WCSPH
  // force or the EDAC summation density) keeps, per row and in list order, the compact list's
  // entries within 2h, and the later passes of the step run over those only (the others give
  // every pass exact zeros)
  std::vector<int> kept_j, kept_n;
  int *keep_j;    // set while the first pass runs: where its rows write their kept entries
  bool step_kept;
  void begin_step_pairs(bool later_passes);
  void end_keep_pairs();
  Span near_pairs(int ii, int i) const;
  Span node_pairs(int ii, int i) const;
  void compact_lists();

  void allocate();
  void grow_work();
  double mass_of(int) const;
  void wall_density_and_velocity();
  void solve_wall_node(int);
  void velocity_gradients();
  template <bool WALLS, int DIM, bool SHEP> void gradient_sums();
  void sps_lengths();
  void wall_viscosities();
  int effective_viscosity(int);
  void pair_forces();
  template <bool WALLS, bool SPS, bool POROUS, bool SHIFT> void pair_forces_diff(int);
  template <bool WALLS, bool SPS, int DIFF, bool VARVISC, bool POROUS, bool SHIFT> void pair_forces_t();

  // scheme edac (pair_sph_wendland_edac.cpp)
  void edac_compute();
  void summation_density();
  void remove_mean_rate();
  template <bool SPS, bool VARVISC, bool GSUM, bool BQL, bool POROUS> void edac_forces_t();
  template <bool POROUS> void edac_forces();

  // scheme deltaplus (pair_sph_wendland_deltaplus.cpp); Sun et al. 2017's anti-clustering weight
  // R (W/W(dp))^4 of the shifting sums, which the force pass takes
  static constexpr double SHIFT_R = 0.2;
  void deltaplus_compute();
  void shifting_velocities();
  template <int FORM, bool WALLS> void ale_terms_t();
};

}    // namespace LAMMPS_NS

#endif
