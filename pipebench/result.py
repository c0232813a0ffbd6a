"""The normalized run result (public interface): one xarray Dataset per run, as netCDF.

Dimension `section` (40), coordinate `r_signed` (section centroid radius over R, negative below
the centreline), variables u_liquid, u_liquid_std (and u_particle, u_particle_std, c_over_cs when
particles exist), and the attributes in REQUIRED_ATTRS. Files are written atomically.
`config_settings` is the JSON of what `config_hash` hashes (case entry, preset settings,
resolution), so that a result whose hash no longer matches today's config can name the field
that changed (pipebench.provenance).
"""

from __future__ import annotations

import errno
import os
import subprocess
from pathlib import Path

import numpy as np
import xarray as xr

from references.profiles import extra_profiles, reference_profile

from .binning import N_SECTIONS, bin_profile, r_signed
from .status import LEGACY, RUN_STATUSES
from .tables import atomic_file, lacks_space

REQUIRED_ATTRS = (
    "solver", "solver_version", "case", "family", "level", "status", "reason", "wall_s", "cores",
    "n_elements", "n_steps", "dt", "dt_limit", "U_target", "U_measured", "git_commit",
    "config_hash", "config_settings",
)
VARIABLE_UNITS = {
    "u_liquid": ("m/s", "section mean axial liquid velocity"),
    "u_liquid_std": ("m/s", "section standard deviation of axial liquid velocity"),
    "u_particle": ("m/s", "section mean axial particle velocity"),
    "u_particle_std": ("m/s", "section standard deviation of axial particle velocity"),
    "c_over_cs": ("1", "local over mean solids concentration"),
}


def git_commit():
    try:
        out = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], capture_output=True,
                             text=True, cwd=Path(__file__).parent, timeout=10)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def base_attrs(scene):
    """Attributes every result of this scene carries, before the run fills in its numbers."""
    # MPI ranks (settings `ranks`) x OpenMP threads per rank (settings `threads`, solver sph only)
    ranks, threads = int(scene.settings.get("ranks", 1)), int(scene.settings.get("threads", 1))
    attrs = {
        "solver": scene.solver, "scheme": scene.scheme, "run_key": scene.run_key,
        "solver_version": "unknown", "case": scene.case,
        "family": scene.family, "level": scene.level, "resolution": scene.resolution,
        "status": "failed", "reason": "", "wall_s": np.nan, "cores": ranks * threads,
        "ranks": ranks, "threads": threads, "n_elements": 0,
        "n_steps": 0, "dt": np.nan, "dt_limit": "", "U_target": scene.U, "U_measured": np.nan,
        # the step over the one its bounds give (regime setting dt_factor; 1 = at the bound)
        "dt_factor": float(scene.settings.get("dt_factor", 1.0)),
        "git_commit": git_commit(), "config_hash": scene.config_hash,
        "config_settings": scene.config_settings,
        "R": scene.geometry.R, "section_length": scene.geometry.length,
        "rheology": scene.rheology.kind, "turbulence": scene.turbulence.model if scene.turbulence else "laminar",
        "wall_shear_stress_ref": scene.wall_shear_stress,
        "plug_radius_ref": scene.plug_radius,
    }
    if scene.particles is not None:
        attrs["d_p"] = scene.particles.d_p
    for name, re in scene.reynolds.items():
        attrs[name] = re.value
        attrs[f"{name}_definition"] = re.definition
    return attrs


def make_result(attrs, **profiles):
    """Dataset over the 40 sections; missing profiles are NaN (a failed run still has shape)."""
    R = attrs.get("R", 1.0)
    data = {}
    names = ["u_liquid", "u_liquid_std"] + [k for k in profiles if k not in ("u_liquid", "u_liquid_std")]
    for name in names:
        values = np.asarray(profiles.get(name, np.full(N_SECTIONS, np.nan)), dtype=float)
        if values.shape != (N_SECTIONS,):
            raise ValueError(f"profile {name} has shape {values.shape}, expected ({N_SECTIONS},)")
        units, long_name = VARIABLE_UNITS[name]
        data[name] = ("section", values, {"units": units, "long_name": long_name})
    ds = xr.Dataset(data, coords={
        "section": np.arange(N_SECTIONS),
        "r_signed": ("section", r_signed(R), {"units": "1", "long_name":
                     "section centroid radius over R, negative below the centreline"}),
    })
    missing = [a for a in REQUIRED_ATTRS if a not in attrs]
    if missing:
        raise ValueError(f"result lacks attributes {missing}")
    if attrs["status"] not in RUN_STATUSES:
        raise ValueError(f"status {attrs['status']!r} not in {RUN_STATUSES}")
    ds.attrs.update({k: _netcdf_safe(v) for k, v in attrs.items()})
    ds.attrs["units"] = "SI: lengths m, velocities m/s, times s, stresses Pa"
    return ds


CURVE_POINTS = 401  # xi = r/R from -1 to 1, where the reference curves are sampled for figures


def with_reference(ds, scene):
    """ds with the run's own reference, as the config defined it when the run was written: the
    curve binned like the run (`u_reference`, 40 sections), the curve itself and any further
    curves of the figure sampled at xi (`curve_<name>`), and the reference's name (`reference`);
    analysis reads these instead of rebuilding the case from today's config."""
    name, profile = reference_profile(scene)
    binned, _ = bin_profile(profile, scene.geometry.R)
    xi = np.linspace(-1, 1, CURVE_POINTS)
    out = ds.assign_coords(xi=("xi", xi, {"units": "1", "long_name": "r/R, signed"}))
    out["u_reference"] = ("section", binned, {"units": "m/s", "long_name": f"{name}, binned"})
    for label, curve in [(name, profile)] + list(extra_profiles(scene)):
        out[f"curve_{label}"] = ("xi", curve(np.abs(xi)), {"units": "m/s", "long_name": label})
    out.attrs["reference"] = name
    return out


def _netcdf_safe(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


HDF5_OVERHEAD = 1 << 16  # bytes of HDF5 metadata beside a result's data, an upper bound


def write_atomic(ds, path):
    """Write to a temporary file in the same folder, then rename: never a half-written result."""
    with atomic_file(path) as tmp:
        try:
            ds.to_netcdf(tmp, engine="netcdf4")
        except Exception as exc:
            # netCDF reports a full disk as "Permission denied" or an HDF error: ask the disk
            if lacks_space(Path(tmp).parent, ds.nbytes + HDF5_OVERHEAD):
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), tmp) from exc
            raise


def write_text_atomic(text, path):
    """A text file written like write_atomic: whole or not at all."""
    with atomic_file(path) as tmp:
        Path(tmp).write_text(text)


NETCDF_SIGNATURES = (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02", b"CDF\x05")  # netCDF-4 (HDF5), classic


class UnreadableResult(ValueError):
    """A result.nc that holds no result: empty, truncated, overwritten, or not of the contract."""


def read_result(path):
    """The Dataset of a result file; UnreadableResult, naming the file and what is wrong with
    it, for a file that is no readable result (a missing one is FileNotFoundError)."""
    path = Path(path)
    size = path.stat().st_size
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except (OSError, ValueError, RuntimeError) as exc:
        with open(path, "rb") as fh:
            head = fh.read(8)
        what = ("an empty file" if size == 0 else f"a truncated or damaged netCDF file of {size} bytes"
                if head.startswith(NETCDF_SIGNATURES) else f"not a netCDF file (it begins {head!r})")
        raise UnreadableResult(f"{path}: unreadable result, {what} ({exc.__class__.__name__}: "
                               f"{exc}); delete it and rerun its run") from exc
    missing = [a for a in REQUIRED_ATTRS if a not in ds.attrs]
    shape = ds["u_liquid"].shape if "u_liquid" in ds else None
    status = ds.attrs.get("status")
    if missing or shape != (N_SECTIONS,) or (status not in RUN_STATUSES and status not in LEGACY):
        why = (f"lacks attributes {missing}" if missing else f"u_liquid has shape {shape}, expected "
               f"({N_SECTIONS},)" if shape != (N_SECTIONS,) else f"status {status!r} is no status word")
        raise UnreadableResult(f"{path}: not a result of the contract (pipebench.result): {why}; "
                               "delete it and rerun its run")
    return ds


def key_numbers(profile, name):
    """Centreline (innermost section pair), near-wall, bottom and top values, and the mean of
    each half. Near the wall means the outermost section with data in each half: no particle
    centre comes within d_p/2 of the wall, so the outer rings hold no particle samples."""
    held = np.isfinite(profile) & (profile != 0) if name == "c_over_cs" else np.isfinite(profile)
    lower = [i for i in range(20) if held[i]]
    upper = [i for i in range(20, 40) if held[i]]
    bottom = float(profile[lower[0]]) if lower else np.nan
    top = float(profile[upper[-1]]) if upper else np.nan
    return {f"{name}_centre": float(np.nanmean(profile[19:21])),
            f"{name}_wall": float(np.nanmean([bottom, top])),
            f"{name}_bottom": bottom, f"{name}_top": top,
            f"{name}_wall_r_over_R": float(abs(r_signed(1.0)[lower[0]])) if lower else np.nan,
            f"{name}_lower_mean": float(np.nanmean(profile[:20])),
            f"{name}_upper_mean": float(np.nanmean(profile[20:]))}
