"""Raw sensor words as the reference reads them (7.2.4, 9.2), written from the rules in
firmware/include/sensors.h and odometry.h: integer logic, exact by nature.

Encoder validation (odometry.h): changes of the 16-bit counters modulo 2^16 as signed values;
the first reading primes; a change beyond enc_delta_max is rejected (no motion) and the
reference reading kept, unless it is the enc_resync_ticks-th rejection in a row, which takes
the new reading and reports a resync (treated as a collision by the EKF).

Collision detection (sensors.h): |a_x| or |a_y| at or above collision_counts starts a
collision unless within collision_holdoff_ms of the last one; words beyond accel_raw_max are
rejected.

Pose words (compass, vision): tenths of a degree 0..3599 and millimetres on the field.
"""
from __future__ import annotations

import numpy as np

from .params import Params

OK, REJECT_JUMP, RESYNC = 0, 1, 2


class Encoders:
    """Validation of the two counters for a batch (integer arrays)."""

    def __init__(self, batch: int, p: Params) -> None:
        self.last = np.zeros((batch, 2), dtype=np.int64)
        self.primed = np.zeros(batch, dtype=bool)
        self.bad = np.zeros(batch, dtype=np.int64)
        self.max = p.i("enc_delta_max")
        self.resync = p.i("enc_resync_ticks")

    def step(self, raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """raw (B, 2) counters -> (pulse changes (B, 2), result code (B,))."""
        raw = raw.astype(np.int64)
        change = (raw - self.last) % 65536
        change = np.where(change >= 32768, change - 65536, change)
        ok = np.all(np.abs(change) <= self.max, axis=1)
        rc = np.where(ok, OK, np.where(self.bad + 1 >= self.resync, RESYNC, REJECT_JUMP))
        rc = np.where(self.primed, rc, OK)
        take = ~self.primed | ok | (rc == RESYNC)
        dn = np.where((self.primed & ok)[:, None], change, 0)
        self.last = np.where(take[:, None], raw, self.last)
        self.bad = np.where(self.primed & ~ok & (rc == REJECT_JUMP), self.bad + 1, 0)
        self.primed = np.ones_like(self.primed)
        return dn, rc


class Collisions:
    """Collision detection from the accelerometer for a batch."""

    def __init__(self, batch: int, p: Params) -> None:
        self.holdoff = np.zeros(batch, dtype=np.int64)
        self.threshold = p.i("collision_counts")
        self.hold = p.i("collision_holdoff_ms")
        self.raw_max = p.i("accel_raw_max")

    def step(self, ax: np.ndarray, ay: np.ndarray, active: np.ndarray) -> np.ndarray:
        ax, ay = np.abs(ax.astype(np.int64)), np.abs(ay.astype(np.int64))
        h = np.where(active & (self.holdoff > 0), self.holdoff - 1, self.holdoff)
        valid = (ax <= self.raw_max) & (ay <= self.raw_max)
        hit = active & valid & ((ax >= self.threshold) | (ay >= self.threshold)) & (h == 0)
        self.holdoff = np.where(hit, self.hold, h)
        return hit


def compass_ok(raw: np.ndarray, p: Params) -> np.ndarray:
    return raw <= p.i("compass_raw_max")


def pose_ok(x_mm: np.ndarray, y_mm: np.ndarray, th: np.ndarray, p: Params) -> np.ndarray:
    return ((th >= 0) & (th <= p.i("angle_raw_max")) & (x_mm >= 0) & (x_mm <= p.i("field_x_mm"))
            & (y_mm >= 0) & (y_mm <= p.i("field_y_mm")))
