"""Latency compensation by extrapolation of the observation (4.2.2, 10.6), exact.

The reference keeps the motion of every prediction (field frame, heading change) and sums
the last L of them: z' = z + sum, R' = R + (half the motion inside the +-J spread)^2; and
the encoder pulses of every tick, whose sum over the window gives its process noise
(reference.ekf.correct_pose).  Like
the firmware, it knows no motion before start-up (the buffer holds K_LAT_BUF_LEN entries,
one of which is the start), so a latency longer than the history uses the whole history.
"""
from __future__ import annotations

import numpy as np

from . import angles
from .backend import Array, Backend
from .params import Params


class Motions:
    """The predicted motion of the last ticks, per trajectory of a batch."""

    def __init__(self, batch: int, p: Params, b: Backend) -> None:
        self.b = b
        self.cap = p.i("lat_buf_len") - 1  # entries beyond the start entry
        self.mx: list[Array] = []
        self.my: list[Array] = []
        self.mt: list[Array] = []
        self.nl: list[np.ndarray] = []
        self.nr: list[np.ndarray] = []
        self.batch = batch

    def push(self, mx: Array, my: Array, mt: Array, dn_l: np.ndarray | None = None,
             dn_r: np.ndarray | None = None) -> None:
        """One tick's motion and encoder changes (None: no pulses counted)."""
        zero = np.zeros(self.batch, dtype=np.int64)
        self.mx.append(mx)
        self.my.append(my)
        self.mt.append(mt)
        self.nl.append(zero if dn_l is None else np.abs(np.asarray(dn_l, dtype=np.int64)))
        self.nr.append(zero if dn_r is None else np.abs(np.asarray(dn_r, dtype=np.int64)))
        if len(self.mx) > self.cap:
            del self.mx[0], self.my[0], self.mt[0], self.nl[0], self.nr[0]

    def pulses(self, ticks: int) -> tuple[np.ndarray, np.ndarray]:
        """Each wheel's encoder pulses in the last `ticks` ticks (clipped to the history)."""
        n = len(self.nl)
        lo = n - min(ticks, n)
        zero = np.zeros(self.batch, dtype=np.int64)
        return sum(self.nl[lo:], zero), sum(self.nr[lo:], zero)

    def between(self, older: int, newer: int) -> tuple[Array, Array, Array]:
        """Sum of the motions of the ticks after `older` ticks ago up to `newer` ticks ago
        (each clipped to the history)."""
        n = len(self.mx)
        lo, hi = n - min(older, n), n - min(newer, n)
        zero = self.b.arr(np.zeros(self.batch))
        sx, sy, st = zero, zero, zero
        for k in range(lo, hi):
            sx, sy, st = sx + self.mx[k], sy + self.my[k], st + self.mt[k]
        return sx, sy, st


def compensate(m: Motions, latency_ms: int, jitter_ms: int, z: tuple[Array, Array, Array],
               b: Backend) -> tuple[tuple[Array, Array, Array], tuple[Array, Array, Array]]:
    """(10.6): the fix moved by the motion since it was taken, and the variance widening."""
    sx, sy, st = m.between(latency_ms, 0)
    z_now = (z[0] + sx, z[1] + sy, angles.normalize(z[2] + st, b))
    wx, wy, wt = m.between(latency_ms + jitter_ms, latency_ms - jitter_ms)
    return z_now, ((wx / 2) ** 2, (wy / 2) ** 2, (wt / 2) ** 2)
