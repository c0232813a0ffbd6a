"""OpenFOAM adapter (ESI v1912 from Debian): render a Scene into a case, run it, read it back."""

from .read import read
from .render import render
from .run import run

__all__ = ["render", "run", "read"]
