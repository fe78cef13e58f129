"""The EKF (ch. 10): firmware/src/ekf.c, cov.c, matrix_gen.c against reference/ekf.py.

Each comparison is one step from the same state (the firmware's integers taken as exact
inputs of the reference), so the difference is the rounding of that step alone.  The bounds
are derived from the formats (p = Q_POS, a = Q_ANGLE, c = Q_COV, g = Q_GAIN, t = Q_TRIG bits):

prediction (10.8):   x, y: one rounding of -dx s + dy c (0.5 LSB_p) plus the error of s, c
                     (0.5 + 2^-20 LSB_t each) times |dx| + |dy| <= 4.2 mm: 0.5 + 2^-14 LSB_p.
                     theta: exact (angle_add) except at a wrap, where the integer turn
                     2 K_ANGLE_HALF differs from 2 pi by at most 1 LSB_a.
Jacobian (10.11):    0.5 LSB_t + (|dx| + |dy|) (0.5 + 2^-20) LSB_t / 1 m < 0.503 LSB_t.
A P Aᵀ (4.8):        xx, xy, yy: two roundings (T = A P, then T Aᵀ) and the first one scaled by
                     |a|: 0.5 + 0.5 (1 + |a|) LSB_c; xt, yt: 0.5; tt: exact.  a is the deferred
                     sum of the Jacobian entries (ekf.h), |a| <= K_JACOBIAN_SUM_LIMIT + 0.0045.
                     A prediction that does not propagate P leaves it exactly as it was.
noise (10.12-10.15): 0.5 LSB_c (final rounding) + c_* Delta s-error (0.5 LSB_p * 2e-5 m) +
                     trig error * v (< 1e-6 LSB_c).
correction (4.9-4.11): K: 0.5 LSB_g; step_j = K_j nu: 0.5 LSB_j + |nu| 0.5 LSB_g in j's unit;
                     P_jk - K_j P_ik: 0.5 LSB_c + |P_ik| 0.5 LSB_g in LSB_c.
The gate decision nu^2 > g^2 S is exact in the firmware up to the rounding of nu^2 to Q_COV
(0.5 LSB_c), so cases within 1 LSB_c of the boundary are not compared.
"""
from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from iqp.compare import Err, cov_unit, err, exact, over
from reference import angles as ref_angles
from reference import ekf as ref_ekf
from reference.backend import MP
from reference.odometry import Increment

B = MP(50)
COV_FIELDS = ("xx", "xy", "xt", "yy", "yt", "tt")
IDX = {"xx": (0, 0), "xy": (0, 1), "xt": (0, 2), "yy": (1, 1), "yt": (1, 2), "tt": (2, 2)}


class Fmt:
    def __init__(self, fw):
        self.p, self.a, self.c = fw.bits("POS"), fw.bits("ANGLE"), fw.bits("COV")
        self.g, self.t = fw.bits("GAIN"), fw.bits("TRIG")

    def real(self, v: int, bits: int):
        return mpmath.mpf(v) / mpmath.mpf(2) ** bits


def c_state(fw, x, y, th, cov: dict[str, int], pl=0, pr=0, sums=(0, 0)):
    f = fw.ffi.new("ekf_t *")
    f.x.x_m, f.x.y_m, f.x.theta = x, y, th
    for k, v in cov.items():
        setattr(f.p, k, v)
    f.noise_pulses_l, f.noise_pulses_r = pl, pr
    f.a13_sum, f.a23_sum = sums
    return f


def ref_state(fw, f) -> ref_ekf.State:
    F = Fmt(fw)
    P = np.zeros((1, 3, 3), dtype=object)
    for k, (i, j) in IDX.items():
        P[0, i, j] = P[0, j, i] = F.real(getattr(f.p, k), F.c)
    return ref_ekf.State(B.arr([F.real(f.x.x_m, F.p)]), B.arr([F.real(f.x.y_m, F.p)]),
                    B.arr([F.real(f.x.theta, F.a)]), P,
                    np.array([f.noise_pulses_l]), np.array([f.noise_pulses_r]),
                    np.array([f.gv_gated_run]), B.arr([F.real(f.a13_sum, F.t)]), B.arr([F.real(f.a23_sum, F.t)]),
                    np.array([f.th_gated_run]), np.array([f.pos_gated_run]))


# --- strategies -----------------------------------------------------------------------------

def jacobian_sum_st(fw):
    """A deferred Jacobian sum within its limit (the invariant EKF_OK), often near the limit,
    where this tick's entry makes the prediction propagate P."""
    lim = fw.k("jacobian_sum_limit")
    return st.one_of(st.integers(-lim, lim), st.integers(lim - 3000, lim), st.integers(-lim, -lim + 3000))


def pose_st(fw):
    (xl, xh), (yl, yh) = fw.range("pose_x"), fw.range("pose_y")
    turn = 2 * fw.k("angle_half")
    return st.tuples(st.integers(xl, xh), st.integers(yl, yh), st.integers(0, turn - 1))


def cov_st(fw, psd: bool = True):
    """A covariance within COV_OK: L Lᵀ scaled into [0, P_MAX] (positive semi-definite), or
    an arbitrary box-bounded one."""
    pmax = fw.k("p_max")
    if not psd:
        return st.fixed_dictionaries({k: (st.integers(0, pmax) if k in ("xx", "yy", "tt")
                                          else st.integers(-pmax, pmax)) for k in COV_FIELDS})

    def build(vals):
        L = np.array([[vals[0], 0, 0], [vals[1], vals[2], 0], [vals[3], vals[4], vals[5]]], float)
        P = L @ L.T
        scale = vals[6] * pmax / max(P.max(), 1e-300)
        return {k: int(P[i, j] * scale) for k, (i, j) in IDX.items()}
    return st.tuples(*[st.floats(-1, 1) for _ in range(6)], st.floats(1e-6, 1)).map(build)


def odo_st():
    return st.tuples(st.integers(-256, 256), st.integers(-256, 256))


# --- prediction ---------------------------------------------------------------------------

def sincos(fw, th):
    s, c = fw.ffi.new("int32_t *"), fw.ffi.new("int32_t *")
    fw.lib.angle_sincos(th, s, c)
    return s[0], c[0]


def increment_of(fw, d) -> Increment:
    F = Fmt(fw)
    r = lambda v, b: B.arr([F.real(v, b)])  # noqa: E731
    return Increment(r(d.dl_m, F.p), r(d.dr_m, F.p), r(d.dx_m, F.p), r(d.dy_m, F.p),
                     r(d.dtheta, F.a), r(d.ds_m, F.p))


def predict_state_errors(fw, pq, x: int, y: int, th: int, dn: tuple[int, int]) -> list[Err]:
    """ekf_predict_state and ekf_jacobian (10.8, 10.11) from pose (x, y, th) with the
    odometry step of pulses dn, against the reference."""
    F = Fmt(fw)
    d = fw.ffi.new("odo_delta_t *")
    fw.lib.odo_step(dn[0], dn[1], d)
    s, c = sincos(fw, th)
    pose = fw.ffi.new("pose_t *", {"x_m": x, "y_m": y, "theta": th})
    mx, my = fw.ffi.new("int32_t *"), fw.ffi.new("int32_t *")
    a13, a23 = fw.ffi.new("int32_t *"), fw.ffi.new("int32_t *")
    fw.lib.ekf_jacobian(d, s, c, a13, a23)
    fw.lib.ekf_predict_state(pose, d, s, c, mx, my)
    st0 = ref_state(fw, c_state(fw, x, y, th, {k: 0 for k in COV_FIELDS}))
    inc = increment_of(fw, d)
    ref, info = ref_ekf.predict(st0, inc, np.array([dn[0]]), np.array([dn[1]]), np.array([False]), pq, B)
    lsb_p = mpmath.mpf(2) ** -F.p
    bound_xy = mpmath.mpf("0.5") + mpmath.mpf(2) ** -14
    dth = ref_angles.diff(B.arr([F.real(pose.theta, F.a)]), ref.th, B)[0] * mpmath.mpf(2) ** F.a
    lsb_t = mpmath.mpf(2) ** -F.t
    return [err("x", pose.x_m - ref.x[0] / lsb_p, bound_xy, F.p, "m", "0.5 + 2^-14"),
            err("y", pose.y_m - ref.y[0] / lsb_p, bound_xy, F.p, "m", "0.5 + 2^-14"),
            err("theta", dth, 1, F.a, "rad", "1 (integer turn at a wrap; else exact)"),
            err("a13", a13[0] - info.a13[0] / lsb_t, mpmath.mpf("0.503"), F.t, "m/rad", "0.503"),
            err("a23", a23[0] - info.a23[0] / lsb_t, mpmath.mpf("0.503"), F.t, "m/rad", "0.503")]


@settings(derandomize=True, max_examples=300, deadline=None)
@given(data=st.data())
def test_predict_state_and_jacobian(fw, pq, data):
    x, y, th = data.draw(pose_st(fw))
    dn = data.draw(odo_st())
    bad = over(predict_state_errors(fw, pq, x, y, th, dn))
    assert not bad, bad


def test_straight_drive_moves_along_heading(fw):
    """A straight drive at heading theta moves the pose along (cos theta, sin theta)."""
    F = Fmt(fw)
    for deg in (0, 30, 90, 135, 180, 250, 359):
        th = fw.lib.angle_from_decideg(deg * 10)
        d = fw.ffi.new("odo_delta_t *")
        fw.lib.odo_step(200, 200, d)
        s, c = sincos(fw, th)
        p = fw.ffi.new("pose_t *", {"x_m": 1 << F.p, "y_m": 1 << F.p, "theta": th})
        mx, my = fw.ffi.new("int32_t *"), fw.ffi.new("int32_t *")
        fw.lib.ekf_predict_state(p, d, s, c, mx, my)
        step = math.hypot(mx[0], my[0])
        assert step > 0.9 * d.dy_m
        ang = math.degrees(math.atan2(my[0], mx[0])) % 360
        assert min(abs(ang - deg), 360 - abs(ang - deg)) < 0.2, (deg, ang)


def cov_propagate_errors(fw, cov: dict[str, int], a13: int, a23: int) -> list[Err]:
    """cov_propagate (A P Aᵀ of 4.8 with 10.11) against the exact product."""
    F = Fmt(fw)
    p = fw.ffi.new("cov_t *", cov)
    fw.lib.cov_propagate(p, a13, a23)
    P = np.zeros((3, 3), dtype=object)
    for k, (i, j) in IDX.items():
        P[i, j] = P[j, i] = F.real(cov[k], F.c)
    A = np.array([[1, 0, F.real(a13, F.t)], [0, 1, F.real(a23, F.t)], [0, 0, 1]], dtype=object)
    R = A @ P @ A.T
    amax = max(abs(F.real(a13, F.t)), abs(F.real(a23, F.t)))
    bound = {"xx": 0.5 + 0.5 * (1 + amax), "xy": 0.5 + 0.5 * (1 + amax), "yy": 0.5 + 0.5 * (1 + amax),
             "xt": 0.5, "yt": 0.5, "tt": 0}
    formula = {"xx": "0.5 + 0.5 (1 + |a|)", "xy": "0.5 + 0.5 (1 + |a|)", "yy": "0.5 + 0.5 (1 + |a|)",
               "xt": "0.5", "yt": "0.5", "tt": "exact"}
    return [err("P." + k, getattr(p, k) - R[i, j] * mpmath.mpf(2) ** F.c, bound[k], F.c, cov_unit(k),
                formula[k]) for k, (i, j) in IDX.items()]


@settings(derandomize=True, max_examples=300, deadline=None)
@given(data=st.data(), psd=st.booleans())
def test_cov_propagate(fw, pq, data, psd):
    cov = data.draw(cov_st(fw, psd))
    jl, jh = fw.range("jacobian_sum")  # the deferred sums cov_propagate is called with (ekf.h)
    a13, a23 = data.draw(st.integers(jl, jh)), data.draw(st.integers(jl, jh))
    bad = over(cov_propagate_errors(fw, cov, a13, a23))
    assert not bad, bad


def process_noise_errors(fw, pq, ds: int, th: int) -> list[Err]:
    """ekf_process_noise (10.12-10.15) for the distance ds (Q_POS, taken as exact) at heading
    th, against the reference: 0.5 LSB_c (the final rounding) + the roundings of v_* to
    Q(COV+20) (2^-20 LSB_c each) and of sin/cos (and c^2, s^2, s c) to Q_TRIG times the term
    (< 2^8 LSB_c * 3 * 2^-30 over NOISE_DS): < 1e-6 LSB_c; the Delta s term is 0 here (ds is
    the same integer on both sides)."""
    F = Fmt(fw)
    s, c = sincos(fw, th)
    q = fw.ffi.new("ekf_noise_t *")
    fw.lib.ekf_process_noise(ds, s, c, q)
    want = ref_ekf.process_noise(B.arr([F.real(ds, F.p)]), B.arr([F.real(th, F.a)]), pq, B)
    bound = mpmath.mpf("0.5") + mpmath.mpf("1e-6")
    return [err(n, qi - w[0] * mpmath.mpf(2) ** F.c, bound, F.c, u, "0.5 + 1e-6")
            for n, qi, w, u in zip(("Q.xx", "Q.yy", "Q.tt", "Q.xy"), (q.xx, q.yy, q.tt, q.xy), want,
                                   ("m^2", "m^2", "rad^2", "m^2"))]


@settings(derandomize=True, max_examples=300, deadline=None)
@given(data=st.data())
def test_process_noise(fw, pq, data):
    ds = data.draw(st.integers(*fw.range("noise_ds")))
    th = data.draw(st.integers(0, 2 * fw.k("angle_half") - 1))
    bad = over(process_noise_errors(fw, pq, ds, th))
    assert not bad, bad


def _q_matrix(pq, thesis: bool, ds, th) -> np.ndarray:
    """The reference's Q of the tested configuration with Q_MODEL=thesis or rotated, as a
    2 x 2 position matrix."""
    import dataclasses

    from reference.params import from_cfg

    p = from_cfg(dataclasses.replace(pq.cfg, q_thesis=thesis), quantized=pq.quantized)
    qx, qy, _, qxy = (v[0] for v in ref_ekf.process_noise(B.arr([ds]), B.arr([th]), p, B))
    return np.array([[qx, qxy], [qxy, qy]], dtype=object)


@pytest.mark.parametrize("deg", [0, 17, 45, 90, 133, 180, 251, 270, 315])
def test_rotated_process_noise_is_the_robot_frame_variance_rotated(pq, deg):
    """The default Q (ekf.h): the robot frame's diag(c_fwd, c_lat) Delta s along the forward
    axis u = (cos, sin) and the left axis n = (-sin, cos) of (10.8), i.e. M Q_robot M^T with
    M = (u n): its eigenvalues are c_fwd Delta s (eigenvector u) and c_lat Delta s (n) at every
    heading, and its trace does not depend on the heading (exact arithmetic, 50 digits)."""
    ds, th = mpmath.mpf("0.137"), mpmath.radians(deg)
    Q = _q_matrix(pq, False, ds, th)
    u = np.array([mpmath.cos(th), mpmath.sin(th)], dtype=object)
    n = np.array([-mpmath.sin(th), mpmath.cos(th)], dtype=object)
    tol = mpmath.mpf(10) ** -40
    for vec, c in ((u, pq.v("c_fwd")), (n, pq.v("c_lat"))):
        assert all(abs(a - c * ds * b) < tol for a, b in zip(Q.dot(vec), vec))
    assert abs(Q[0, 0] + Q[1, 1] - (pq.v("c_fwd") + pq.v("c_lat")) * ds) < tol


@pytest.mark.parametrize("deg", [0, 90, 180, 270])
def test_both_models_agree_at_the_axis_parallel_headings(pq, deg):
    """At the headings of the thesis's square drives (9.1, 10.8), (10.13)/(10.14) as written
    equal the rotated model with c_fwd = c_x, c_lat = c_y: the reason the thesis's fitted
    constants keep their meaning (docs/decisions.md).  Between them they differ: at 45 deg the
    literal formula has no covariance and a trace sqrt(2) times the rotated one."""
    ds, th = mpmath.mpf("0.2"), mpmath.radians(deg)
    tol = mpmath.mpf(10) ** -40
    rot, lit = _q_matrix(pq, False, ds, th), _q_matrix(pq, True, ds, th)
    assert all(abs(a - b) < tol for a, b in zip(rot.ravel(), lit.ravel()))
    rot45, lit45 = _q_matrix(pq, False, ds, mpmath.pi / 4), _q_matrix(pq, True, ds, mpmath.pi / 4)
    assert lit45[0, 1] == 0 and abs(rot45[0, 1] - (pq.v("c_fwd") - pq.v("c_lat")) * ds / 2) < tol
    assert abs((lit45[0, 0] + lit45[1, 1]) / (rot45[0, 0] + rot45[1, 1]) - mpmath.sqrt(2)) < tol


@settings(derandomize=True, max_examples=300, deadline=None)
@given(data=st.data())
def test_firmware_process_noise_is_positive_semidefinite(fw, data):
    """The firmware's Q at any heading and distance: Q_xx Q_yy >= Q_xy^2 in integers, so adding
    it cannot make P indefinite (the rotated model: Q_xx Q_yy - Q_xy^2 = c_fwd c_lat Delta s^2
    before rounding; the literal one has Q_xy = 0)."""
    ds = data.draw(st.integers(*fw.range("noise_ds")))
    th = data.draw(st.integers(0, 2 * fw.k("angle_half") - 1))
    s, c = sincos(fw, th)
    q = fw.ffi.new("ekf_noise_t *")
    fw.lib.ekf_process_noise(ds, s, c, q)
    assert q.xx >= 0 and q.yy >= 0 and q.tt >= 0
    assert q.xx * q.yy >= q.xy * q.xy


def predict_full_errors(fw, pq, x: int, y: int, th: int, cov: dict[str, int], pl: int, pr: int,
                        dn: tuple[int, int], coll: bool, sums: tuple[int, int] = (0, 0)) -> list[Err]:
    """ekf_predict: state, the deferred Jacobian and A P Aᵀ, the pulse accumulator and the
    flush of 10.5, the collision branch of 10.19, and the saturation into COV_OK, against the
    reference."""
    F = Fmt(fw)
    f = c_state(fw, x, y, th, cov, pl, pr, sums)
    st0 = ref_state(fw, f)
    d = fw.ffi.new("odo_delta_t *")
    fw.lib.odo_step(dn[0], dn[1], d)
    motion = fw.ffi.new("pose_t *")
    fw.lib.ekf_predict(f, d, 1 if coll else 0, motion)
    ref, info = ref_ekf.predict(st0, increment_of(fw, d), np.array([dn[0]]), np.array([dn[1]]),
                           np.array([coll]), pq, B)
    out = [exact("pulses", (f.noise_pulses_l, f.noise_pulses_r) == (int(ref.pulses_l[0]), int(ref.pulses_r[0])))]
    # whether P is propagated: the firmware decides on its rounded sums, within 0.503 LSB_t of
    # the reference's; not compared within 1 LSB_t of the limit
    lim = pq.v("jacobian_sum_limit")
    if abs(info.sum_margin[0]) > mpmath.mpf(2) ** -F.t:
        out.append(exact("propagated", bool(f.stats.propagations) == bool(info.settled[0])))
    elif bool(f.stats.propagations) != bool(info.settled[0]):
        return out  # the two took different sides of the limit: nothing else is comparable
    for name, got, want in (("a13_sum", f.a13_sum, ref.a13_sum[0]), ("a23_sum", f.a23_sum, ref.a23_sum[0])):
        out.append(err(name, got - want * mpmath.mpf(2) ** F.t, 0.503, F.t, "m/rad", "0.503 (this tick's entry)"))
    out.append(exact("sums within the limit", max(abs(f.a13_sum), abs(f.a23_sum)) <= fw.k("jacobian_sum_limit")))
    a = max(abs(info.a13_sum[0]), abs(info.a23_sum[0]))
    assert a <= lim + mpmath.mpf("0.0046")
    for k, (i, j) in IDX.items():
        # A P Aᵀ (0.5 + 0.5 (1 + |a|)) + noise (0.5 + 1e-6) + the Jacobian's error (0.503
        # LSB_t) times |P_i3| (<= P_MAX) twice; P untouched where not propagated
        bound = (0.5 + 0.5 * (1 + a) + 0.5 + 1e-6 + 2 * 0.503 * 2.0 ** (F.c - F.t) * 4 * (1 + a)
                 if info.settled[0] else 0)
        out.append(err("P." + k, getattr(f.p, k) - ref.P[0, i, j] * mpmath.mpf(2) ** F.c, bound, F.c,
                       cov_unit(k), "0.5 + 0.5 (1 + |a|) + 0.5 + 1e-6 + 2 * 0.503 * 2^(c-t) * 4 (1 + |a|), or 0"))
    out.append(exact("pose in POSE_X", fw.lib.POSE_X_MIN <= f.x.x_m <= fw.lib.POSE_X_MAX))
    return out


@settings(derandomize=True, max_examples=200, deadline=None)
@given(data=st.data())
def test_predict_full_step_with_noise_flush(fw, pq, data):
    """ekf_predict: state, A P Aᵀ, the pulse accumulator and the flush of 10.5, the collision
    branch of 10.19, and the saturation into COV_OK."""
    x, y, th = data.draw(pose_st(fw))
    cov = data.draw(cov_st(fw))
    flush = fw.k("noise_flush_pulses")
    pl = data.draw(st.integers(0, flush - 1))
    pr = data.draw(st.integers(0, flush - 1 - pl))
    dn = data.draw(odo_st())
    coll = data.draw(st.booleans())
    sums = (data.draw(jacobian_sum_st(fw)), data.draw(jacobian_sum_st(fw)))
    bad = over(predict_full_errors(fw, pq, x, y, th, cov, pl, pr, dn, coll, sums))
    assert not bad, bad


def test_prediction_of_P_is_deferred_exactly(fw, pq):
    """ekf.h: P is propagated with the summed Jacobian only at a flush, a collision, the sum
    limit or before a correction; between, it stays as it was, and the propagation once with
    the sums gives P to within the rounding of one propagation of the ticks one by one
    (product of the A of 10.11 = A with the summed entries).  Drives a curve at P far above
    its rounding, then compares with ekf_flush_cov against the reference's A-by-A product."""
    F = Fmt(fw)
    cov = {"xx": 1 << (F.c - 8), "xy": 1 << (F.c - 12), "xt": -(1 << (F.c - 11)), "yy": 1 << (F.c - 9),
           "yt": 1 << (F.c - 10), "tt": 1 << (F.c - 6)}
    f = c_state(fw, 1 << F.p, 1 << F.p, fw.k("angle_half") // 4, cov)
    st0 = ref_state(fw, f)
    P0 = dict(cov)
    d = fw.ffi.new("odo_delta_t *")
    m = fw.ffi.new("pose_t *")
    A_prod = mpmath.eye(3)
    th = st0.th[0]
    for _ in range(20):  # a left curve, 20 ticks, below the noise flush and the sum limit
        fw.lib.odo_step(60, 90, d)
        inc = increment_of(fw, d)
        a13, a23 = ref_ekf.jacobian(B.arr([th]), inc, B)
        A_prod = mpmath.matrix([[1, 0, a13[0]], [0, 1, a23[0]], [0, 0, 1]]) * A_prod
        th = th + inc.dtheta[0]
        fw.lib.ekf_predict(f, d, 0, m)
        assert {k: getattr(f.p, k) for k in COV_FIELDS} == P0  # untouched in between
    assert f.stats.propagations == 0 and f.stats.noise_flushes == 0
    # the product is A with the summed entries, exactly
    assert A_prod[0, 1] == 0 and A_prod[1, 0] == 0 and A_prod[2, 0] == 0 and A_prod[2, 1] == 0
    pl, pr = f.noise_pulses_l, f.noise_pulses_r
    fw.lib.ekf_flush_cov(f)
    assert f.stats.propagations == 1 and (f.a13_sum, f.a23_sum, f.noise_pulses_l, f.noise_pulses_r) == (0, 0, 0, 0)
    Pm = mpmath.matrix(3, 3)
    for k, (i, j) in IDX.items():
        Pm[i, j] = Pm[j, i] = F.real(cov[k], F.c)
    want = A_prod * Pm * A_prod.T
    q = _noise(fw, pl, pr, f.x.theta)
    a = max(abs(A_prod[0, 2]), abs(A_prod[1, 2]))
    for k, (i, j) in IDX.items():
        noise = q["xx yy tt xy".split().index(k)] if k in ("xx", "yy", "tt", "xy") else 0
        got = getattr(f.p, k) - noise
        # one propagation (0.5 + 0.5 (1 + |a|)) and the sums' rounding: 20 entries of 0.503
        # LSB_t each, times |P_i3| twice
        bound = 0.5 + 0.5 * (1 + a) + 2 * 20 * 0.503 * 2.0 ** (F.c - F.t) * 2 * float(max(abs(Pm[0, 2]), abs(Pm[1, 2]), Pm[2, 2]) + 1)
        assert abs(got - want[i, j] * mpmath.mpf(2) ** F.c) <= bound, (k, got, want[i, j] * 2 ** F.c, bound)


def test_noise_accumulates_until_representable(fw, pq):
    """10.5: per-tick process noise is below one LSB of Q_COV; it is added only once the
    accumulated pulses reach K_NOISE_FLUSH_PULSES, and then at >= 16 LSB."""
    F = Fmt(fw)
    cov = {k: 0 for k in COV_FIELDS}
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, cov)
    d = fw.ffi.new("odo_delta_t *")
    m = fw.ffi.new("pose_t *")
    ticks = 0
    while f.stats.noise_flushes == 0:
        fw.lib.odo_step(100, 100, d)
        fw.lib.ekf_predict(f, d, 0, m)
        ticks += 1
        assert ticks < 1000
    assert ticks == math.ceil(fw.k("noise_flush_pulses") / 200)
    # heading 0: Q_xx = c_fwd Delta s >= 16 LSB (both models: forward is the field's x)
    assert f.p.xx >= fw.k("noise_flush_lsb") - 1
    one_tick = pq.v("c_fwd") * 200 * pq.m_per_pulse_l * mpmath.mpf(2) ** F.c
    assert one_tick < 1, "the per-tick term is representable: the accumulation is pointless"


def test_collision_branch_saturates_at_p_max(fw):
    F = Fmt(fw)
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": 1000, "xy": 10, "xt": 0, "yy": 1000, "yt": 0, "tt": 1000})
    d = fw.ffi.new("odo_delta_t *")
    fw.lib.odo_step(0, 0, d)
    m = fw.ffi.new("pose_t *")
    fw.lib.ekf_predict(f, d, 1, m)
    pmax = fw.k("p_max")
    assert (f.p.xx, f.p.yy, f.p.tt) == (pmax, pmax, pmax)
    assert f.stats.collisions == 1 and f.stats.clipped_cov >= 3


# --- correction ----------------------------------------------------------------------------

def meas_st(fw, axis):
    if axis == 0:
        return st.integers(*fw.range("meas_x"))
    if axis == 1:
        return st.integers(*fw.range("meas_y"))
    return st.integers(0, 2 * fw.k("angle_half") - 1)


def clear_of_gate(pq, F, info) -> bool:
    """The reference's gate decision lies more than 1 LSB_c (in nu^2) from its boundary
    nu^2 = gate^2 S: only there do the firmware and the reference compare."""
    g = pq.v("gate_sigma")
    return abs(info.nu[0] ** 2 - g * g * info.S[0]) * mpmath.mpf(2) ** F.c > 1


def correct_scalar_errors(fw, pq, x: int, y: int, th: int, cov: dict[str, int], axis: int, z: int,
                          r: int, compass: bool = False) -> list[Err] | None:
    """ekf_correct_scalar (4.9-4.11) of component `axis` with fix z and variance r (or, with
    compass=True, ekf_correct_compass with r_extra = r: variance K_R_COMPASS + r), against
    the reference.  None where the reference lies within 1 LSB_c (in nu^2) of the gate."""
    F = Fmt(fw)
    f = c_state(fw, x, y, th, cov)
    st0 = ref_state(fw, f)
    if compass:
        assert axis == 2
        rc = fw.lib.ekf_correct_compass(f, z, r)
        r = fw.k("r_compass") + r
    else:
        rc = fw.lib.ekf_correct_scalar(f, axis, z, r)
    q_nu = F.a if axis == 2 else F.p
    zr = B.arr([F.real(z, q_nu)])
    ref, info = ref_ekf.correct_scalar(st0, axis, zr, B.arr([F.real(r, F.c)]), np.array([True]), pq, B)
    if not clear_of_gate(pq, F, info):
        return None
    lsb = lambda b: mpmath.mpf(2) ** -b  # noqa: E731
    half = fw.k("angle_half")
    # A heading innovation that wrapped used the integer turn: it differs from the exact one
    # by |2 K_ANGLE_HALF - 2 pi 2^a| LSB_a (< 1), which K carries into every component.
    wrapped = axis == 2 and not (-mpmath.pi <= F.real(z, F.a) - F.real(th, F.a) < mpmath.pi)
    d_turn = abs(2 * half - 2 * mpmath.pi * mpmath.mpf(2) ** F.a) * lsb(F.a)
    out = []
    if axis == 2:
        # the innovation itself (angle_diff, what ekf.c's innovation() returns), modulo 2 pi:
        # exact unless the integer or the exact difference wrapped
        nu_c = fw.lib.angle_diff(z, th)
        e_nu = ref_angles.diff(B.arr([F.real(nu_c, F.a)]), info.nu, B)[0] / lsb(F.a)
        int_wrapped = not -half <= z - th < half
        # (1e-30 LSB: the rounding of the reference's own 50-digit wrap)
        out.append(err("nu", e_nu, d_turn / lsb(F.a) if wrapped or int_wrapped else 1e-30, F.a, "rad",
                       "|2 K_ANGLE_HALF - 2 pi 2^a| if wrapped, else exact"))
    gated_ok = (rc == fw.lib.EKF_REJECT_GATE) == bool(info.gated[0])
    out.append(exact("gate", gated_ok, "the same decision (1 LSB_c from the boundary excluded)"))
    if not gated_ok:
        return out
    if rc == fw.lib.EKF_REJECT_GATE:
        out.append(exact("gated: state kept", (f.x.x_m, f.x.y_m, f.x.theta) == (x, y, th)))
        out.append(exact("gated: P kept", all(getattr(f.p, k) == cov[k] for k in COV_FIELDS)))
        return out
    nu = abs(info.nu[0])
    for j, (got, want, qj) in enumerate([(f.x.x_m, ref.x[0], F.p), (f.x.y_m, ref.y[0], F.p),
                                         (f.x.theta, None, F.a)]):
        kj = abs(info.K[0, j])
        bound = 0.5 + nu * 0.5 * lsb(F.g) / lsb(qj) + (kj * d_turn / lsb(qj) if wrapped else 0)
        formula = "0.5 + |nu| 0.5 LSB_g (+ |K_j| d_turn if wrapped)"
        if want is None:  # the heading: compared modulo 2 pi, + 1 LSB if it wrapped itself
            e = ref_angles.diff(B.arr([F.real(got, F.a)]), ref.th, B)[0] / lsb(F.a)
            bound += 1
            formula = "1.5 + |nu| 0.5 LSB_g (+ |K_j| d_turn if wrapped)"
        else:
            e = got - want / lsb(qj)
        out.append(err(("x", "y", "theta")[j], e, bound, qj, "rad" if j == 2 else "m", formula))
    row = [st0.P[0, axis, k] for k in range(3)]
    for k, (i, j) in IDX.items():
        bound = 0.5 + abs(row[j]) * 0.5 * lsb(F.g) / lsb(F.c)
        out.append(err("P." + k, getattr(f.p, k) - ref.P[0, i, j] / lsb(F.c), bound, F.c, cov_unit(k),
                       "0.5 + |P_axis,k| 0.5 LSB_g"))
    return out


WHOLE_FIX = ("measured, not asserted: the single-step rows are the checked bounds; a step's P error "
             "reaches the next step's state as dP |nu| / S <= 5 dP / sqrt(S)")


def correct_pose_errors(fw, pq, x: int, y: int, th: int, cov: dict[str, int], z: tuple[int, int, int],
                        extra: tuple[int, int, int], sensor: str) -> list[Err] | None:
    """The whole vision correction, ekf_correct_pose (its three scalar steps composed, no
    latency window), against the reference's correct_pose from the same state: the error a
    fix leaves, where the single-step comparison (correct_scalar_errors) restarts the
    reference from the firmware's state before each step.  None where a component lies within
    1 LSB_c (in nu^2) of its gate in the reference.  The errors are recorded with an infinite
    bound: a step's P error enters the next step's gain as dP/S and its state change as
    dP |nu|/S <= 5 dP/sqrt(S), so a worst-case composed bound would be far above what the
    arithmetic gives (about 570 LSB_p at S = R_min and an innovation at the gate); the checked
    bounds are the single-step ones, this is the measurement of their composition."""
    F = Fmt(fw)
    f = c_state(fw, x, y, th, cov)
    st0 = ref_state(fw, f)
    zp = fw.ffi.new("pose_t *", {"x_m": z[0], "y_m": z[1], "theta": z[2]})
    code = fw.lib.EKF_SENSOR_GLOBAL_VISION if sensor == "global" else fw.lib.EKF_SENSOR_LOCAL_VISION
    mask = fw.lib.ekf_correct_pose(f, code, zp, fw.ffi.new("int32_t[3]", list(extra)),
                                   fw.ffi.new("uint32_t[2]", [0, 0]))
    ref, infos, _ = ref_ekf.correct_pose(
        st0, sensor, (B.arr([F.real(z[0], F.p)]), B.arr([F.real(z[1], F.p)]), B.arr([F.real(z[2], F.a)])),
        tuple(B.arr([F.real(e, F.c)]) for e in extra), np.array([True]), pq, B)
    if not all(clear_of_gate(pq, F, i) for i in infos):
        return None
    want_mask = sum((1 << k) for k, i in enumerate(infos) if i.gated[0])
    out = [exact("gate mask", mask == want_mask, "the same three decisions")]
    if mask != want_mask:
        return out
    lsb = lambda b: mpmath.mpf(2) ** -b  # noqa: E731
    out.append(err("x", f.x.x_m - ref.x[0] / lsb(F.p), math.inf, F.p, "m", WHOLE_FIX))
    out.append(err("y", f.x.y_m - ref.y[0] / lsb(F.p), math.inf, F.p, "m", WHOLE_FIX))
    e_th = ref_angles.diff(B.arr([F.real(f.x.theta, F.a)]), ref.th, B)[0] / lsb(F.a)
    out.append(err("theta", e_th, math.inf, F.a, "rad", WHOLE_FIX))
    for k, (i, j) in IDX.items():
        out.append(err("P." + k, getattr(f.p, k) - ref.P[0, i, j] / lsb(F.c), math.inf, F.c,
                       cov_unit(k), WHOLE_FIX))
    return out


@settings(derandomize=True, max_examples=400, deadline=None)
@given(data=st.data(), axis=st.integers(0, 2), psd=st.booleans())
def test_correct_scalar(fw, pq, data, axis, psd):
    x, y, th = data.draw(pose_st(fw))
    cov = data.draw(cov_st(fw, psd))
    z = data.draw(meas_st(fw, axis))
    r = data.draw(st.integers(fw.k("r_min"), fw.k("r_max")))
    errs = correct_scalar_errors(fw, pq, x, y, th, cov, axis, z, r)
    assume(errs is not None)
    bad = over(errs)
    assert not bad, bad


def test_gate_rejects_outlier_and_keeps_state(fw):
    F = Fmt(fw)
    var = fw.k("r_gv_x")  # P_xx = R: S = 2R, sigma_S = sqrt(2) * 21 mm
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": var, "xy": 0, "xt": 0, "yy": var, "yt": 0, "tt": var})
    before = bytes(fw.ffi.buffer(f))
    z = (1 << F.p) + int(0.5 * 2 ** F.p)  # 0.5 m away: 17 sigma
    assert fw.lib.ekf_correct_scalar(f, 0, z, fw.k("r_gv_x")) == fw.lib.EKF_REJECT_GATE
    after = fw.ffi.new("ekf_t *", f[0])
    after.stats.gated = 0
    assert bytes(fw.ffi.buffer(after)) == before


def test_relocalisation_after_gated_run(fw):
    """K_GATE_RESET_COUNT gated global-vision fixes in a row re-inflate P; the next fix is
    then accepted."""
    F = Fmt(fw)
    small = 1 << 8
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": small, "xy": 0, "xt": 0, "yy": small, "yt": 0, "tt": small})
    z = fw.ffi.new("pose_t *", {"x_m": 2 << F.p, "y_m": 3 << (F.p - 1), "theta": fw.k("angle_half")})
    r0 = fw.ffi.new("int32_t[3]", [0, 0, 0])
    w0 = fw.ffi.new("uint32_t[2]", [0, 0])
    n = fw.k("gate_reset_count")
    for i in range(n):
        mask = fw.lib.ekf_correct_pose(f, fw.lib.EKF_SENSOR_GLOBAL_VISION, z, r0, w0)
        assert mask == 7
    assert f.stats.relocalisations == 1 and f.p.xx == fw.k("p_max")
    assert fw.lib.ekf_correct_pose(f, fw.lib.EKF_SENSOR_GLOBAL_VISION, z, r0, w0) == 0
    assert abs(f.x.x_m - (2 << F.p)) < 0.01 * 2 ** F.p


def _gv_fix(fw, f, z):
    r0 = fw.ffi.new("int32_t[3]", [0, 0, 0])
    w0 = fw.ffi.new("uint32_t[2]", [0, 0])
    return fw.lib.ekf_correct_pose(f, fw.lib.EKF_SENSOR_GLOBAL_VISION, z, r0, w0)


def test_heading_alone_gated_relocalises_the_heading_alone(fw):
    """Only a run of fixes gated in all three components means the filter has lost the robot
    (mutant ekf_relocalise_any_gate): a run of fixes in which the heading alone is gated (x
    and y accepted) leaves the full relocalisation's counter at 0, and after
    K_HEADING_RESET_COUNT of them re-inflates P_thth alone (its covariances 0, P_xx, P_yy,
    P_xy untouched), after which the next heading fix is accepted (ekf.h)."""
    F = Fmt(fw)
    small = 1 << 8
    cov = {"xx": small, "xy": 7, "xt": 5, "yy": small, "yt": -3, "tt": small}
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, cov)
    z = fw.ffi.new("pose_t *", {"x_m": 1 << F.p, "y_m": 1 << F.p, "theta": fw.k("angle_half")})
    k = fw.k("heading_reset_count")
    for i in range(k - 1):
        assert _gv_fix(fw, f, z) == 4
        assert (f.gv_gated_run, f.th_gated_run, f.pos_gated_run) == (0, i + 1, 0)
    assert f.p.tt == small and f.stats.heading_relocalisations == 0
    assert _gv_fix(fw, f, z) == 4
    assert f.stats.heading_relocalisations == 1 and f.stats.relocalisations == 0 and f.th_gated_run == 0
    assert (f.p.tt, f.p.xt, f.p.yt) == (fw.k("p_max"), 0, 0)
    assert f.p.xx <= small and f.p.yy <= small and f.p.xy != 0  # the position's as the updates left it
    assert _gv_fix(fw, f, z) == 0  # the heading fix is accepted now
    assert abs(f.x.theta - fw.k("angle_half")) < 0.01 * 2 ** F.a


def test_position_alone_gated_relocalises_the_position_alone(fw):
    """The position counterpart: K_POSITION_RESET_COUNT fixes in a row with x (or y) gated and
    the heading passing re-inflate P_xx, P_yy (their covariances 0, P_thth untouched); a fix
    with y and the heading gated and x passing counts for both runs."""
    F = Fmt(fw)
    small = 1 << 8
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": small, "xy": 7, "xt": 5, "yy": small, "yt": -3, "tt": small})
    far = fw.ffi.new("pose_t *", {"x_m": 3 << (F.p - 1), "y_m": 1 << F.p, "theta": 0})
    k = fw.k("position_reset_count")
    for i in range(k - 1):
        assert _gv_fix(fw, f, far) == 1
        assert (f.th_gated_run, f.pos_gated_run) == (0, i + 1)
    assert _gv_fix(fw, f, far) == 1
    assert f.stats.position_relocalisations == 1 and f.pos_gated_run == 0
    assert (f.p.xx, f.p.yy, f.p.xy, f.p.xt, f.p.yt) == (fw.k("p_max"), fw.k("p_max"), 0, 0, 0)
    assert 0 < f.p.tt <= small  # the heading's as the updates left it
    # y and the heading gated, x passing: both runs count
    g = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": small, "xy": 0, "xt": 0, "yy": small, "yt": 0, "tt": small})
    both = fw.ffi.new("pose_t *", {"x_m": 1 << F.p, "y_m": 3 << (F.p - 1), "theta": fw.k("angle_half")})
    for i in range(k - 1):
        assert _gv_fix(fw, g, both) == 6
        assert (g.th_gated_run, g.pos_gated_run) == (i + 1, i + 1)


def test_partial_runs_end_and_full_gating_leaves_them(fw):
    """A fix whose heading passes ends the heading's run, one whose x and y pass the
    position's; a fix gated in all three components (the full relocalisation's case) neither
    counts for nor ends either run."""
    F = Fmt(fw)
    small = 1 << 8
    f = c_state(fw, 1 << F.p, 1 << F.p, 0, {"xx": small, "xy": 0, "xt": 0, "yy": small, "yt": 0, "tt": small})
    heading_off = fw.ffi.new("pose_t *", {"x_m": 1 << F.p, "y_m": 1 << F.p, "theta": fw.k("angle_half")})
    all_off = fw.ffi.new("pose_t *", {"x_m": 2 << F.p, "y_m": 3 << (F.p - 1), "theta": fw.k("angle_half")})
    good = fw.ffi.new("pose_t *", {"x_m": 1 << F.p, "y_m": 1 << F.p, "theta": 0})
    for _ in range(2):
        assert _gv_fix(fw, f, heading_off) == 4
    assert _gv_fix(fw, f, all_off) == 7
    assert (f.th_gated_run, f.pos_gated_run, f.gv_gated_run) == (2, 0, 1)
    assert _gv_fix(fw, f, good) == 0
    assert (f.th_gated_run, f.pos_gated_run, f.gv_gated_run) == (0, 0, 0)


def sequential_and_joint(pq, x: list, z: list, P: np.ndarray, z_joint: list) -> tuple:
    """Table 10.1's global-vision fix z from state x with covariance P (shape (1, 3, 3), 50
    digits): the reference's sequential scalar updates (asserted not gated) and the joint form
    fed z_joint (z with the heading the joint form's wrap gives, or z itself)."""
    R = [pq.v("r_gv_x"), pq.v("r_gv_y"), pq.v("r_gv_theta")]
    s0 = ref_ekf.State(B.arr([x[0]]), B.arr([x[1]]), B.arr([x[2]]), P, np.array([0]), np.array([0]),
                       np.array([0]))
    s1, infos, _ = ref_ekf.correct_pose(s0, "global", tuple(B.arr([v]) for v in z),
                                        tuple(B.arr([0]) for _ in range(3)), np.array([True]), pq, B)
    assert not any(i.gated[0] for i in infos)
    xj, Pj = ref_ekf.correct_joint(np.array(x, dtype=object), P[0], np.array(z_joint, dtype=object),
                                   np.diag(np.array(R, dtype=object)), B)
    return s1, xj, Pj


def test_sequential_scalar_updates_equal_joint_update(pq):
    """Table 10.1 with H = I and diagonal R: three scalar updates (the firmware's order) give
    the joint K = P (P + R)^-1 update exactly (reference, 50 digits, no gate active), here
    where the x and y updates do not carry the heading across z_theta +- pi (the next test
    is the case where they do)."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        Lm = rng.normal(size=(3, 3)) * 0.05
        Pf = Lm @ Lm.T
        P = np.zeros((1, 3, 3), dtype=object)
        for i in range(3):
            for j in range(3):
                P[0, i, j] = mpmath.mpf(Pf[i, j])
        x = [mpmath.mpf("1.0"), mpmath.mpf("0.9"), mpmath.mpf("1.0")]
        z = [mpmath.mpf("1.01"), mpmath.mpf("0.88"), mpmath.mpf("1.02")]
        s1, xj, Pj = sequential_and_joint(pq, x, z, P, z)
        got = [s1.x[0], s1.y[0], s1.th[0]]
        for i in range(3):
            assert abs(got[i] - xj[i]) < mpmath.mpf(10) ** -40
            for j in range(3):
                assert abs(s1.P[0, i, j] - Pj[i, j]) < mpmath.mpf(10) ** -40


def test_sequential_and_joint_updates_differ_when_the_heading_wraps(pq):
    """Where they differ (docs/decisions.md): the joint update wraps the heading innovation
    against the prior heading, the sequential one against the heading after the x and y
    updates; when those carry the heading across z_theta +- pi the two wraps differ by 2 pi.
    The issue's example in exact arithmetic (50 digits): state (1.0 m, 0.9 m, 0.1 rad),
    P_xx 0.1, P_xt 0.5, P_yy 0.01, P_tt 4, a global-vision fix at (1.3 m, 0.9 m, 3.3416 rad):
    no component gated, and the results differ by 9.300 mm in x and 6.520 mrad in the
    heading (the values are this computation's, to 1 um and 1 urad)."""
    two_pi = 2 * mpmath.pi
    x = [mpmath.mpf("1.0"), mpmath.mpf("0.9"), mpmath.mpf("0.1")]
    z = [mpmath.mpf("1.3"), mpmath.mpf("0.9"), mpmath.mpf("3.3416")]
    entries = {(0, 0): "0.1", (0, 2): "0.5", (1, 1): "0.01", (2, 2): "4"}
    P = np.zeros((1, 3, 3), dtype=object)
    for i in range(3):
        for j in range(3):
            P[0, i, j] = mpmath.mpf(entries.get((min(i, j), max(i, j)), "0"))
    nu = z[2] - x[2]
    nu -= two_pi * mpmath.floor((nu + mpmath.pi) / two_pi)  # the joint form's wrap, (10.4)
    s1, xj, _ = sequential_and_joint(pq, x, z, P, [z[0], z[1], x[2] + nu])
    dth = (s1.th[0] - xj[2] + mpmath.pi) % two_pi - mpmath.pi
    assert abs((s1.x[0] - xj[0]) - mpmath.mpf("0.009300")) < mpmath.mpf("1e-6")
    assert abs(s1.y[0] - xj[1]) < mpmath.mpf(10) ** -40
    assert abs(dth - mpmath.mpf("-0.006520")) < mpmath.mpf("1e-6")


def test_reference_ekf_agrees_with_filterpy(pq):
    """The reference EKF (prediction 10.8/10.11/4.8 with the noise model, corrections of
    Table 10.1, the deferred prediction of P, the noise flush before a correction, the update
    of a delayed fix against P - Q_L) against FilterPy's ExtendedKalmanFilter fed the same matrices: an independent
    implementation of the filter equations.  Agreement to 1e-9 over a drive with fixes (gate
    and clamps inactive)."""
    from filterpy.kalman import ExtendedKalmanFilter

    from reference import odometry as ref_odometry
    from reference.backend import F64

    f64 = F64()
    rng = np.random.default_rng(3)
    kf = ExtendedKalmanFilter(dim_x=3, dim_z=3)
    kf.x = np.array([0.5, 0.5, 0.3])
    kf.P = np.diag([1e-4, 1e-4, 1e-3])
    st = ref_ekf.init(0.5, 0.5, 0.3, 1e-4, 1e-3, B)
    R = np.diag([float(pq.v("r_gv_x")), float(pq.v("r_gv_y")), float(pq.v("r_gv_theta"))])
    acc_l = acc_r = 0  # the test's own pulse accumulator (10.5)
    flush = pq.i("noise_flush_pulses")
    lat = pq.i("lat_gv_ms")
    hist: list[tuple[int, int]] = []  # pulses of every tick, for the latency window

    def q_of(pl: int, pr: int, th: float) -> np.ndarray:
        ds = float(pq.m_per_pulse_l) * pl + float(pq.m_per_pulse_r) * pr
        vf, vl, vt = float(pq.v("c_fwd")) * ds, float(pq.v("c_lat")) * ds, float(pq.v("c_head")) * ds
        if pq.cfg.q_thesis:  # (10.13)/(10.14) as written
            return np.diag([vf * abs(math.cos(th)) + vl * abs(math.sin(th)),
                            vf * abs(math.sin(th)) + vl * abs(math.cos(th)), vt])
        rot = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
        return rot @ np.diag([vf, vl, vt]) @ rot.T  # the robot frame's noise in the field's
    for tick in range(400):
        dn_l, dn_r = int(rng.integers(60, 140)), int(rng.integers(60, 140))
        inc = ref_odometry.step_segment(np.array([dn_l]), np.array([dn_r]), pq, B)
        st, info = ref_ekf.predict(st, inc, np.array([dn_l]), np.array([dn_r]), np.array([False]), pq, B)
        # the same step in FilterPy: x by (10.8), P = F P Fᵀ + Q with Q of (10.12-10.15)
        th = kf.x[2]
        dx, dy, dth = float(inc.dx[0]), float(inc.dy[0]), float(inc.dtheta[0])
        F = np.array([[1, 0, -dx * math.cos(th) - dy * math.sin(th)],
                      [0, 1, -dx * math.sin(th) + dy * math.cos(th)], [0, 0, 1]])
        kf.x = np.array([kf.x[0] - dx * math.sin(th) + dy * math.cos(th),
                         kf.x[1] + dx * math.cos(th) + dy * math.sin(th),
                         (th + dth) % (2 * math.pi)])
        Q = np.zeros((3, 3))
        acc_l, acc_r = acc_l + dn_l, acc_r + dn_r
        hist.append((dn_l, dn_r))
        if acc_l + acc_r >= flush:
            Q = q_of(acc_l, acc_r, th)
            acc_l = acc_r = 0
        assert bool(info.flushed[0]) == bool(Q[0, 0] > 0)
        kf.P = F @ kf.P @ F.T + Q
        if tick % 33 == 32:
            z = np.array([float(st.x[0]) + rng.normal() * 0.01, float(st.y[0]) + rng.normal() * 0.01,
                          (float(st.th[0]) + rng.normal() * 0.01) % (2 * math.pi)])
            # every other fix delayed by the latency of global vision
            delayed = tick % 66 == 65
            win = tuple(np.array([sum(h[i] for h in hist[-lat:])]) for i in (0, 1)) if delayed else None
            st, _, _ = ref_ekf.correct_pose(st, "global", tuple(B.arr([v]) for v in z),
                                       tuple(B.arr([0]) for _ in range(3)), np.array([True]), pq, B,
                                       lat_pulses=win)
            kf.P = kf.P + q_of(acc_l, acc_r, kf.x[2])  # the flush before a correction (10.5)
            acc_l = acc_r = 0
            q_lat = q_of(int(win[0][0]), int(win[1][0]), kf.x[2]) if win else np.zeros((3, 3))
            kf.P = kf.P - q_lat
            kf.update(z, HJacobian=lambda x: np.eye(3), Hx=lambda x: x, R=R,
                      residual=lambda a, b: np.array([a[0] - b[0], a[1] - b[1],
                                                      (a[2] - b[2] + math.pi) % (2 * math.pi) - math.pi]))
            kf.P = kf.P + q_lat
            kf.x[2] %= 2 * math.pi
        assert abs(float(st.x[0]) - kf.x[0]) < 1e-9
        assert abs(float(st.y[0]) - kf.x[1]) < 1e-9
        assert abs(float(ref_angles.diff(st.th, B.arr([kf.x[2]]), B)[0])) < 1e-9
        # the reference defers the prediction of P (ekf.h): its P now is P propagated by the
        # summed Jacobian, which FilterPy forms tick by tick
        P_now = ref_ekf.propagated(st.P, st.a13_sum, st.a23_sum, B)
        assert np.max(np.abs(np.array(P_now[0], dtype=float) - kf.P)) < 1e-9


# --- the noise flush before a correction and the update of a delayed fix (ekf.h) -------------

def _noise(fw, pl: int, pr: int, theta: int) -> tuple[int, int, int, int]:
    """ekf_process_noise of these pulses at heading theta, as the firmware computes it:
    (Q_xx, Q_yy, Q_thth, Q_xy)."""
    s, c = fw.ffi.new("int32_t *"), fw.ffi.new("int32_t *")
    fw.lib.angle_sincos(theta, s, c)
    q = fw.ffi.new("ekf_noise_t *")
    fw.lib.ekf_process_noise(fw.lib.ekf_noise_ds(pl, pr), s[0], c[0], q)
    return q.xx, q.yy, q.tt, q.xy


def test_compass_correction_flushes_the_accrued_noise(fw):
    """10.5 with the flush before every correction: a compass fix first adds the noise of the
    pulses accrued since the last flush (at the current heading) to P and empties the
    accumulator.  With P diagonal the compass update leaves P_xx, P_yy, P_xy alone, so they
    grow by exactly the flushed q_x, q_y, q_xy (mutant ekf_flush_skipped)."""
    F = Fmt(fw)
    small = 1 << 10
    th = fw.k("angle_half") // 3
    pl, pr = fw.k("noise_flush_pulses") // 3, fw.k("noise_flush_pulses") // 2
    f = c_state(fw, 1 << F.p, 1 << F.p, th, {"xx": small, "xy": 0, "xt": 0, "yy": small, "yt": 0, "tt": small},
                pl, pr)
    qx, qy, qt, qxy = _noise(fw, pl, pr, th)
    assert qx > 0 and qy > 0 and qt > 0
    assert (qxy != 0) == (not fw.cfg["q_thesis"])  # 60 deg: the rotated model's covariance
    assert fw.lib.ekf_correct_compass(f, th, 0) == fw.lib.EKF_ACCEPTED
    assert (f.noise_pulses_l, f.noise_pulses_r, f.stats.noise_flushes) == (0, 0, 1)
    assert (f.p.xx, f.p.yy, f.p.xy) == (small + qx, small + qy, qxy)
    assert small < f.p.tt < small + qt  # the fix lowered the flushed heading variance


def test_delayed_fix_is_updated_against_P_less_the_window_noise(fw):
    """4.2.2 / 10.6: a global-vision fix whose window held encoder pulses is the update of
    P - Q_L with Q_L added back afterwards, exactly: the same call with no window on a P
    lowered by Q_L beforehand, plus Q_L.  And it differs from the update of P itself, the
    decision the consistency run measured: the covariance after it is larger (mutant
    ekf_window_noise_kept_x)."""
    F = Fmt(fw)
    th = fw.k("angle_half") // 5
    cov = {"xx": 3000, "xy": 40, "xt": -25, "yy": 2500, "yt": 30, "tt": 6000}
    win_l, win_r = 82 * 40, 82 * 55  # 82 ticks of 40 and 55 pulses
    q = _noise(fw, win_l, win_r, th)
    z = fw.ffi.new("pose_t *", {"x_m": (1 << F.p) + 300, "y_m": (1 << F.p) - 200, "theta": th + 50})
    r0 = fw.ffi.new("int32_t[3]", [0, 0, 0])
    gv = fw.lib.EKF_SENSOR_GLOBAL_VISION

    def run(c: dict[str, int], win: tuple[int, int]):
        f = c_state(fw, 1 << F.p, 1 << F.p, th, c)
        assert fw.lib.ekf_correct_pose(f, gv, z, r0, fw.ffi.new("uint32_t[2]", list(win))) == 0
        return f

    got = run(cov, (win_l, win_r))
    lowered = dict(cov, xx=cov["xx"] - q[0], yy=cov["yy"] - q[1], tt=cov["tt"] - q[2], xy=cov["xy"] - q[3])
    want = run(lowered, (0, 0))
    assert (got.x.x_m, got.x.y_m, got.x.theta) == (want.x.x_m, want.x.y_m, want.x.theta)
    assert (got.p.xx, got.p.yy, got.p.tt) == (want.p.xx + q[0], want.p.yy + q[1], want.p.tt + q[2])
    assert (got.p.xy, got.p.xt, got.p.yt) == (want.p.xy + q[3], want.p.xt, want.p.yt)
    plain = run(cov, (0, 0))
    assert got.p.xx > plain.p.xx and got.p.tt > plain.p.tt
