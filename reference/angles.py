"""Angle normalisation and the innovation wrap (10.4), in exact arithmetic."""
from __future__ import annotations

from .backend import Array, Backend


def normalize(theta: Array, b: Backend) -> Array:
    """The representative of theta in [0, 2 pi) (end of 10.4)."""
    return b.mod(theta, 2 * b.pi)


def diff(z: Array, theta: Array, b: Backend) -> Array:
    """The shortest signed difference z - theta, in [-pi, pi) (start of 10.4: add or subtract
    360 deg to the measurement when the difference exceeds 180 deg)."""
    return b.wrap(z - theta, b.pi)
