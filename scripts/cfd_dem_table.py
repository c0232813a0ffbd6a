"""Print the CFD-DEM runs of a preset as the markdown table of solver_adapters/dpmfoam/README.md.

    .venv/bin/python scripts/cfd_dem_table.py [preset]
"""

import math
import sys
from pathlib import Path

from pipebench.result import read_result

HEAD = ("| case | status | particles | cells | steps | chunks | wall s | flux error | jump / J_1 "
        "(window spread) | u_l centre / wall | u_p centre / wall | c/C_s lower / upper | "
        "c/C_s bottom / top | y_p/R | window 50/25 % |")


def row(a):
    U = a["U_target"]
    j1 = float(str(a.get("jump_history", "nan")).split(",")[0])  # the first guess, J_1
    f = lambda k: a.get(k, math.nan)  # noqa: E731
    return (f"| {a['case']} | {a['status']}{': ' + str(a['reason'])[:60] if a['reason'] else ''} "
            f"| {f('n_particles')} | {f('n_elements')} | {a['n_steps']} | {f('chunks')} "
            f"| {a['wall_s']:.0f} | {100 * f('flux_error'):+.2f} % "
            f"| {f('jump_window_mean') / j1:.2f} ({100 * f('jump_window_spread'):.1f} %) "
            f"| {f('u_liquid_centre') / U:.2f} / {f('u_liquid_wall') / U:.3f} "
            f"| {f('u_particle_centre') / U:.2f} / {f('u_particle_wall') / U:.2f} "
            f"| {f('c_over_cs_lower_mean'):.3f} / {f('c_over_cs_upper_mean'):.3f} "
            f"| {f('c_over_cs_bottom'):.2f} / {f('c_over_cs_top'):.2f} "
            f"| {f('particle_y_mean_over_R'):+.3f} "
            f"| {100 * f('window_50_rms_dc'):.0f} / {100 * f('window_25_rms_dc'):.0f} |")


def main(preset="default"):
    print(HEAD)
    print("|" + "---|" * (HEAD.count("|") - 1))
    for path in sorted(Path("results/runs", preset, "cfd_dem").glob("*/L*/result.nc")):
        print(row(read_result(path).attrs))


if __name__ == "__main__":
    main(*sys.argv[1:])
