"""P's 2x2 principal minors: broken by rounding (a counterexample through the firmware's own
correction), restored by the guard (cov_guard_minors, proved: CBMC and frama-c/wp-cov) after
every stage of the tick; and P positive semi-definite within its rounding, with the gain and
step clamps never acting, measured on closed-loop runs of the firmware (not proved: the
3x3 determinant is left out of the guard).

What the proofs show of P is a box (COV_OK: the diagonal in [0, P_MAX], the other entries in
[-P_MAX, P_MAX]; iq_ranges/fw_tick by induction over the ticks).  A box holds indefinite
matrices too, so the CBMC proofs do not show that P is positive semi-definite, and the gain
clamp K_MAX (ekf.h, ranges.toml k_max: |P_ji| / (P_ii + R_i) <= sqrt(P_jj) / (2 sqrt(R_i)) for
a PSD P) is a real guard: it keeps the gain in Q_GAIN whatever P is.  This file measures what
the proofs do not: on the hostile soak's worlds (robust/soak.py: collisions, resets, garbage,
wall pushes, wheel slip) and the consistency run's worlds (go-to drives with every fix), at
the end of every tick, P's smallest eigenvalue in LSB of Q_COV, and the firmware's own
counters of the gain and step clamps (ekf_stats_t.clipped_gain, clipped_step).

The bound.  Each step of the filter maps a PSD P to a PSD matrix in exact arithmetic (A P Aᵀ +
Q; P - P e_i e_iᵀ P / (P_ii + R_i) with the gain unclamped), and rounds each entry once: by at
most e = 0.5 + P_MAX 0.5 LSB_g / LSB_c in LSB_c (the correction P_jk - K_j P_ik, the largest
of the per-step roundings derived in tests/test_ekf.py; the prediction's is below it).  A
symmetric perturbation E with |E_jk| <= e moves an eigenvalue by at most ||E||_2 <= ||E||_F
<= 3 e, so a P that was PSD before a step has its smallest eigenvalue >= -3 e after it (7.5
LSB at Q_COV = Q_GAIN = 24).  The check is that one-step bound at the end of every tick,
although a tick may hold several steps (the flush of the deferred prediction, up to three
corrections, P - Q_L and + Q_L around a delayed fix) and the saturation into COV_OK is outside
the argument: it is the tighter bound, and the measured minimum lies far above 0 (docs/
decisions.md), which is why this is a measurement and not a proof.  A sign flipped in the
covariance update (the seeded fault below) breaks it.

Timing (2 cores, nice, beside other jobs): about 40-90 s.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from reference.params import params

CFG_PAIRS = tuple(p for p in os.environ.get("IQP_TEST_CFG", "").split() if p)

HOSTILE_TICKS, HOSTILE_WORLDS = 20_000, 4
CONS_TICKS, CONS_WORLDS = 20_000, 8
SEED = 5
# the seeded fault: the x-correction's row of P read with the sign of its xt entry flipped
# (matrix_gen.c, cov_update_x), so that P_xt grows by K_x P_xt instead of shrinking; every
# entry stays in its box (the invariant the proofs show).  (Two other flips were tried and are
# too weak for these runs: P_xy's, and one in the prediction's T Aᵀ; P's cross terms are small
# beside its diagonal here.)
SIGN_FLIP = ("matrix_gen.c", "    const int32_t r1 = p->xy;\n    const int32_t r2 = p->xt;\n",
             "    const int32_t r1 = p->xy;\n    const int32_t r2 = -p->xt;\n")


def rounding_bound_lsb(fw) -> float:
    """3 e: the largest move of P's smallest eigenvalue that one step's rounding can cause
    (module docstring), in LSB of Q_COV."""
    c, g = fw.bits("COV"), fw.bits("GAIN")
    pmax = fw.k("p_max") / 2.0 ** c
    e = 0.5 + pmax * 0.5 * 2.0 ** (c - g)
    return 3 * e


def min_eigenvalue_lsb(p) -> np.ndarray:
    """Per world, the smallest eigenvalue of P (its six stored entries, in LSB of Q_COV)."""
    P = np.empty((len(p), 3, 3))
    P[:, 0, 0], P[:, 1, 1], P[:, 2, 2] = p["xx"], p["yy"], p["tt"]
    P[:, 0, 1] = P[:, 1, 0] = p["xy"]
    P[:, 0, 2] = P[:, 2, 0] = p["xt"]
    P[:, 1, 2] = P[:, 2, 1] = p["yt"]
    # entries below 2^27: float64 holds them exactly, eigvalsh errs by ~1e-9 LSB
    return np.linalg.eigvalsh(P)[:, 0]


def run_worlds(fw, kind: str, ticks: int, worlds: int, seed: int) -> dict:
    """The smallest eigenvalue of P over every tick and world, and the gain and step clamps'
    activations summed over the run (a reset, fw_init, sets the counters back to 0: the
    increments are summed)."""
    from robust.soak import Consistency, Soak

    p = params(CFG_PAIRS)
    w = Soak(fw, p, worlds, seed) if kind == "hostile" else Consistency(fw, p, worlds, seed)
    stats = w.state["ekf"]["stats"]
    names = ("clipped_gain", "clipped_step", "clipped_cov", "guarded_minors")
    prev = {n: stats[n].astype(np.int64) for n in names}
    total = dict.fromkeys(names, 0)
    lo, where = np.inf, None
    for t in range(ticks):
        w.traffic(t)
        w.sim.step(trace=False)
        m = min_eigenvalue_lsb(w.state["ekf"]["p"])
        k = int(np.argmin(m))
        if m[k] < lo:
            lo, where = float(m[k]), (t, k)
        for n in names:
            now = stats[n].astype(np.int64)
            total[n] += int(np.where(now >= prev[n], now - prev[n], now).sum())
            prev[n] = now
    return {"min_eig_lsb": lo, "at": where, **total}


def failures(fw, r: dict) -> list[str]:
    """What the check finds wrong in a run's results (run_worlds)."""
    out = []
    if not r["min_eig_lsb"] >= -rounding_bound_lsb(fw):
        out.append(f"P not PSD within rounding: smallest eigenvalue {r['min_eig_lsb']:.1f} LSB "
                   f"< -{rounding_bound_lsb(fw)} (tick, world {r['at']})")
    if r["clipped_gain"] or r["clipped_step"]:
        out.append(f"clamp acted: gain {r['clipped_gain']}, step {r['clipped_step']}")
    if r["guarded_minors"]:
        # P positive definite by tens of LSB on these worlds (measured 30-52): nothing for
        # the guard to repair, so an action means the arithmetic made a minor negative
        out.append(f"minors guard acted {r['guarded_minors']} times")
    return out


@pytest.mark.slow
@pytest.mark.parametrize("kind,ticks,worlds", [("hostile", HOSTILE_TICKS, HOSTILE_WORLDS),
                                               ("consistency", CONS_TICKS, CONS_WORLDS)])
def test_P_stays_psd_within_rounding_and_the_clamps_never_act(fw, kind, ticks, worlds):
    r = run_worlds(fw, kind, ticks, worlds, SEED)
    assert not failures(fw, r), r


@pytest.mark.slow
def test_psd_check_fails_on_a_sign_flip_in_the_covariance_update(fw, tmp_path):
    """The same check on the firmware with SIGN_FLIP, on the hostile worlds' first 5,000 ticks.
    Before the minors guard, P left PSD beyond the rounding bound (-243 LSB at tick 4680,
    2026-12-21); the guard now repairs the 2x2 minors the flip breaks (smallest eigenvalue
    -0.32 LSB, 2026-12-22), and the check catches the flip by the guard's actions."""
    from fuzz.mutant import build_mutant

    mutant = build_mutant(fw, *SIGN_FLIP, tmp_path, tag="psd-sign")
    r = run_worlds(mutant, "hostile", 5_000, HOSTILE_WORLDS, SEED)
    assert any(f.startswith(("P not PSD", "minors guard acted")) for f in failures(fw, r)), r


# ---- the 2x2 minors: the counterexample and the guard ------------------------------------------

def minors(p) -> tuple[int, int, int]:
    """P_ii P_jj - P_ij^2 for (x, y), (x, theta), (y, theta), exactly (Python integers)."""
    return (p.xx * p.yy - p.xy ** 2, p.xx * p.tt - p.xt ** 2, p.yy * p.tt - p.yt ** 2)


def det3(p) -> int:
    return (p.xx * (p.yy * p.tt - p.yt ** 2) - p.xy * (p.xy * p.tt - p.yt * p.xt)
            + p.xt * (p.xy * p.yt - p.yy * p.xt))


# Found by a random search over exactly PSD integer matrices (every principal minor >= 0) and
# fixes within 1,000 LSB of the estimate, R = R_MIN (2026-12-22): the y update rounds P_xx,
# P_xt and P_tt so that P_xx P_tt - P_xt^2 = -834 LSB^2.
CEX_P = {"xx": 74942, "xy": -87826, "xt": -42955, "yy": 102927, "yt": 50340, "tt": 24621}
CEX_AXIS, CEX_Z = 1, 16778001


def test_rounding_breaks_a_minor_in_the_correction(fw):
    """Why the guard exists: from a PSD P, ekf_correct_scalar (no guard inside it) leaves a
    negative 2x2 minor, a 1-LSB-scale effect of rounding the entries of a nearly singular
    block.  (If this stops failing the minor, the counterexample is stale, not the guard.)"""
    lib, ffi = fw.lib, fw.ffi
    f = ffi.new("ekf_t *")
    lib.ekf_init(f, ffi.new("pose_t *", {"x_m": 1 << fw.bits("POS"), "y_m": 1 << fw.bits("POS")}), 0, 0)
    for k, v in CEX_P.items():
        setattr(f.p, k, v)
    assert min(minors(f.p)) >= 0 and det3(f.p) >= 0  # PSD to begin with
    if fw.bits("COV") != 24 or fw.bits("GAIN") != 24 or fw.bits("POS") != 24:
        pytest.skip("the counterexample is for the default formats")
    assert lib.ekf_correct_scalar(f, CEX_AXIS, CEX_Z, lib.K_R_MIN) == lib.EKF_ACCEPTED
    assert minors(f.p)[1] < 0, minors(f.p)


def cov_cases(seed: int, n: int) -> list[dict]:
    """COV_OK-sized boxes (any sign pattern, many indefinite), log-uniform magnitudes up to
    2^26, every seventh with P_tt = 0; the caller clips them into the configuration's box."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        mag = lambda: int(min(2 ** 26, 2 ** rng.uniform(0, 26.0)))  # noqa: E731
        c = {"xx": mag(), "yy": mag(), "tt": mag(),
             "xy": int(rng.choice([-1, 1])) * mag(), "xt": int(rng.choice([-1, 1])) * mag(),
             "yt": int(rng.choice([-1, 1])) * mag()}
        if i % 7 == 0:
            c["tt"] = 0
        out.append(c)
    return out


def test_guard_makes_every_minor_nonnegative_with_the_floor_root(fw):
    """cov_guard_minors on 20,000 COV_OK boxes: the diagonal kept, an entry whose minor is
    >= 0 kept, any other replaced by exactly sign(P_ij) floor(sqrt(P_ii P_jj)) (math.isqrt: the
    largest magnitude with a minor >= 0, so the guard changes no more than it must), and the
    count returned.  Exact integers: no tolerance."""
    import math

    lib, ffi = fw.lib, fw.ffi
    pairs = (("xx", "yy", "xy"), ("xx", "tt", "xt"), ("yy", "tt", "yt"))
    bad = []
    for c in cov_cases(11, 20_000):
        c = {k: max(-lib.COV_OFF_MAX, min(lib.COV_OFF_MAX, v)) if k in ("xy", "xt", "yt")
             else min(lib.COV_DIAG_MAX, v) for k, v in c.items()}
        p = ffi.new("cov_t *", c)
        n = lib.cov_guard_minors(p)
        want_n = 0
        for a, b, o in pairs:
            keep = c[o] ** 2 <= c[a] * c[b]
            want = c[o] if keep else int(math.copysign(math.isqrt(c[a] * c[b]), c[o]))
            want_n += not keep
            if getattr(p, o) != want or getattr(p, a) != c[a] or getattr(p, b) != c[b]:
                bad.append((c, o, getattr(p, o), want))
        if n != want_n or min(minors(p)) < 0:
            bad.append((c, "count/minors", n, want_n))
    assert not bad, bad[:5]


def test_isqrt_floor_is_the_floor_root(fw):
    """cov_isqrt_floor(m) = floor(sqrt(m)) for m < 2^62 (the guard's products are below
    P_MAX^2 <= 2^62): the squares, their neighbours and 20,000 log-uniform values."""
    import math

    lib = fw.lib
    rng = np.random.default_rng(12)
    ms = {0, 1, 2, 3, 4, (1 << 62) - 1}
    for k in list(rng.integers(0, 1 << 31, 2000)) + [1 << 30, (1 << 31) - 1, 3037000499]:
        k = int(k)
        ms |= {k * k - 1, k * k, k * k + 1} if k * k < 1 << 62 else set()
    ms |= {int(2 ** rng.uniform(0, 62)) for _ in range(20_000)}
    bad = [(m, lib.cov_isqrt_floor(m), math.isqrt(m)) for m in sorted(ms)
           if 0 <= m < 1 << 62 and lib.cov_isqrt_floor(m) != math.isqrt(m)]
    assert not bad, bad[:5]


def tick_with_broken_minor(fw):
    """One fw_tick with no motion and no fix from a state whose P has a negative minor
    (P_xt^2 > P_xx P_tt, in the box): the guard after the prediction must restore it."""
    lib, ffi = fw.lib, fw.ffi
    f = ffi.new("fw_t *")
    lib.fw_init(f, ffi.new("pose_t *", {"x_m": 1 << fw.bits("POS"), "y_m": 1 << fw.bits("POS")}), 1000, 1000)
    f.ekf.p.xx, f.ekf.p.tt, f.ekf.p.xt = 3547, 1165, -2033  # the counterexample's block
    in_c, out = ffi.new("fw_inputs_t *"), ffi.new("fw_outputs_t *")
    lib.fw_tick(f, in_c, out)
    return f


def test_the_tick_restores_a_broken_minor(fw):
    f = tick_with_broken_minor(fw)
    assert min(minors(f.ekf.p)) >= 0 and f.ekf.stats.guarded_minors >= 1, \
        (minors(f.ekf.p), f.ekf.stats.guarded_minors)


def test_tick_check_fails_without_the_guard(fw, tmp_path):
    """Negative: the firmware with the tick's guard calls removed keeps the broken minor."""
    from fuzz.mutant import build_mutant

    text = "static void guard_minors(fw_t *fw)\n{\n    fw->ekf.stats.guarded_minors += (uint32_t)cov_guard_minors(&fw->ekf.p);\n}"
    mutant = build_mutant(fw, "control.c", text, text.replace(
        "fw->ekf.stats.guarded_minors += (uint32_t)cov_guard_minors(&fw->ekf.p);", "(void)fw;"),
        tmp_path, tag="no-guard")
    f = tick_with_broken_minor(mutant)
    assert min(minors(f.ekf.p)) < 0
