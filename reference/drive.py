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
    """(7.2.8) with (2.3, 2.4): the turn's wheel speed u = min(k |dpsi| a / 2,
    sqrt(a_max a |dpsi|), v_max) with the sign of dpsi (the speed law 11.3 for the wheels' arc
    |dpsi| a / 2), v_l,r = v -+ u, the forward part reduced so both wheels stay within v_max."""
    a = b.const(p.v("wheel_base_cal"))
    mag = abs(dpsi)
    lin = b.const(p.v("k_heading")) * mag * a / 2
    stop = b.sqrt(b.const(p.v("a_max")) * a * mag)
    vmax = b.const(p.v("v_wheel_max"))
    u = b.where(lin < stop, lin, stop)
    u = b.where(u > vmax, vmax, u)
    half = b.where(dpsi < 0, -u, u)
    room = vmax - u
    vv = b.clip(v, -room, room)
    return vv - half, vv + half


def ramp(current: Array, target: Array, p: Params, b: Backend) -> Array:
    """(2.14): a setpoint moves towards its target by at most a_max per 1 ms tick."""
    dv = b.const(p.v("dv_max_per_tick"))
    return b.clip(target, current - dv, current + dv)
