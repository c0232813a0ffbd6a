"""Read an SPH pipe run back into the normalized result Dataset.

The sampled fluid particles (every chunk of the sampling window) are Lagrangian samples: they
are binned into the 40 semi-annular sections with analysis.binning.bin_lagrangian, exactly like
PEPT locations. An `over_budget` run still gets the profile of its last window, so that the
tables can show how far it got; its status says it is not a steady-state result.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pipebench.binning import bin_lagrangian
from pipebench.result import base_attrs, make_result

CONTROL_ATTRS = ("c0", "c0_mach", "coefh", "dp", "h", "t_dev", "mu_max", "n_wall_layers", "control_time",
                 "particle_reynolds")


def read(scene, case_dir, run):
    case_dir = Path(case_dir)
    ctl = json.loads((case_dir / "control.json").read_text())
    out = run.outcome
    attrs = base_attrs(scene)
    attrs.update({
        "status": run.status, "reason": run.reason, "wall_s": run.wall_s,
        "n_steps": run.n_steps, "dt": ctl["dt"], "scheme": ctl.get("scheme", "paper"), "dt_limit": ctl["dt_limit"],
        "solver_version": run.solver_version, "n_elements": ctl["n_fluid"],
        "n_wall_particles": ctl["n_wall"], "section_length": ctl["length"],
        "density_variation_max": out.get("density_variation_max", np.nan),
        "density_variation_run_max": out.get("density_variation_run_max", np.nan),
        "density_mean_drift": out.get("density_mean_drift", np.nan),
        # kinetic energy over the start's, largest after any chunk (the blow-up check's number)
        "ke_ratio_max": out.get("ke_ratio_max", np.nan),
        "steady": int(bool(out.get("steady", False))),
        "steady_change": out.get("steady_change", np.nan),
        "steady_tolerance": ctl["steady_tolerance"],
        "steady_step": out.get("steady_step") if out.get("steady_step") is not None else -1,
        "sampled_windows": out.get("sampled_windows", 0),
        "sampling_restarts": out.get("sampling_restarts", 0),
        # standard error of the sampled profile over U (RMS and largest over the sections)
        "sampling_se": out.get("sampling_se", np.nan), "sampling_se_max": out.get("sampling_se_max", np.nan),
        "sample_se_target": ctl["sample_se_target"],
        "sampling_se_goal": out.get("sampling_se_goal", np.nan),
        "start_jitter": ctl["start_jitter"],
        # RMS cross-stream particle velocity over U while sampling: all of it is disorder in
        # an axial laminar flow
        "cross_velocity_rms": out.get("cross_velocity_rms", np.nan) / scene.U,
        "steps_per_s": out.get("steps_per_s", np.nan),
        # set-up wall time, and the CPU time of the stepping loop (pipebench/plan.py's cost model)
        "setup_s": out.get("setup_s", np.nan), "loop_cpu_s": out.get("loop_cpu_s", np.nan),
        "simulated_time": run.n_steps * ctl["dt"],
        "driving": "body force a0 = 2 tau_w/(rho R) corrected by a PI controller on the flux",
        "drive_analytical": ctl["drive"],
        "gravity_applied": int(ctl["gravity"] is not None),
        "wall_model": "mDBC, radial ghost nodes",
        "mesh": (f"3D periodic section {ctl['n_axial']} dp long, cubic fluid lattice, "
                 f"{ctl['n_wall_layers']} wall layers "
                 f"({'rings' if scene.settings.get('wall_layout') == 'rings' else 'cubic lattice'})"),
    })
    attrs.update({k: ctl[k] for k in CONTROL_ATTRS if ctl.get(k) is not None})
    attrs.update({f"dt_{name}": value for name, value in ctl["dt_bounds"].items()})
    if ctl["hbp"]:
        attrs["hbp_m"], attrs["viscosity_cap"] = ctl["hbp"][3], ctl["hbp"][4]
    a = out.get("drive_mean", np.nan)
    if np.isfinite(a):
        # the converged drive balances the wall shear: tau_w = rho a R / 2
        attrs["drive_mean"], attrs["drive_ratio"] = a, a / ctl["drive"]
        attrs["wall_shear_stress"] = scene.rheology.rho * a * scene.geometry.R / 2
    samples = case_dir / "samples.npz"
    if not samples.exists():
        return make_result(attrs)
    s = np.load(samples)
    if s["u"].size == 0:
        return make_result(attrs)
    mean, std, count = bin_lagrangian(s["y"], s["z"], s["u"], scene.geometry.R)
    attrs["U_measured"] = out.get("U_measured", float(np.mean(s["u"])))
    attrs["flow_rate_error"] = (attrs["U_measured"] - scene.U) / scene.U
    # the particles' number mean over U: not the flux (drive.profile_flux); kept to show the gap
    if np.isfinite(out.get("U_particles", np.nan)):
        attrs["U_particles_over_U"] = out["U_particles"] / scene.U
    attrs["n_sections_sampled"] = int((count > 0).sum())
    return make_result(attrs, u_liquid=mean, u_liquid_std=std)
