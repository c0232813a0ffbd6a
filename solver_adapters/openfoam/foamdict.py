"""Write OpenFOAM dictionaries through foamlib (no string templates)."""

from pathlib import Path

from foamlib import FoamFile


def write_dict(path, entries):
    """Create (or extend) the dictionary file at path with entries, in one write."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    f = FoamFile(path)
    with f:
        for key, value in entries.items():
            f[key] = value
    return f
