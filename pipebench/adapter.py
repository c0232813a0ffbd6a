"""The adapter protocol: the three verbs every solver room offers (solver_adapters/*), each a
module-level function; pipebench.pipeline.run_case and the YADE packing rule call nothing else.

render(scene, case_dir)          writes the solver input into case_dir (created anew)
run(scene, case_dir, budget_s)   runs it as logged subprocesses within budget_s; returns a run
                                 record (pipebench.runner.RunRecord or the room's own, with at
                                 least status, reason, wall_s, solver_version and logs)
read(scene, case_dir, run)       the run's outcome as one xarray Dataset: a run result of the
                                 40 sections (pipebench.result) or, for the YADE room, a packing
                                 (solver_adapters.yade.packing)

`scene` is a pipebench.scene.Scene; for the YADE room it is a packing's own scene
(solver_adapters.yade.packing.PackingScene).
"""

from __future__ import annotations

import inspect
from typing import Any, Protocol, runtime_checkable

VERBS = {"render": ("scene", "case_dir"), "run": ("scene", "case_dir", "budget_s"),
         "read": ("scene", "case_dir", "run")}


@runtime_checkable
class Adapter(Protocol):
    def render(self, scene: Any, case_dir: Any) -> Any: ...

    def run(self, scene: Any, case_dir: Any, budget_s: float) -> Any: ...

    def read(self, scene: Any, case_dir: Any, run: Any) -> Any: ...


def protocol_errors(room):
    """What keeps a room (module) from the protocol: a missing verb, or a verb whose positional
    parameters are not the protocol's; an empty list where it conforms."""
    errors = []
    for verb, params in VERBS.items():
        fn = getattr(room, verb, None)
        if not callable(fn):
            errors.append(f"{getattr(room, '__name__', room)}: no {verb}()")
            continue
        got = tuple(p.name for p in inspect.signature(fn).parameters.values()
                    if p.default is inspect.Parameter.empty)
        if got != params:
            errors.append(f"{room.__name__}.{verb}{got}: must take {params}")
    return errors


def checked(room):
    """room itself where it conforms (isinstance of Adapter and protocol_errors), else TypeError."""
    errors = [] if isinstance(room, Adapter) else [f"{room.__name__} is no Adapter"]
    errors += protocol_errors(room)
    if errors:
        raise TypeError("; ".join(errors))
    return room
