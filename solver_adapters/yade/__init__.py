"""YADE room: sphere packings of the pipe section (packing.py) and DEM contact runs (contact.py),
run under Debian's /usr/bin/python3.11 by runner.py (README.md)."""
