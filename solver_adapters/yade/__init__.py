"""YADE room: sphere packings of the pipe section as the adapter protocol's three verbs
(packing.py: render, run, read of a PackingScene; workflow rule `packing`), and the DEM contact
runs of the verification (contact.py), each run under Debian's /usr/bin/python3.11 by runner.py
(README.md)."""

from .packing import read, render, run

__all__ = ["render", "run", "read"]
