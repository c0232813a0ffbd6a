"""Verification rooms: solver checks against theory that are not pipe-flow runs."""
