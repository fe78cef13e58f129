"""The VFH+ planner of the thesis (5.7, 11.2) in exact arithmetic (mpmath), with the margin
of every discrete decision.

Written from the algorithm's description (firmware/include/vfh.h, docs/vfh.md), in the
geometric terms of that description: sector angles, the distance of a point from a ray, the
distance of a disc from a wedge, circles.  firmware/src/vfh.c decides the same questions
differently (a rotated table of unit vectors, signs of cross and dot products, squared norms,
integer angles), so agreement between the two is evidence about both.

Inputs are the integers the firmware takes (`Scene`), read as exact binary fractions.  The
constants come from the configuration (iqp.config), never re-typed: by default the values the
firmware's integer constants stand for (integer / 2^q, exactly), so that a comparison sees
only the firmware's arithmetic; with quantized=False the physical values of ranges.toml.

Every discrete decision comes with its *margin*, the signed distance from its decision
boundary (metres or radians), so that a differential test can ignore a disagreement that
lies within the firmware's rounding of a boundary:

    rule1[k]        dist[k] + slack - goal_dist          (sector blocked by rule 1 iff < 0)
    member[k]       min over obstacles of |distance of the disc from sector k's wedge| (m),
                    and for an obstacle the robot is inside |w . c_k| (m)
    wall_side[k]    smallest |component| of the centre direction along an axis whose wall
                    line the robot is already beyond (the one-sided wall flips at 0)
    inside[i]       |o - p| - R                           (robot inside the disc iff < 0)
    circle_right[i], circle_left[i]
                    (r + R) - |o - c|                     (obstacle meets that circle iff > 0)
    side[i]         alpha, the obstacle's bearing relative to the heading (right iff <= 0,
                    left iff >= 0; the decisions flip at 0 and at +-pi)
    window[k]       min(gamma_k - phi_right, phi_left - gamma_k)   (rule 2 blocks iff < 0),
                    its magnitude at most pi - |gamma_k| where the wrap at +-pi decides
    tie[k]          |gamma_k| - |gamma_(20-k)| for k = 1 .. 9      (the search's tie rule)

and, for the error analysis of the wall distances, wall_axes[k]: (room, |d|) of every wall the
centre ray can reach, its distance being room / |d| (d the direction's component on that axis).
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache
from typing import Any, Optional, Sequence

import mpmath

from iqp import config

DEFAULT_DPS = 50


# ---- parameters ------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class VfhParams:
    """The planner's constants (mpf, SI units, radians) and the input formats."""

    sectors: int
    obstacle_max: int
    enlarge: Any  # R, radius of an enlarged obstacle
    wall_x: tuple[Any, Any]
    wall_y: tuple[Any, Any]
    pose_x: tuple[Any, Any]
    pose_y: tuple[Any, Any]
    dist_max: Any
    goal_slack: Any
    inv_mu_g: Any  # 1/(mu g) of (2.17)
    turn_radius_max: Any
    q_pos: int
    q_angle: int
    q_speed: int
    quantized: bool
    q_trig: int = 30  # the direction table's format (the error analysis of compare())


def _value(res: config.Resolved, name: str, quantized: bool) -> Any:
    e = res.entries[name]
    bits = res.cfg.bits(e.q)
    if not quantized or bits is None:
        return e.value
    return mpmath.mpf(res.const(name)) / mpmath.mpf(2) ** bits


def _range(res: config.Resolved, name: str, quantized: bool) -> tuple[Any, Any]:
    e = res.entries[name]
    bits = res.cfg.bits(e.q)
    if not quantized or bits is None:
        return e.lo, e.hi
    lo, hi = res.rng(name)
    return mpmath.mpf(lo) / mpmath.mpf(2) ** bits, mpmath.mpf(hi) / mpmath.mpf(2) ** bits


def params_from_cfg(cfg: config.QConfig, quantized: bool = True) -> VfhParams:
    with mpmath.workdps(config.PREC_DPS):
        res = config.resolve(cfg)
        if quantized:
            inv_mu_g = _value(res, "vfh_inv_mu_g", True)
        else:
            inv_mu_g = 1 / (res.entries["mu_friction"].value * res.entries["g_accel"].value)
        return VfhParams(
            sectors=res.const("vfh_sectors"), obstacle_max=res.const("obstacle_max"),
            enlarge=_value(res, "vfh_enlarge", quantized),
            wall_x=_range(res, "vfh_wall_x", quantized), wall_y=_range(res, "vfh_wall_y", quantized),
            # which obstacles are ignored is decided on the integer pose rectangle in any mode
            pose_x=_range(res, "pose_x", True), pose_y=_range(res, "pose_y", True),
            dist_max=_range(res, "vfh_dist", quantized)[1],
            goal_slack=_value(res, "vfh_goal_slack", quantized), inv_mu_g=inv_mu_g,
            turn_radius_max=_range(res, "vfh_turn_radius", quantized)[1],
            q_pos=cfg.q["Q_POS"], q_angle=cfg.q["Q_ANGLE"], q_speed=cfg.q["Q_SPEED"],
            quantized=quantized, q_trig=cfg.q["Q_TRIG"])


@lru_cache(maxsize=None)
def params(cfg_pairs: tuple[str, ...] = (), quantized: bool = True) -> VfhParams:
    """Parameters of the configuration given as ('Q_POS=24', ...) pairs."""
    return params_from_cfg(config.parse_q_overrides(list(cfg_pairs)), quantized)


def params_from_fw(fw: Any, quantized: bool = True) -> VfhParams:
    """Parameters of the configuration a loaded binding (iqp.binding.load()) was built for."""
    cfg = config.QConfig(q=dict(fw.cfg["q"]), angle_deg=bool(fw.cfg["angle_deg"]))
    return _params_cached(tuple(sorted(cfg.q.items())), cfg.angle_deg, quantized)


@lru_cache(maxsize=None)
def _params_cached(q: tuple[tuple[str, int], ...], deg: bool, quantized: bool) -> VfhParams:
    return params_from_cfg(config.QConfig(q=dict(q), angle_deg=deg), quantized)


# ---- inputs and result -------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Scene:
    """One call of vfh_evaluate, as the integers the firmware takes."""

    x: int  # Q_POS
    y: int
    heading: int  # Q_ANGLE, radians
    v: int  # Q_SPEED
    goal: tuple[int, int]  # Q_POS
    obstacles: Sequence[tuple[int, int]] = ()  # Q_POS, index i = obstacle number
    valid: Optional[int] = None  # bit mask; None: every listed obstacle is valid


@dataclasses.dataclass
class VfhRef:
    dist: list[Any]
    blocked: int
    blocked_goal: int
    blocked_turn: int
    inside: int
    ignored: int
    chosen: int
    heading: Any  # radians, [-pi, pi)
    free: Any
    goal: tuple[Any, Any]
    goal_dist: Any
    goal_bearing: Any
    turn_radius: Any
    window_right: Any
    window_left: Any
    centre: list[Any]  # each sector's centre direction, [-pi, pi)
    gamma: list[Any]  # turn from the heading to each sector's centre, [-pi, pi)
    # margins (see the module docstring)
    rule1: list[Any]
    member: list[Any]
    wall: list[Any]  # uncapped wall distance per sector
    wall_axes: list[list[tuple[Any, Any]]]  # (room, |component|) of the reachable walls
    obstacle_dist: list[Any]  # nearest counted obstacle per sector (inf: none)
    wall_side: list[Any]
    inside_margin: dict[int, Any]
    circle_right: dict[int, Any]
    circle_left: dict[int, Any]
    side: dict[int, Any]
    window: list[Any]
    tie: dict[int, Any]


# ---- geometry (module level, so that a test can seed a bug into one piece) ----------------------

def wrap(a: Any) -> Any:
    """a in [-pi, pi)."""
    two_pi = 2 * mpmath.pi
    r = a - two_pi * mpmath.floor((a + mpmath.pi) / two_pi)
    return r if r < mpmath.pi else r - two_pi


def sector_centre(beta: Any, k: int, n: int) -> Any:
    """Sector k is centred at beta + k * 360/n degrees (counter-clockwise from the goal)."""
    return beta + k * 2 * mpmath.pi / n


def half_width(n: int) -> Any:
    return mpmath.pi / n


def ray_point_distance(angle: Any, w_angle: Any, w_norm: Any) -> Any:
    """Distance of the point at polar coordinates (w_norm, w_angle) from the ray from the
    origin at `angle`: to its line if the point projects onto the ray, else to the origin."""
    phi = abs(wrap(w_angle - angle))
    return w_norm * mpmath.sin(phi) if phi < mpmath.pi / 2 else w_norm


def wedge_margin(centre: Any, hw: Any, w_angle: Any, w_norm: Any, radius: Any) -> Any:
    """Signed distance of the disc (centre at polar (w_norm, w_angle), radius) from the wedge
    of half width hw around `centre`: <= 0 iff they meet.  For a disc centre inside the wedge:
    -(radius + distance of the centre from the wedge's boundary)."""
    d_edge = min(ray_point_distance(centre - hw, w_angle, w_norm),
                 ray_point_distance(centre + hw, w_angle, w_norm))
    if abs(wrap(w_angle - centre)) <= hw:
        return -(radius + d_edge)
    return d_edge - radius


def wall_distance(p: tuple[Any, Any], angle: Any, prm: VfhParams) -> tuple[Any, list, Any]:
    """Distance from p along `angle` to the wall line it moves towards (one-sided walls of the
    wall rectangle), uncapped.  Also returns, for the error analysis, (room, |component|) of
    every axis whose wall the ray can still reach (room > 0; its distance is room/|component|),
    and the wall-side margin: the smallest |component| along an axis whose wall line p is
    already beyond (there the sign of the component decides between 0 and moving back in)."""
    d = (mpmath.cos(angle), mpmath.sin(angle))
    best = mpmath.inf
    axes = []
    side = mpmath.inf
    for axis, (lo, hi) in enumerate((prm.wall_x, prm.wall_y)):
        comp = d[axis]
        room_plus, room_minus = hi - p[axis], p[axis] - lo
        if room_plus <= 0 or room_minus <= 0:
            side = min(side, abs(comp))
        if comp == 0:
            # parallel to this axis' walls: never reached (the firmware's rounded direction
            # may have a tiny component here, which the error analysis must see)
            axes += [(room, mpmath.mpf(0)) for room in (room_plus, room_minus) if room > 0]
            continue
        room = room_plus if comp > 0 else room_minus
        if room <= 0:
            best = mpmath.mpf(0)
            continue
        best = min(best, room / abs(comp))
        axes.append((room, abs(comp)))
    return best, axes, side


def outside_window(gamma: Any, phi_r: Any, phi_l: Any) -> bool:
    """Rule 2 for a direction gamma (relative to the heading): blocked when it lies outside
    [phi_r, phi_l].  Directly behind (gamma = -pi, the same as +pi) is reachable turning
    either way, so it is blocked only when both sides are masked."""
    eps = mpmath.mpf(10) ** (10 - mpmath.mp.dps)  # the working precision's rounding of +-pi
    if mpmath.pi - abs(gamma) <= eps:
        return phi_r > -mpmath.pi and phi_l < mpmath.pi
    return gamma < phi_r or gamma > phi_l


def turning_circles(p: tuple[Any, Any], psi: Any, r: Any) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """Centres of the right and left turning circles of radius r at p, heading psi (5.7):
    p -+ r n with n = (-sin psi, cos psi) the left normal."""
    n = (-mpmath.sin(psi), mpmath.cos(psi))
    return (p[0] - r * n[0], p[1] - r * n[1]), (p[0] + r * n[0], p[1] + r * n[1])


# ---- the algorithm -------------------------------------------------------------------------------

def evaluate(scene: Scene, prm: VfhParams, dps: int = DEFAULT_DPS) -> VfhRef:
    with mpmath.workdps(dps):
        return _evaluate(scene, prm)


def _evaluate(sc: Scene, prm: VfhParams) -> VfhRef:
    two = mpmath.mpf(2)
    lsb_p, lsb_a, lsb_s = two ** -prm.q_pos, two ** -prm.q_angle, two ** -prm.q_speed
    n = prm.sectors
    R = prm.enlarge
    p = (sc.x * lsb_p, sc.y * lsb_p)
    psi = sc.heading * lsb_a
    v = sc.v * lsb_s

    # The goal, clamped into the wall rectangle (the nearest reachable point).
    g = (min(max(sc.goal[0] * lsb_p, prm.wall_x[0]), prm.wall_x[1]),
         min(max(sc.goal[1] * lsb_p, prm.wall_y[0]), prm.wall_y[1]))
    goal_dist = min(mpmath.hypot(g[0] - p[0], g[1] - p[1]), prm.dist_max)
    beta = wrap(mpmath.atan2(g[1] - p[1], g[0] - p[0]))  # atan2(0, 0) = 0

    centres = [sector_centre(beta, k, n) for k in range(n)]
    gamma = [wrap(c - psi) for c in centres]

    # Obstacles: usable ones (valid, inside the pose rectangle) as displacements from p.
    valid = sc.valid if sc.valid is not None else (1 << len(sc.obstacles)) - 1
    ws: dict[int, tuple[Any, Any]] = {}
    ignored = 0
    for i, (ox, oy) in enumerate(sc.obstacles[:prm.obstacle_max]):
        if not valid >> i & 1:
            continue
        o = (ox * lsb_p, oy * lsb_p)
        if not (prm.pose_x[0] <= o[0] <= prm.pose_x[1] and prm.pose_y[0] <= o[1] <= prm.pose_y[1]):
            ignored |= 1 << i
            continue
        ws[i] = (o[0] - p[0], o[1] - p[1])
    norms = {i: mpmath.hypot(*w) for i, w in ws.items()}
    angles = {i: mpmath.atan2(w[1], w[0]) for i, w in ws.items()}
    inside_margin = {i: norms[i] - R for i in ws}
    # Exact at 20 digits or more: the squares of these binary fractions are representable.
    inside = sum(1 << i for i, w in ws.items() if w[0] ** 2 + w[1] ** 2 < R ** 2)

    # Free distances (walls, then obstacles), capped.
    dist, member, wall, wall_axes, obst_d, wall_side = [], [], [], [], [], []
    for k in range(n):
        t, axes, side = wall_distance(p, centres[k], prm)
        o_k = mpmath.inf
        m_k = mpmath.inf
        for i in ws:
            if inside >> i & 1:
                along = norms[i] * mpmath.cos(angles[i] - centres[k])  # w . c_k
                if along > 0:
                    o_k = mpmath.mpf(0)
                m_k = min(m_k, abs(along))
            else:
                wm = wedge_margin(centres[k], half_width(n), angles[i], norms[i], R)
                if wm <= 0:
                    o_k = min(o_k, norms[i] - R)
                m_k = min(m_k, abs(wm))
        dist.append(min(t, o_k, prm.dist_max))
        member.append(m_k)
        wall.append(t)
        wall_axes.append(axes)
        obst_d.append(o_k)
        wall_side.append(side)

    # Rule 1 (11.2).
    rule1 = [dist[k] + prm.goal_slack - goal_dist for k in range(n)]
    blocked_goal = sum(1 << k for k in range(n) if rule1[k] < 0)

    # Rule 2 (5.7, 2.17): turning circles of radius r = v^2/(mu g) at p -+ r n.
    r = min(v * v * prm.inv_mu_g, prm.turn_radius_max)
    c_right, c_left = turning_circles(p, psi, r)
    phi_r, phi_l = -mpmath.pi, mpmath.pi
    circle_right, circle_left, side_m = {}, {}, {}
    for i, w in ws.items():
        if inside >> i & 1:
            continue
        o = (p[0] + w[0], p[1] + w[1])
        circle_right[i] = (r + R) - mpmath.hypot(o[0] - c_right[0], o[1] - c_right[1])
        circle_left[i] = (r + R) - mpmath.hypot(o[0] - c_left[0], o[1] - c_left[1])
        alpha = wrap(angles[i] - psi)
        side_m[i] = alpha
        if circle_right[i] > 0 and alpha <= 0:
            phi_r = max(phi_r, alpha)
        if circle_left[i] > 0 and alpha >= 0:
            phi_l = min(phi_l, alpha)
    window = []
    for k in range(n):
        m = min(gamma[k] - phi_r, phi_l - gamma[k])
        if phi_r > -mpmath.pi or phi_l < mpmath.pi:
            # gamma near +-pi: which end of the window it is compared with is itself a
            # decision (the wrap); a sign change of m can only happen across it.  Outside,
            # with one end of the window at +-pi, the direction just past -pi is just past
            # +pi too: its margin is at most pi - |gamma| as well.
            behind = mpmath.pi - abs(gamma[k])
            if m >= 0:
                m = min(m, behind)
            elif phi_r <= -mpmath.pi or phi_l >= mpmath.pi:
                m = -min(-m, behind)
        window.append(m)
    blocked_turn = sum(1 << k for k in range(n) if outside_window(gamma[k], phi_r, phi_l))
    blocked = blocked_goal | blocked_turn

    # The widening search (11.2) with the tie rule.
    tie = {k: abs(gamma[k]) - abs(gamma[n - k]) for k in range(1, n // 2)}
    chosen = search(blocked, gamma, n)
    heading = wrap(centres[chosen]) if chosen >= 0 else beta
    free = dist[chosen] if chosen >= 0 else mpmath.mpf(0)
    return VfhRef(dist=dist, blocked=blocked, blocked_goal=blocked_goal, blocked_turn=blocked_turn,
                  inside=inside, ignored=ignored, chosen=chosen, heading=heading, free=free,
                  goal=g, goal_dist=goal_dist, goal_bearing=beta, turn_radius=r,
                  window_right=phi_r, window_left=phi_l, centre=[wrap(c) for c in centres],
                  gamma=gamma, rule1=rule1, member=member,
                  wall=wall, wall_axes=wall_axes, obstacle_dist=obst_d, wall_side=wall_side,
                  inside_margin=inside_margin,
                  circle_right=circle_right, circle_left=circle_left, side=side_m,
                  window=window, tie=tie)


def search(blocked: int, gamma: Sequence[Any], n: int) -> int:
    """Sector 0, then +-1, +-2, ... +-n/2 until a free one; of two free ones the one that needs
    less turning (|gamma|), on a tie +k.  -1 if none is free."""
    # Differences below this are the working precision's rounding of an exact tie (the
    # centres of +k and -k are computed as beta + k 2pi/n and beta + (n - k) 2pi/n).
    eps = mpmath.mpf(10) ** (10 - mpmath.mp.dps)

    def free(k: int) -> bool:
        return not blocked >> k & 1

    if free(0):
        return 0
    for k in range(1, n // 2 + 1):
        ccw, cw = k, n - k
        if free(ccw) and free(cw) and ccw != cw:
            return cw if abs(gamma[cw]) < abs(gamma[ccw]) - eps else ccw
        if free(ccw) or free(cw):
            return ccw if free(ccw) else cw
    return -1


# ---- the comparison with the firmware (tests/test_vfh.py and the fuzzer, fuzz/diff.py) ------------
#
# Error analysis: why the firmware may differ from the exact reference, and by how much.
# Notation: P = Q_POS, A = Q_ANGLE, T = Q_TRIG, S = Q_SPEED; u_X = 2^-X.  The reference uses the
# firmware's integer constants read exactly (quantized=True), so only the arithmetic of vfh.c
# differs.  iq_atan2/iq_sincos_q are correctly rounded to within (0.5 + 2^-20) LSB, iq_mag is
# correctly rounded, iq_div rounds to nearest (IQmathLib.h).
#
#   bearing     beta_29 = iq_atan2 at Q29:  |beta_29 - beta| <= 0.51 * 2^-29.
#   (c, s)      iq_sincos_q(beta_29) at Q_T:  |c - cos beta| <= 0.51 u_T + 0.51 * 2^-29.
#   table       each component of cos/sin(j * 9 deg) rounded to Q_T:  <= 0.5 u_T.
#   rotation    d_x = round(c X - s Y):  |d_x - cos(beta + j 9deg)|
#                 <= |dc|(|X| + |Y|) + (|c| + |s|) 0.5 u_T + 0.5 u_T
#                 <= sqrt2 (0.51 u_T + 0.51 * 2^-29) + sqrt2 * 0.5 u_T + 0.5 u_T
#                 <= 1.93 u_T + 1.45 * 2^-30,          so per component
#               EPS_DIR = 2 u_T + 1.5 * 2^-30  (3.3e-9 at T = 30).
#   walls       t = room / |d|, computed room * 2^T / |d_C| and rounded:  with |d_C - d| <=
#               EPS_DIR, t_C lies in [room/(|d| + EPS_DIR), room/(|d| - EPS_DIR)] +- 0.5 u_P, then
#               capped (dist_interval).
#   obstacles   |w| - R with w exact and R the same integer: +- 0.5 u_P (iq_mag's rounding).
#   distances   the minimum of the above and the cap: in [min of the lows, min of the highs].
#   wedges      the firmware tests the disc against edges that point within ~1.42 EPS_DIR rad
#               of the exact ones and have length 1 +- 1.42 EPS_DIR: the decision is exact
#               unless the disc is within 1.42 EPS_DIR (|w| + R) of the wedge; |w| <= VFH_DIST_MAX.
#               The sign of w . c_k (robot inside a disc) likewise: |w| * sqrt2 EPS_DIR.
#   inside      |w|^2 < R^2 in integers on both sides: exact.
#   rule 1      dist_C + slack < goal_C, goal_C = |g - p| +- 0.5 u_P: decided from the intervals.
#   radius      v^2 rounded to Q_S (0.5 u_S), times 1/(mu g) = 0.204 s^2/m, rounded to Q_P:
#               |r_C - r| <= 0.11 u_S + 0.5 u_P.
#   circles     |dm| <= 2 |dr| + 2 (0.5 u_P + 0.72 |w| u_T) <= 0.22 u_S + 2 u_P + 1.44 VFH_DIST_MAX u_T.
#   angles      int64 angle arithmetic at Q56: gamma and alpha within 0.51 * 2^-29 + 2^-54 of
#               the truth; window test gamma vs alpha: 1.03 * 2^-29; side test likewise.
#   tie         |gamma_+k| vs |gamma_-k| share beta's error: <= 2 * 0.51 * 2^-29.
#   outputs     bearing and heading rounded to Q_A, +pi reported as -pi: u_A/2 + 0.52 * 2^-29,
#               plus u_A/2 in that fold (compared modulo 2 pi); window limits u_A/2 + 0.52 * 2^-29.
#
# Every bound gets 10 % on top.  A decision whose reference margin lies within its bound may go
# either way (the documented epsilon of the decision boundary); everything else must agree
# exactly, and every distance must lie in its interval.

# 0, +1, -1, +2, -2, ... +10: the order in which the search visits the sectors (20 sectors).
SEARCH_ORDER = [0] + [j for k in range(1, 20 // 2 + 1) for j in dict.fromkeys((k, 20 - k))]


@dataclasses.dataclass
class CResult:
    """vfh_result_t as plain Python integers."""

    dist: list[int]
    blocked: int
    blocked_goal: int
    blocked_turn: int
    inside: int
    ignored: int
    chosen: int
    heading: int
    free: int
    goal: tuple[int, int]
    goal_dist: int
    goal_bearing: int
    turn_radius: int
    window_right: int
    window_left: int


@dataclasses.dataclass(frozen=True)
class Tol:
    """The epsilons of the error analysis above (metres or radians)."""

    u_p: Any
    eps_dir: Any
    member: Any
    circle: Any
    radius: Any
    angle: Any  # window and side decisions
    tie: Any
    heading: Any  # the bearing and heading outputs
    window: Any  # the window outputs

    @classmethod
    def of(cls, prm: VfhParams) -> "Tol":
        with mpmath.workdps(DEFAULT_DPS):
            two = mpmath.mpf(2)
            u_p, u_a, u_s, u_t = two ** -prm.q_pos, two ** -prm.q_angle, two ** -prm.q_speed, two ** -prm.q_trig
            k = mpmath.mpf("1.1")
            eps_dir = (2 * u_t + mpmath.mpf("1.5") * two ** -30) * k
            dmax = prm.dist_max
            return cls(u_p=u_p, eps_dir=eps_dir,
                       member=mpmath.mpf("1.42") * eps_dir * (dmax + prm.enlarge) * k + u_p / 1000,
                       circle=(mpmath.mpf("0.22") * u_s + 2 * u_p + mpmath.mpf("1.44") * dmax * u_t) * k,
                       radius=(mpmath.mpf("0.11") * u_s + u_p / 2) * k,
                       angle=mpmath.mpf("1.03") * two ** -29 * k,
                       tie=mpmath.mpf("1.03") * two ** -29 * k,
                       heading=(u_a + mpmath.mpf("0.52") * two ** -29) * k,
                       window=(u_a / 2 + mpmath.mpf("0.52") * two ** -29) * k)


def dist_interval(r: VfhRef, k: int, tol: Tol, cap: Any) -> tuple[Any, Any]:
    """Where the firmware's distance of sector k must lie (in metres)."""
    half = tol.u_p / 2
    eps = tol.eps_dir
    if r.wall[k] == 0:  # moving towards a wall line the robot is beyond: exactly 0
        lo_w = hi_w = mpmath.mpf(0)
    else:
        lo_w = hi_w = mpmath.inf
        for room, comp in r.wall_axes[k]:
            lo_w = min(lo_w, room / (comp + eps) - half)
            hi_w = min(hi_w, room / (comp - eps) + half if comp > eps else mpmath.inf)
    o = r.obstacle_dist[k]
    return min(lo_w, o - half, cap), min(hi_w, o + half, cap)


def rule2_ambiguous(r: VfhRef, tol: Tol) -> bool:
    """An obstacle near a circle's boundary, or meeting a circle near the side boundary."""
    for i in r.circle_right:
        if abs(r.circle_right[i]) <= tol.circle or abs(r.circle_left[i]) <= tol.circle:
            return True
        hits = r.circle_right[i] > 0 or r.circle_left[i] > 0
        a = abs(r.side[i])
        if hits and (a <= tol.angle or mpmath.pi - a <= tol.angle):
            return True
    return False


def search_options(blocked: int, r: VfhRef, tol: Tol, n: int = 20) -> set[int]:
    """The sectors the documented search may return on this blocked mask, with the tie decided
    by the reference's turning angles unless they are within tolerance of a tie."""
    def free(k: int) -> bool:
        return not blocked >> k & 1

    if free(0):
        return {0}
    for k in range(1, n // 2 + 1):
        ccw, cw = k, n - k
        if ccw != cw and free(ccw) and free(cw):
            t = r.tie[k]
            return {ccw, cw} if abs(t) <= tol.tie else ({ccw} if t < 0 else {cw})
        if free(ccw) or free(cw):
            return {ccw if free(ccw) else cw}
    return {-1}


def angle_close(a: Any, b: Any, tol: Any) -> bool:
    return abs(wrap(a - b)) <= tol


def compare(prm: VfhParams, c: CResult, r: VfhRef, tol: Tol) -> list[str]:
    """Disagreements between the firmware's result c and the reference r beyond the derived
    tolerances (empty: they agree)."""
    with mpmath.workdps(DEFAULT_DPS):
        return _compare(prm, c, r, tol)


def _compare(prm: VfhParams, c: CResult, r: VfhRef, tol: Tol) -> list[str]:
    n = prm.sectors
    up, ua = mpmath.mpf(2) ** -prm.q_pos, mpmath.mpf(2) ** -prm.q_angle
    cap = prm.dist_max
    bad = []
    if c.inside != r.inside or c.ignored != r.ignored:
        bad.append(f"obstacle masks: inside {c.inside:#x}/{r.inside:#x} ignored {c.ignored:#x}/{r.ignored:#x}")
    if (c.goal[0] * up, c.goal[1] * up) != tuple(r.goal):
        bad.append("goal clamp")
    if abs(c.goal_dist * up - r.goal_dist) > up / 2 * mpmath.mpf("1.01"):
        bad.append("goal distance")
    if not angle_close(c.goal_bearing * ua, r.goal_bearing, tol.heading):
        bad.append("goal bearing")
    if abs(c.turn_radius * up - r.turn_radius) > tol.radius:
        bad.append("turn radius")
    r2_amb = rule2_ambiguous(r, tol)
    if not r2_amb and not (abs(c.window_right * ua - r.window_right) <= tol.window
                           and abs(c.window_left * ua - r.window_left) <= tol.window):
        bad.append("turning window")
    ambiguous = 0
    for k in range(n):
        member_amb = r.member[k] <= tol.member or r.wall_side[k] <= tol.eps_dir
        lo, hi = dist_interval(r, k, tol, cap)
        if not member_amb and not lo <= c.dist[k] * up <= hi:
            bad.append(f"sector {k}: distance {float(c.dist[k] * up):.9f} not in "
                       f"[{float(lo):.9f}, {float(hi):.9f}]")
        g_lo, g_hi = r.goal_dist - up / 2, r.goal_dist + up / 2
        slack = prm.goal_slack
        sure_free, sure_blocked = lo + slack >= g_hi, hi + slack < g_lo
        amb1 = member_amb or not (sure_free or sure_blocked)
        amb2 = r2_amb or abs(r.window[k]) <= tol.angle
        if not amb1 and (c.blocked_goal >> k & 1) != (r.blocked_goal >> k & 1):
            bad.append(f"sector {k}: rule 1 {c.blocked_goal >> k & 1} vs {r.blocked_goal >> k & 1}")
        if not amb2 and (c.blocked_turn >> k & 1) != (r.blocked_turn >> k & 1):
            bad.append(f"sector {k}: rule 2 {c.blocked_turn >> k & 1} vs {r.blocked_turn >> k & 1}")
        if amb1 or amb2:
            ambiguous |= 1 << k
    options = search_options(c.blocked, r, tol, n)
    if c.chosen not in options:
        bad.append(f"chosen {c.chosen}, the search on the firmware's mask gives {sorted(options)}")
    # Where every sector the search visits (up to the later of the two choices) is decided
    # beyond doubt, the two masks agree there, and so must the choices.
    last = max(SEARCH_ORDER.index(c.chosen) if c.chosen >= 0 else n - 1,
               SEARCH_ORDER.index(r.chosen) if r.chosen >= 0 else n - 1)
    visited_clear = not any(ambiguous >> k & 1 for k in SEARCH_ORDER[:last + 1])
    if visited_clear and len(options) == 1 and c.chosen != r.chosen:
        bad.append(f"chosen {c.chosen} vs reference {r.chosen}")
    want = r.centre[c.chosen] if c.chosen >= 0 else r.goal_bearing
    if not angle_close(c.heading * ua, want, tol.heading):
        bad.append(f"heading {float(c.heading * ua):.9f} vs {float(want):.9f}")
    return bad
