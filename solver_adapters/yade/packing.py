"""Packings of d_p spheres in an axially periodic pipe section, made by YADE, kept in one neutral
format that the OpenFOAM and LAMMPS adapters both read: the YADE room's adapter verbs render,
run and read on a PackingScene (pipebench.adapter), `make` for all three and the file.

Neutral format: a netCDF file (xarray Dataset) over dimension `particle` with variables x, y, z
(centre, m; pipe axis along x through y = z = 0, x in [0, L)) and d (diameter, m), and attributes
C_s_target, C_s_measured, seed, R, L, d_p, rho_s, n_particles, max_overlap_pp_over_dp,
max_overlap_wall_over_dp, wall_s, status, reason, solver_version, method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from pipebench.tables import atomic_file, copy_atomic
from solver_adapters.yade.runner import run_written, scene_result, write_scene

OVERLAP_TOL = 1e-3  # largest allowed overlap, fraction of d_p
GROWTH = {"shrink": 0.5, "growth_stages": 20, "steps_per_stage": 200, "max_relax_steps": 20000,
          "grow_young": 1.0e7, "wall_segments": 72, "wall_pieces": 4}
PAPER_CONTACT = {"E": 4.0e5, "nu": 0.5, "e": 0.75, "mu": 0.4}
PACKING_BUDGET_S = 300  # wall-time budget of one packing, far above what a pipe section takes (README)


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


@dataclass(frozen=True)
class PackingScene:
    """What a packing depends on: the YADE room's scene (pipebench.adapter). A particle-laden
    run's packing is packing_scene(scene, length) of its Scene, the same for cfd_dem and sph_dem
    wherever their sections are equally long and their seeds equal."""
    C_s: float
    R: float
    L: float
    d_p: float
    seed: int
    rho_s: float = 1014.0
    settle_s: float = 0.0

    @property
    def n(self):
        return particle_count(self.C_s, self.R, self.L, self.d_p)

    def file_name(self):
        """The file name of an unsettled packing (a run's) from every other field, each number
        as Python writes it, which reads back to the same float (rule `packing` parses it):
        equal scenes share one file."""
        if self.settle_s:
            raise ValueError("a settled packing has no run file name")
        return f"cs{self.C_s!r}_d{self.d_p!r}_rho{self.rho_s!r}_R{self.R!r}_L{self.L!r}_seed{self.seed}.nc"


def packing_scene(scene, length=None):
    """The PackingScene of a particle-laden Scene: its particles, pipe radius, section length
    (the adapter's own where it rounds the section, else the scene's) and `packing_seed`."""
    q = scene.particles
    if q is None:
        raise ValueError(f"case {scene.case!r}: solver {scene.solver} needs a particle-laden case")
    return PackingScene(C_s=float(q.C_s), R=float(scene.geometry.R),
                        L=float(scene.geometry.length if length is None else length),
                        d_p=float(q.d_p), seed=int(scene.settings.get("packing_seed", 1)),
                        rho_s=float(q.rho_s))


def render(scene, case_dir):
    """The YADE packing scene's parameter file in case_dir."""
    params = dict(GROWTH, R=scene.R, L=scene.L, d=scene.d_p, n=scene.n, seed=int(scene.seed),
                  rho=scene.rho_s, overlap_tol=OVERLAP_TOL / 2, settle_s=scene.settle_s,
                  **PAPER_CONTACT)
    if scene.settle_s > 0:
        from verification.dem import contact as dc
        from solver_adapters.yade.contact import normal_damping_ratio

        params["betan"] = normal_damping_ratio(PAPER_CONTACT["e"])
        params["settle_dt"] = dc.auto_dt(dc.impact_case("pair", PAPER_CONTACT["E"],
                                                        PAPER_CONTACT["e"], 0.1, rho=scene.rho_s,
                                                        d=scene.d_p))[0]
    return write_scene("packing", params, case_dir)


def run(scene, case_dir, budget_s):
    """YADE on the rendered scene (runner.run_written): its record."""
    return run_written("packing", case_dir, budget_s)


def read(scene, case_dir, run):
    """The neutral packing Dataset (module docstring); a failed run gives no particles and its
    status and reason."""
    result = scene_result("packing", case_dir, run)
    attrs = {"C_s_target": scene.C_s, "seed": int(scene.seed), "R": scene.R, "L": scene.L,
             "d_p": scene.d_p, "rho_s": scene.rho_s, "n_particles": scene.n,
             "settle_s": scene.settle_s, "status": run["status"], "reason": run["reason"],
             "solver_version": run["solver_version"], "socket_polls": run["socket_polls"],
             "wall_s": run["wall_s"],
             "method": "random sequential addition at d/2, YADE radius growth (frictionless), "
                       "relaxation to overlap < 1e-3 d" + (", settled with Hertz-Mindlin"
                                                         if scene.settle_s > 0 else "")}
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
        if worst > OVERLAP_TOL and scene.settle_s == 0:
            ds.attrs.update(status="failed", reason=f"overlap {worst:.3g} d_p after relaxation")
    for k in "xyzd":
        ds[k].attrs["units"] = "m"
    return ds


def write_packing(ds, out_path):
    """ds at out_path, whole or not at all (pipebench.tables.atomic_file)."""
    with atomic_file(out_path) as tmp:
        ds.to_netcdf(tmp)


def make(scene, out_path, work_dir=None, budget_s=PACKING_BUDGET_S):
    """render, run and read of a PackingScene in work_dir (default: beside out_path), the
    packing written at out_path; returns the Dataset (with the failure's status, if any)."""
    out_path = Path(out_path)
    work_dir = Path(work_dir) if work_dir else out_path.with_suffix("")
    render(scene, work_dir)
    ds = read(scene, work_dir, run(scene, work_dir, budget_s))
    write_packing(ds, out_path)
    return ds


def make_packing(C_s, R, L, d_p, seed, out_path, rho_s=1014.0, settle_s=0.0, budget_s=PACKING_BUDGET_S,
                 work_dir=None):
    """make() of the PackingScene of these numbers."""
    return make(PackingScene(C_s=C_s, R=R, L=L, d_p=d_p, seed=int(seed), rho_s=rho_s,
                             settle_s=settle_s), out_path, work_dir, budget_s)


def packing_for(scene, case_dir, length=None):
    """The packing a particle-laden run starts from, checked ok: the workflow's packing file
    (scene.inputs['packing'], rule `packing`) after checking that it is this run's, or, for a
    run outside the workflow, one made by the same room; either way it is kept beside case_dir
    as packing/packing.nc, with the run's other case files (reports.pictures draws it)."""
    want = packing_scene(scene, length)
    given = getattr(scene, "inputs", {}).get("packing")
    kept = Path(case_dir).parent / "packing" / "packing.nc"
    if given:
        ds = load_packing(given)
        have = {f: ds.attrs.get(k) for f, k in (("C_s", "C_s_target"), ("R", "R"), ("L", "L"),
                                               ("d_p", "d_p"), ("seed", "seed"), ("rho_s", "rho_s"))}
        wrong = {f: (v, getattr(want, f)) for f, v in have.items() if v != getattr(want, f)}
        if wrong:
            raise ValueError(f"case {scene.case!r}: packing {given} is not this run's: "
                             + ", ".join(f"{f} {a} != {b}" for f, (a, b) in wrong.items()))
        copy_atomic(given, kept)
    else:
        ds = make(want, kept, kept.parent / "yade")
    if ds.attrs["status"] != "ok":
        raise RuntimeError(f"YADE packing failed: {ds.attrs['reason']}")
    return ds


def load_packing(path):
    with xr.open_dataset(path) as ds:
        return ds.load()
