"""One entry point: the reference axial velocity profile u(xi) of a Scene."""

from __future__ import annotations

from . import laminar, turbulent


def reference_profile(scene):
    """Return (name, callable xi -> u in m/s) for the scene's primary reference curve."""
    R, U = scene.geometry.R, scene.U
    if scene.turbulence is None:
        return "analytical", lambda xi: laminar.laminar_profile(xi, scene.rheology, U, R)
    Re = scene.reynolds["Re"].value
    if Re <= 20000:
        return "seventh_power_law", lambda xi: turbulent.seventh_power_profile(xi, U)
    return "reichardt_composite", lambda xi: turbulent.composite_profile(xi, U, Re)
