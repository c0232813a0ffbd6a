// fix sph/wendland/integrate: kick-drift-kick (velocity Verlet) for SPH particles with a
// half-step (or predicted) density update and a predicted velocity (vest) for the viscous and
// continuity terms. `hold_volume D` (WCSPH in a closed domain) scales the group's density after
// each step so that its true volume, sum m eps / rho, stays its mass over rho0 (1 + D).
#ifndef PIPEBENCH_FIX_SPH_WENDLAND_INTEGRATE_H
#define PIPEBENCH_FIX_SPH_WENDLAND_INTEGRATE_H

#include "fix.h"

namespace LAMMPS_NS {

class FixSPHWendlandIntegrate : public Fix {
 public:
  FixSPHWendlandIntegrate(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void initial_integrate(int) override;
  void final_integrate() override;
  void reset_dt() override;
  double compute_scalar() override;

 private:
  void hold_fluid_volume();
  double dtv, dtf;
  double last_scale;    // hold_volume: the factor of the last step (the fix's scalar, minus 1)
  int density_only;    // DBC wall particles: density evolves, position and velocity do not
  int predict;         // forces at the predicted field rho(n) + dt D(n), trapezoidal update
  int edac;            // the pair runs scheme edac: integrate its pressure and transport velocity
  int hold_volume;     // scale rho so that sum m eps / rho = sum m / (rho0 (1 + offset)) over the group
  int ieps;            // hold_volume: index of d_sph_eps where the pair is porous, else -1
  double rho0;
  double offset;    // hold_volume: the held mean true density over rho0, minus 1
  class PairSPHWendland *pair;
};

}    // namespace LAMMPS_NS

#endif
