"""One run, end to end: Scene -> adapter render/run/read -> result.nc (atomic).

Whatever happens inside the adapter, a result file with a status and a reason comes out:
a crash or divergence is a recorded result, never a workflow failure. A full disk is the one
exception: no result is written and run_case raises an error naming the run and ENOSPC.
"""

from __future__ import annotations

import dataclasses
import errno
import sys
import traceback
from pathlib import Path

from solver_adapters import adapter

from .result import base_attrs, make_result, with_reference, write_atomic, write_text_atomic
from .config import split_run_key
from .runner import check_name
from .scene import build_scene
from .tables import copy_atomic


def run_case(config, solver, case_name, level, output, log_path=None, inputs=None):
    """Run one (solver, case, level) and write its normalized result to output; solver may be a
    run key solver@scheme (a further scheme of the regime, pipebench.config.split_run_key).

    log_path, if given, receives a one-line summary (the solver logs stay next to the result);
    inputs are the workflow outputs the run starts from (run_inputs), given to the adapter as
    scene.inputs; without them a particle-laden room makes its packing beside the case.
    """
    base, scheme = split_run_key(solver)
    for value, what in ((base, "solver"), (scheme or base, "scheme"), (case_name, "case"),
                        (level, "level")):
        check_name(value, what)
    output = Path(output)
    scene = build_scene(config, case_name, solver, level)
    scene = dataclasses.replace(scene, inputs={k: str(v) for k, v in (inputs or {}).items() if v})
    try:
        ds = run_scene(scene, base, output)
    except OSError as exc:
        if no_space(exc):
            raise no_space_error(solver, case_name, level, output, exc) from exc
        raise
    if log_path:
        summary = (f"{solver} {case_name} {level}: status={ds.attrs['status']} wall_s={ds.attrs['wall_s']:.3f} "
                   f"n_steps={ds.attrs['n_steps']} reason={ds.attrs['reason']}\n")
        try:
            write_text_atomic(summary, log_path)
        except OSError as exc:  # the written result stands: its summary is only a copy of it
            if not no_space(exc):
                raise
            print(f"{exc}; the result is written: {summary}", file=sys.stderr)
    return ds


def run_packing(config, key, case_name, level):
    """The PackingScene of a run whose room fills its section with a YADE packing (a
    `packing_length`), None for the others."""
    room = adapter(split_run_key(key)[0])
    if not hasattr(room, "packing_length"):
        return None
    from solver_adapters.yade.packing import packing_scene

    scene = build_scene(config, case_name, key, level)
    return packing_scene(scene, room.packing_length(scene))


def packing_path(preset, packing, results="results"):
    """Where rule `packing` writes a PackingScene's file."""
    return f"{results}/packings/{preset}/{packing.file_name()}"


def run_inputs(config, key, case_name, level, results="results"):
    """The workflow outputs a run takes: {'packing': its YADE packing file} (rule `packing`)
    for a particle-laden room, {} otherwise. The file is named by what the packing depends on,
    so runs of the same particles share it."""
    packing = run_packing(config, key, case_name, level)
    return {} if packing is None else {"packing": packing_path(config["preset"], packing, results)}


def run_scene(scene, base, output):
    """The adapter's render, run and read of scene, written to output (a failure as a result)."""
    case_dir = output.parent / "case"
    try:
        module = adapter(base)
        module.render(scene, case_dir)
        run = module.run(scene, case_dir, scene.settings["budget_s"])
        ds = module.read(scene, case_dir, run)
        keep_logs(case_dir, output.parent, getattr(run, "logs", []))
    except Exception as exc:  # a broken adapter must still leave a recorded result
        if no_space(exc):
            raise
        attrs = base_attrs(scene)
        attrs["reason"] = f"{type(exc).__name__}: {exc}"
        write_text_atomic(traceback.format_exc(), output.parent / "error.log")
        ds = make_result(attrs)
    try:
        ds = with_reference(ds, scene)
    except Exception as exc:  # the run's own result still stands; analysis marks it stale
        ds.attrs["reason"] = f"{ds.attrs['reason']}; no reference stored: {type(exc).__name__}: {exc}"
    # a job killed while writing leaves its temporary file behind: never read, removed here
    for stale in output.parent.glob(f".{output.name}.*.part"):
        stale.unlink(missing_ok=True)
    write_atomic(ds, output)
    return ds


def no_space(exc):
    """Whether exc, or an exception it arose from, is a file system out of space (or quota)."""
    while exc is not None:
        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
            return True
        exc = exc.__cause__ or exc.__context__
    return False


def no_space_error(solver, case_name, level, output, exc):
    """A full disk is no property of the run: no result is written, so that the job fails and
    its rerun, once there is room, redoes the run."""
    return OSError(errno.ENOSPC, f"run {solver} {case_name} {level}: no space left on device in "
                   f"{output.parent} ({exc}); no result written, rerun it when there is room")


def keep_logs(case_dir, dest, names):
    for name in names:
        src = Path(case_dir) / name
        if src.exists():
            copy_atomic(src, Path(dest) / name)
