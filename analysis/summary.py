"""Rows of a figure table: one per (case, solver, level), errors against the reference binned
and stored in each result.nc when it was written (pipebench.result.with_reference)."""

from __future__ import annotations

import json
import math

from pipebench import tables
from pipebench.binning import bin_profile
from pipebench.config import regime_settings, scheme_of, split_run_key
from pipebench.provenance import stale_reason
from pipebench.result import read_result
from pipebench.status import LEGACY, OK, STALE
from references.measured import measured_profile
from references.turbulent import friction_factor

from .errors import profile_errors

# particle-laden runs: no analytical reference; their key numbers instead (CFD-DEM read)
PARTICLE_COLUMNS = ["n_particles", "C_s_measured", "jump_window_mean", "window_s_sampled",
                    "u_liquid_centre", "u_liquid_wall", "u_particle_centre", "u_particle_wall", "c_over_cs_area_mean",
                    "c_over_cs_bottom", "c_over_cs_top", "c_over_cs_lower_mean",
                    "c_over_cs_upper_mean", "window_50_rms_dc", "window_25_rms_dc"]
# time-stepped particle methods (SPH): the step and its bound, the weak compressibility, and
# the particle-scale shear that sets the disorder error (lammps README); blank for other runs
STEPPED_COLUMNS = ["scheme", "dt", "dt_limit", "density_variation_max", "density_mean_drift", "particle_reynolds",
                   "cross_velocity_rms"]
COLUMNS = ["figure", "family", "case", "solver", "level", "resolution", "n_elements", "wall_s",
           "cores", "n_steps", "status", "rms_error", "wall_error", "max_error", "flow_rate_error",
           "turbulence", "friction_factor", "friction_factor_colebrook", "friction_factor_blasius",
           "friction_error", "y_plus_first_cell", "rms_error_measured", "measured_reference",
           ] + STEPPED_COLUMNS + PARTICLE_COLUMNS + ["stale", "reason"]
PARTICLE_FAMILIES = ("particle_laden_laminar", "particle_laden_turbulent")


NO_REFERENCE = "result.nc carries no stored reference (written before u_reference): rerun it"


def is_turbulent(attrs):
    return attrs.get("turbulence", "laminar") != "laminar"


def result_row(figure, config, path):
    """Table row of one result.nc; errors are NaN unless the run is ok."""
    ds = read_result(path)
    a = ds.attrs
    a["status"] = LEGACY.get(a["status"], a["status"])
    row = {"figure": figure, "family": a["family"], "case": a["case"], "solver": a["solver"],
           "level": a["level"], "resolution": a.get("resolution", ""),
           "n_elements": a["n_elements"], "wall_s": a["wall_s"], "cores": a["cores"],
           "status": a["status"], "reason": a["reason"], "stale": stale_reason(config, a)}
    errors = {"rms_error": math.nan, "wall_error": math.nan, "max_error": math.nan}
    row["n_steps"] = a.get("n_steps", "")
    row["turbulence"] = a.get("turbulence", "")
    row.update({k: a.get(k, "") for k in STEPPED_COLUMNS})
    if a["family"] in PARTICLE_FAMILIES:
        row.update({k: a.get(k, math.nan) for k in PARTICLE_COLUMNS})
        if math.isfinite(a.get("U_measured", math.nan)):
            row["flow_rate_error"] = a["U_measured"] / a["U_target"] - 1
    elif a["status"] == OK and "u_reference" not in ds:
        row.update(status=STALE, reason=NO_REFERENCE)
    elif a["status"] == OK:
        errors = profile_errors(ds["u_liquid"].values, ds["u_reference"].values, a["U_target"])
        row["flow_rate_error"] = a["U_measured"] / a["U_target"] - 1
        if is_turbulent(a):
            row.update(turbulent_columns(ds))
    row.update({k: errors[k] for k in ("rms_error", "wall_error", "max_error")})
    ds.attrs["stale"] = row["stale"]  # tables built from the datasets (convergence) carry it on
    return row, ds


def binned_measured(attrs):
    """(label, binned u) of the measured/DNS profile at the run's Re, or None without data."""
    found = measured_profile(attrs["Re"])
    if found is None:
        return None
    label, curve = found
    U = attrs["U_target"]
    mean, _ = bin_profile(lambda xi: U * curve(xi), attrs["R"])
    return label, mean


def stored_case(attrs):
    """The case entry the run was written with (its config_settings), or {}."""
    try:
        return json.loads(attrs["config_settings"])[0]
    except (KeyError, TypeError, ValueError, IndexError):
        return {}


def friction_from_wall_stress(a):
    """Darcy friction factor 8 tau_w/(rho U^2) and its smooth-pipe correlations at the run's Re,
    for a run that stores its wall shear stress but no friction factor (SPH: the drive's mean)."""
    rho = stored_case(a).get("fluid", {}).get("rho")
    tau = a.get("wall_shear_stress", math.nan)
    if rho is None or not math.isfinite(tau):
        return {}
    return {"friction_factor": 8 * tau / (rho * a["U_target"] ** 2),
            "friction_factor_colebrook": friction_factor(a["Re"], "colebrook"),
            "friction_factor_blasius": friction_factor(a["Re"], "blasius")}


def turbulent_columns(ds):
    a = ds.attrs
    out = {k: a.get(k, math.nan) for k in ("friction_factor", "friction_factor_colebrook",
                                            "friction_factor_blasius", "y_plus_first_cell")}
    if not math.isfinite(out["friction_factor"]):
        out.update(friction_from_wall_stress(a))
    out["friction_error"] = out["friction_factor"] / out["friction_factor_colebrook"] - 1
    measured = binned_measured(a)
    if measured is not None:
        out["measured_reference"] = measured[0]
        out["rms_error_measured"] = profile_errors(ds["u_liquid"].values, measured[1], a["U_target"])["rms_error"]
    return out


def method_label(solver, scheme=""):
    """A run's method in legends and notes: the solver, with its SPH scheme where it has one."""
    return f"{solver}[{scheme}]" if scheme else solver


def key_scheme(config, case, key):
    """(solver, scheme) of a run key for a case under the preset ('' scheme: none, or the
    preset has no settings for it)."""
    solver, _ = split_run_key(key)
    settings = regime_settings(config, key, config["cases"][case]["family"])
    return solver, scheme_of(settings, solver) if settings is not None else ""


def pending_row(figure, config, case, key, status, why):
    """Row of a solver (run key) the case lists but that has no result: status not_run or
    not_available."""
    solver, scheme = key_scheme(config, case, key)
    return {"figure": figure, "family": config["cases"][case]["family"], "case": case,
            "solver": solver, "scheme": scheme, "level": "", "resolution": "", "n_elements": "",
            "wall_s": "", "cores": "", "status": status, "rms_error": "", "wall_error": "",
            "max_error": "", "reason": f"solver {key!r} {why}"}


def write_csv_atomic(rows, path, columns=COLUMNS):
    """A figure table (COLUMNS unless told) through pipebench's one CSV writer."""
    tables.write_csv_atomic(rows, path, columns)
