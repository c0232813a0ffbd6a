import importlib.util
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, validate_config  # noqa: E402


@pytest.fixture
def config():
    cfg = validate_config(builtin_config())
    cfg["preset"] = "smoke"
    return cfg


def _yade_present():
    from solver_adapters.yade._yade_boot import YADE_PY
    from solver_adapters.yade.runner import YADE_PYTHON

    return Path(YADE_PYTHON).exists() and Path(YADE_PY).exists()


# per-solver markers: (is the solver here?, why the test is skipped when not); make setup installs each
SOLVERS = {
    "openfoam": (lambda: all(shutil.which(app) for app in ("blockMesh", "simpleFoam", "DPMFoam")),
                 "OpenFOAM (blockMesh, simpleFoam, DPMFoam) not on PATH"),
    "lammps": (lambda: importlib.util.find_spec("lammps") is not None,
               "the lammps Python module (PyPI wheel) is not installed"),
    "yade": (_yade_present, "Debian yade (python3.11 module) not installed"),
}


def pytest_collection_modifyitems(config, items):
    present = {name: check() for name, (check, _) in SOLVERS.items()}
    for item in items:
        needs = [name for name in SOLVERS if name in item.keywords]
        if "solver" in item.keywords and not needs:
            needs = ["openfoam"]  # a solver test that names no solver: OpenFOAM, as before
        missing = [name for name in needs if not present[name]]
        if missing:
            item.add_marker(pytest.mark.skip(reason="; ".join(SOLVERS[m][1] for m in missing)
                                             + " (make setup installs it)"))
