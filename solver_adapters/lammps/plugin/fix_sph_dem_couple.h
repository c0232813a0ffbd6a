// fix sph/dem/couple: unresolved, locally averaged SPH-DEM coupling (Anderson & Jackson 1967
// model A, as Yang et al. 2024 eq. 19-24, porosity after Robinson, Ramaioli & Luding 2014).
//   fix ID all sph/dem/couple fluid FLUID solid SOLID hc HC rho_f RHO_F
//       [eps_min E] [self_correction suspension|own|yes|no]
//       [wall_correction none|renormalise|mirror] [wall_cylinder x|y|z C1 C2 R]
// Before the pair force (pre_force) it sets each fluid particle's volume fraction
// eps_a = 1 - sum_p V_p W(r_ap, hc) (custom d_sph_eps, read by pair sph/wendland porosity yes),
// clamped at eps_min, and where the custom d_sph_deps exists (pair sph/wendland scheme edac
// porosity yes reads it) its rate along the fluid particle's path, (eps^n - eps^(n-1)) / dt;
// with `wall_correction renormalise` the sum is divided by the fraction of
// the kernel's volume inside the fluid domain (the cylinder `wall_cylinder`), so that a uniform
// solid fraction reads the same up to the wall (the cut kernel otherwise counts the solid beyond
// the wall as fluid); with `mirror` each sphere within 2 hc inside the wall adds an image at the
// radially mirrored distance beyond it (volume times the radius ratio) instead, which also keeps
// eps from rising across the wall. After it (post_force) it gives each sphere
//   f_p = V_p (-grad P + div tau) + f_d   (Di Felice drag, eq. 21-24)
// from the fluid's force density, velocity, porosity and apparent viscosity interpolated at the
// sphere with Shepard-normalised weights V_b W(r_pb, hc) (the drag's voidage without the
// sphere's own volume), and spreads -f_p back on the same
// fluid particles with the same weights, so momentum balances to round-off.
// `self_correction` takes the disturbance that the spread reactions drive out of the averaged
// fluid velocity before the slip enters the drag (the approach of Horwitz & Mani 2016, J.
// Comput. Phys. 318, and Balachandar, Liu & Lakhote 2019, J. Comput. Phys. 376). `own` (`yes`
// is the same) takes out the sphere's own: kappa phi(Re_h) f_p / (6 pi mu hc), kappa the
// kernel's self-interaction, phi the Oseen factor at Re_h = |slip| hc / nu (1 in the Stokes
// limit); without it a sphere of d_p comparable to hc settles much too fast. `suspension` (the
// default) takes out the mean disturbance of the sphere and its neighbours in a random
// suspension at the local solid fraction 1 - eps: given a sphere at x_p, the others sit at the
// hard-sphere pair correlation g(r), so the expected averaged fluid velocity at x_p is
// (M(0) + n int (g - 1) M dr) f_p = int S(k) Mhat(k) dk f_p, M the W-weighted mean Stokes
// velocity of a force spread as W, S the Percus-Yevick structure factor of spheres of the one
// diameter d, with the Oseen factor inside the integral (a table in solid fraction and Re_h
// built at init). The neighbours' drag is otherwise resolved by the fluid and counted again by
// Di Felice's voidage term (lammps README, hindered settling); it reduces to `own` as the solid
// fraction goes to 0. `no` corrects nothing. The fix must come before every other fix that adds
// a force: it reads the pair's force on the fluid. Output vector: min eps, max eps, fluid
// particles clamped, the total coupling force on the spheres (x y z), the largest slip, the
// spheres whose slip the self-correction could not correct. Per-atom output (3 columns): the
// coupling force on each sphere, the reaction on each fluid particle.
#ifndef PIPEBENCH_FIX_SPH_DEM_COUPLE_H
#define PIPEBENCH_FIX_SPH_DEM_COUPLE_H

#include "fix.h"
#include "wall_cylinder.h"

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
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  double memory_usage() override;

  // Di Felice drag on a sphere of diameter d at slip w (fluid minus sphere velocity), porosity
  // e, fluid density rho and viscosity mu; public so the verification can call the same law
  static void difelice(const double w[3], double e, double d, double rho, double mu, double out[3]);

 private:
  enum Stage { FWD_EPS, FWD_FLUID, REV_REACTION };
  enum Correction { NONE, OWN, SUSPENSION };
  int fluid_bit, solid_bit, self_correction;
  double hc, rho_f, eps_min;
  double cut, alpha, kappa;    // support 2 hc, W normalisation, self-interaction
  static constexpr int PHI_N = 280;    // Oseen factor table, 40 points a decade of Re_h
  double u0_table, phi_lo, phi_hi;      // Stokes mean disturbance, log Re_h range of the table
  std::vector<double> phi;
  static constexpr int PSI_N = 55;       // suspension table: solid fraction 0 to 0.55 in steps of 0.01
  std::vector<double> psi;               // (PSI_N + 1) x (PHI_N + 1): u_S(phi, Re_h) / u0
  double psi_d;                          // the sphere diameter the table was built for (0: none)
  enum WallCorrection { WALL_NONE, WALL_RENORMALISE, WALL_MIRROR };
  // wall_correction renormalise: the fluid domain is the cylinder cyl (radius cyl.r about the
  // axis cyl.axis through (cyl.c[0], cyl.c[1]) in the other two coordinates), and each fluid
  // particle's solid sum is divided by the part of its kernel inside it, a table over the
  // distance from the axis (1 below wall_lo, the distance where the support first reaches the wall)
  int wall_correction;
  WallCylinder cyl;
  double wall_lo;
  static constexpr int WALL_N = 1000;
  std::vector<double> wall_frac;
  void wall_table();
  double inside_fraction(const double *p) const;
  // wall_correction mirror: a sphere within 2 hc inside the wall has an image at the mirrored distance
  // beyond it (radially), of its volume times the radius ratio (so that a uniform solid stays
  // uniform across the wall); returns false where it has none
  bool image_of(const double *p, double img[3], double &scale) const;
  std::vector<double> img_x, img_v;
  std::vector<double *> img_rows;
  int ieps, ideps, stage, nmax;    // ideps: custom d_sph_deps (the rate of eps), -1 without it
  class PairSPHWendland *pair;
  double **fdens, *fmu, *fvol, **react;
  double out[8];

  // uniform cells of size cut over the local + ghost atoms of one group (head/next lists)
  struct Cells {
    double lo[3], size;
    int n[3];
    std::vector<int> head, next;
    void build(double **x, int nall, const int *mask, int bit, double cell, double *blo, double *bhi);
    int index(const double *p, int d[3]) const;
  };
  Cells solid_cells, fluid_cells, image_cells;
  void bounds(double *lo, double *hi) const;
  double w(double r) const;
  double oseen_table();
  double oseen_factor(double re) const;
  void suspension_table(double d);
  double suspension_factor(double solid, double re) const;
  void porosity(bool rate);
  void grow();
};

}    // namespace LAMMPS_NS

#endif
