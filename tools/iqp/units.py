"""Physical units of the firmware's variables, from their names.

The firmware names carry units (x_m, theta, dtheta, *_mps, *_mm, *_decideg, dn_*), and the
covariance fields (xx, xy, ..., tt) and gains (k) have fixed formats.  This maps a name (a
variable, or a struct path such as f->x.theta or d.dx_m) to its Q class and unit, so that a
counterexample reads in metres, radians, ticks, mm and 0.1 deg.
"""
from __future__ import annotations

import math
import re
from typing import Any

# (pattern on the last path component, Q class or None for plain integers, unit)
RULES: list[tuple[str, str | None, str]] = [
    (r"^(theta|dtheta|th|heading_rad|.*_rad|dpsi.*|goal_theta.*|z_compass|zc|nu_angle)$", "ANGLE", "rad"),
    (r"^(xx|xy|yy)$", "COV", "m^2"),
    (r"^(xt|yt)$", "COV", "m rad"),
    (r"^tt$", "COV", "rad^2"),
    (r"^(r|s_cov|r_extra.*|q[xyt]|var_.*)$", "COV", "m^2 or rad^2"),
    (r"^(k|kj|k\[\d\])$", "GAIN", "1, m/rad or rad/m"),
    (r"^(s|c|dir_[sc]|a13|a23)$", "TRIG", "1 (or m/rad)"),
    (r"^.*_mps$", "SPEED", "m/s"),
    (r"^.*_mm(_s)?$", None, "mm"),
    (r"^.*_decideg$", None, "0.1 deg"),
    (r"^(dn_[lr]|dn|raw_[lr]|.*pulses.*|enc_[lr]|last_[lr])$", None, "encoder pulses"),
    (r"^.*(_ms|holdoff_ms|tick)$", None, "ms (ticks)"),
    (r"^(.*_m|x|y|z|mx|my|d|ds|dx|dy|dl|dr|nu)$", "POS", "m"),
]


def classify(name: str) -> tuple[str | None, str] | None:
    last = re.split(r"->|\.", name)[-1]
    last = re.sub(r"!\d+(@\d+)?(#\d+)?$", "", last)  # CBMC's SSA suffixes
    for pat, cls, unit in RULES:
        if re.match(pat, last):
            return cls, unit
    return None


def physical(name: str, value: int, cfg: dict[str, Any]) -> str | None:
    """value of variable `name` in physical units, or None if the name has no known unit."""
    c = classify(name)
    if c is None:
        return None
    cls, unit = c
    if cls is None:
        return f"{value} {unit}"
    bits = int(cfg["q"]["Q_" + cls])
    x = value / 2 ** bits
    if cls == "ANGLE":
        deg = cfg.get("angle_deg") and not name.endswith("_rad")
        if deg:
            return f"{x:.9g} deg (Q{bits}, degrees)"
        return f"{x:.9g} rad = {math.degrees(x):.6g} deg (Q{bits})"
    return f"{x:.9g} {unit} (Q{bits})"
