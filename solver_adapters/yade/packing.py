"""Packings of d_p spheres in an axially periodic pipe section, made by YADE, kept in one neutral
format that the OpenFOAM and LAMMPS adapters both read.

Neutral format: a netCDF file (xarray Dataset) over dimension `particle` with variables x, y, z
(centre, m; pipe axis along x through y = z = 0, x in [0, L)) and d (diameter, m), and attributes
C_s_target, C_s_measured, seed, R, L, d_p, rho_s, n_particles, max_overlap_pp_over_dp,
max_overlap_wall_over_dp, wall_s, status, reason, solver_version, method.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import xarray as xr

from solver_adapters.yade.runner import run_scene

OVERLAP_TOL = 1e-3  # largest allowed overlap, fraction of d_p
GROWTH = {"shrink": 0.5, "growth_stages": 20, "steps_per_stage": 200, "max_relax_steps": 20000,
          "grow_young": 1.0e7, "wall_segments": 72, "wall_pieces": 4}
PAPER_CONTACT = {"E": 4.0e5, "nu": 0.5, "e": 0.75, "mu": 0.4}


def particle_count(C_s, R, L, d):
    """Number of spheres whose volume is closest to C_s of the section volume pi R^2 L."""
    return max(1, round(C_s * math.pi * R**2 * L / (math.pi * d**3 / 6)))


def measured_fraction(ds):
    """Solids volume fraction of a packing: sphere volume inside the section / (pi R^2 L). The
    spheres' parts beyond r = R (a wall overlap of at most OVERLAP_TOL d) are not subtracted;
    `containment_error` reports them."""
    R, L = float(ds.attrs["R"]), float(ds.attrs["L"])
    volume = float(np.sum(math.pi * ds["d"].values ** 3 / 6))
    return volume / (math.pi * R**2 * L)


def containment_error(ds):
    """Largest distance a sphere reaches beyond the pipe wall, as a fraction of its diameter."""
    r = np.hypot(ds["y"].values, ds["z"].values) + ds["d"].values / 2
    return float(np.max((r - float(ds.attrs["R"])) / ds["d"].values))


def max_pair_overlap(ds):
    """Largest sphere-sphere overlap (periodic along x), as a fraction of d_p, from the positions."""
    from scipy.spatial import cKDTree

    if ds.sizes["particle"] < 2:
        return 0.0
    L, d = float(ds.attrs["L"]), ds["d"].values
    lo = min(ds["y"].min().item(), ds["z"].min().item())
    pts = np.column_stack([ds["x"].values % L, ds["y"].values - lo, ds["z"].values - lo])
    span = float(pts[:, 1:].max()) + 2 * d.max()
    tree = cKDTree(pts, boxsize=[L, 2 * span, 2 * span])
    pairs = tree.query_pairs(float(d.max()), output_type="ndarray")
    if pairs.size == 0:
        return 0.0
    gap = np.linalg.norm(_periodic_delta(pts[pairs[:, 0]] - pts[pairs[:, 1]], L), axis=1)
    contact = (d[pairs[:, 0]] + d[pairs[:, 1]]) / 2
    return float(max(0.0, np.max((contact - gap) / d.max())))


def _periodic_delta(delta, L):
    delta = delta.copy()
    delta[:, 0] -= L * np.round(delta[:, 0] / L)
    return delta


def make_packing(C_s, R, L, d_p, seed, out_path, rho_s=1014.0, settle_s=0.0, budget_s=300,
                 work_dir=None):
    """Run the YADE packing scene and write the neutral netCDF at out_path; returns the Dataset.
    A failed run writes a Dataset with no particles and status/reason attributes."""
    out_path = Path(out_path)
    work_dir = Path(work_dir) if work_dir else out_path.with_suffix("")
    n = particle_count(C_s, R, L, d_p)
    params = dict(GROWTH, R=R, L=L, d=d_p, n=n, seed=int(seed), rho=rho_s,
                  overlap_tol=OVERLAP_TOL / 2, settle_s=settle_s, **PAPER_CONTACT)
    if settle_s > 0:
        from verification.dem import contact as dc
        from solver_adapters.yade.contact import normal_damping_ratio

        params["betan"] = normal_damping_ratio(PAPER_CONTACT["e"])
        params["settle_dt"] = dc.auto_dt(dc.impact_case("pair", PAPER_CONTACT["E"],
                                                        PAPER_CONTACT["e"], 0.1, rho=rho_s,
                                                        d=d_p))[0]
    start = time.perf_counter()
    record, result = run_scene("packing", params, work_dir, budget_s)
    attrs = {"C_s_target": C_s, "seed": int(seed), "R": R, "L": L, "d_p": d_p, "rho_s": rho_s,
             "n_particles": n, "settle_s": settle_s, "status": record["status"],
             "reason": record["reason"], "solver_version": record["solver_version"],
             "socket_polls": record["socket_polls"],
             "method": "random sequential addition at d/2, YADE radius growth (frictionless), "
                       "relaxation to overlap < 1e-3 d" + (", settled with Hertz-Mindlin"
                                                         if settle_s > 0 else "")}
    if result is None:
        ds = xr.Dataset({k: ("particle", np.zeros(0)) for k in "xyzd"}, attrs=attrs)
    else:
        ds = xr.Dataset({k: ("particle", np.asarray(result[k], dtype=float)) for k in "xyzd"},
                        attrs=attrs)
        # YADE's last contact list lags the final positions by a step: judge the positions
        ds.attrs.update(max_overlap_pp_over_dp=max(result["max_overlap_pp"], max_pair_overlap(ds)),
                        max_overlap_wall_over_dp=max(result["max_overlap_wall"],
                                                     containment_error(ds), 0.0),
                        yade_iterations=result["iterations"], grow_dt=result["grow_dt"])
        ds.attrs["C_s_measured"] = measured_fraction(ds)
        worst = ds.attrs["max_overlap_pp_over_dp"]
        if worst > OVERLAP_TOL and settle_s == 0:
            ds.attrs.update(status="failed", reason=f"overlap {worst:.3g} d_p after relaxation")
    ds.attrs["wall_s"] = time.perf_counter() - start
    for k, unit in zip("xyzd", ["m"] * 4):
        ds[k].attrs["units"] = unit
    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_suffix(".tmp.nc")
    ds.to_netcdf(tmp)
    tmp.replace(out_path)
    return ds


def load_packing(path):
    with xr.open_dataset(path) as ds:
        return ds.load()
