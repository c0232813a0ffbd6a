"""Write OpenFOAM dictionaries through foamlib (no string templates)."""

from pathlib import Path

from foamlib import FoamFile


def header(cls, obj):
    """The FoamFile header entry of a dictionary of class cls named obj."""
    return {"version": 2.0, "format": "ascii", "class": cls, "object": obj}


def write_field(case_dir, name, cls, dims, value, boundary):
    """0/<name>: a field with dimensions (length, time), a uniform internal value and its
    boundary dictionary."""
    return write_dict(Path(case_dir) / "0" / name, {
        "FoamFile": header(cls, name),
        "dimensions": FoamFile.DimensionSet(length=dims[0], time=dims[1]),
        "internalField": value,
        "boundaryField": boundary,
    })


def write_dict(path, entries):
    """Create (or extend) the dictionary file at path with entries, in one write."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    f = FoamFile(path)
    with f:
        for key, value in entries.items():
            f[key] = value
    return f
