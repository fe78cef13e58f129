"""Odometry (3.1, 3.2, 3.2.1) in exact arithmetic, written from the equations.

Conventions as in firmware/include/odometry.h: theta counter-clockwise, dtheta = (d_r - d_l)/a
(the sign of (2.4)/(10.4)); robot frame Y forward, X left; "turn first, then drive".
"""
from __future__ import annotations

from typing import NamedTuple

from .backend import Array, Backend
from .params import Params


class Increment(NamedTuple):
    dl: Array      # left wheel distance, m
    dr: Array      # right wheel distance, m
    dx: Array      # leftward, m (robot X of ch. 10)
    dy: Array      # forward, m (robot Y of ch. 10)
    dtheta: Array  # rad
    ds: Array      # |d_l| + |d_r|, m (Delta s of 10.12-10.15)


def wheel_distances(dn_l: Array, dn_r: Array, p: Params, b: Backend) -> tuple[Array, Array]:
    """(3.2.1): d = pulses / (pulses per mm), in metres."""
    return b.arr(dn_l) * b.const(p.m_per_pulse_l), b.arr(dn_r) * b.const(p.m_per_pulse_r)


def heading_change(dn_l: Array, dn_r: Array, p: Params, b: Backend) -> Array:
    """(3.2.1) dtheta = (d_r - d_l) / a, counter-clockwise positive."""
    return b.arr(dn_r) * b.const(p.rad_per_pulse_r) - b.arr(dn_l) * b.const(p.rad_per_pulse_l)


def step_segment(dn_l: Array, dn_r: Array, p: Params, b: Backend) -> Increment:
    """(3.2): d = (d_l + d_r)/2, then dy = d cos dtheta (forward), dx = d sin dtheta (left)."""
    dl, dr = wheel_distances(dn_l, dn_r, p, b)
    dth = heading_change(dn_l, dn_r, p, b)
    d = (dl + dr) / 2
    return Increment(dl, dr, d * b.sin(dth), d * b.cos(dth), dth, abs(dl) + abs(dr))


def step_arc(dn_l: Array, dn_r: Array, p: Params, b: Backend) -> Increment:
    """(3.1): the centre moves on an arc of radius r = d/dtheta: forward r sin dtheta, left
    r (1 - cos dtheta); straight (d, 0) when dtheta = 0."""
    dl, dr = wheel_distances(dn_l, dn_r, p, b)
    dth = heading_change(dn_l, dn_r, p, b)
    d = (dl + dr) / 2
    zero = dth == 0
    safe = b.where(zero, b.const(1), dth)
    r = d / safe
    fwd = b.where(zero, d, r * b.sin(safe))
    left = b.where(zero, b.const(0) * d, r * (1 - b.cos(safe)))
    return Increment(dl, dr, left, fwd, dth, abs(dl) + abs(dr))
