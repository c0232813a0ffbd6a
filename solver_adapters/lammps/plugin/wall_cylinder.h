// `wall_cylinder x|y|z C1 C2 R`, the cylindrical wall that pair sph/wendland (the van Driest
// damping's wall distance) and fix sph/dem/couple (the porosity's wall correction) both take:
// the axis, the centre's two coordinates across it, the radius. One parser, so both commands
// accept and refuse the same words.
#ifndef PIPEBENCH_WALL_CYLINDER_H
#define PIPEBENCH_WALL_CYLINDER_H

#include "error.h"
#include "lammps.h"
#include "utils.h"

#include <cmath>
#include <string>

namespace LAMMPS_NS {

struct WallCylinder {
  int axis = -1;    // -1: no cylinder given
  double c[2] = {0.0, 0.0}, r = 0.0;

  // reads arg[iarg + 1 .. iarg + 4] (iarg is the keyword); style names the command in errors
  void parse(LAMMPS *lmp, const char *style, int narg, char **arg, int iarg)
  {
    if (iarg + 4 >= narg) lmp->error->all(FLERR, "Illegal {} wall_cylinder: needs x|y|z C1 C2 R", style);
    const std::string ax = arg[iarg + 1];
    if (ax != "x" && ax != "y" && ax != "z")
      lmp->error->all(FLERR, "{} wall_cylinder axis must be x, y or z, got {}", style, ax);
    axis = ax[0] - 'x';
    c[0] = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
    c[1] = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
    r = utils::numeric(FLERR, arg[iarg + 4], false, lmp);
    if (r <= 0.0) lmp->error->all(FLERR, "{} wall_cylinder needs a radius > 0, got {}", style, r);
  }

  // the distance of x from the axis
  double radius(const double *x) const
  {
    const double a = x[(axis + 1) % 3] - c[0], b = x[(axis + 2) % 3] - c[1];
    return std::hypot(a, b);
  }
};

}    // namespace LAMMPS_NS

#endif
