"""Atomic files: written to a temporary file in the same folder, then renamed, so a reader never
sees a half-written one; CSV tables through it."""

from __future__ import annotations

import csv
import errno
import math
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_file(path):
    """Yield a temporary path beside path; on success it replaces path, on error it is removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        # a failed write names no file (or the temporary one): name the file it was for
        if exc.filename in (None, tmp):
            raise OSError(exc.errno, exc.strerror, str(path)) from exc
        raise
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def copy_atomic(src, dest):
    """dest as a copy of src's contents through atomic_file: whole or not at all (its time is
    the copy's, so that Snakemake sees a restored result as new)."""
    with atomic_file(dest) as tmp:
        shutil.copyfile(src, tmp)


def lacks_space(folder, nbytes):
    """Whether writing nbytes into folder fails for want of space (ENOSPC or EDQUOT), asked of
    the file system by writing them: for libraries that report a full disk as something else."""
    fd, probe = tempfile.mkstemp(dir=folder, prefix=".space.", suffix=".part")
    try:
        block = bytes(min(nbytes, 1 << 20))
        written = 0
        while written < nbytes:
            written += os.write(fd, block[:nbytes - written])
        return False
    except OSError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT):
            return True
        raise
    finally:
        os.close(fd)
        os.unlink(probe)


def write_csv_atomic(rows, path, columns):
    """rows (dicts) as CSV with the given columns (others ignored); floats to 6 digits, NaN blank."""
    with atomic_file(path) as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k, "")) for k in columns})


def _fmt(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return value


def as_float(value):
    """A table cell as a float: NaN for a blank or a word (a CSV cell is text)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def level_index(row):
    """The ladder index of a row's level (L0 -> 0); -1 for a row without one (pending, data)."""
    level = str(row.get("level", ""))
    return int(level[1:]) if level.startswith("L") and level[1:].isdigit() else -1
