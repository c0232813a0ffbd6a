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


def pytest_collection_modifyitems(config, items):
    if shutil.which("simpleFoam") is None:
        skip = pytest.mark.skip(reason="OpenFOAM not installed (make setup installs it)")
        for item in items:
            if "solver" in item.keywords:
                item.add_marker(skip)
