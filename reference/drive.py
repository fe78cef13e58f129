"""Speed law (11.3), delta-angle mode (7.2.8), ramp (2.14), exact."""
from __future__ import annotations

from .backend import Array, Backend
from .params import Params


def speed_law(s: Array, p: Params, b: Backend) -> Array:
    """(11.3) v(s) = sqrt(2 a s), at most the wheel speed limit."""
    v = b.sqrt(2 * b.const(p.v("a_max")) * s)
    vmax = b.const(p.v("v_wheel_max"))
    return b.where(v > vmax, vmax, v)


def delta_angle(v: Array, dpsi: Array, p: Params, b: Backend) -> tuple[Array, Array]:
    """(7.2.8) with (2.3, 2.4): omega = k dpsi within +-omega_max, v_l,r = v -+ omega a/2,
    the forward part reduced so that both wheels stay within v_max."""
    wmax = b.const(p.v("omega_max"))
    omega = b.clip(b.const(p.v("k_heading")) * dpsi, -wmax, wmax)
    half = omega * b.const(p.v("wheel_base_cal")) / 2
    vmax = b.const(p.v("v_wheel_max"))
    room = vmax - abs(half)
    vv = b.clip(v, -room, room)
    return b.clip(vv - half, -vmax, vmax), b.clip(vv + half, -vmax, vmax)


def ramp(current: Array, target: Array, p: Params, b: Backend) -> Array:
    """(2.14): a setpoint moves towards its target by at most a_max per 1 ms tick."""
    dv = b.const(p.v("dv_max_per_tick"))
    return b.clip(target, current - dv, current + dv)
