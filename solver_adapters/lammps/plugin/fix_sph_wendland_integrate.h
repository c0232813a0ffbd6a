// fix sph/wendland/integrate: kick-drift-kick (velocity Verlet) for SPH particles with a
// half-step (or predicted) density update and a predicted velocity (vest) for the viscous and
// continuity terms.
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

 private:
  double dtv, dtf;
  int density_only;    // DBC wall particles: density evolves, position and velocity do not
  int predict;         // forces at the predicted field rho(n) + dt D(n), trapezoidal update
  int edac;            // the pair runs scheme edac: integrate its pressure and transport velocity
  class PairSPHWendland *pair;
};

}    // namespace LAMMPS_NS

#endif
