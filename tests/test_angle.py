"""Angle normalisation and the innovation wrap (10.4): firmware/src/angle.c.

The properties are exact integer statements (angle.h): the result lies in its range and is
congruent to the input modulo the integer full turn ANGLE_TURN = 2 * K_ANGLE_HALF.  They are
checked for every class of raw value: zero, the turn and its neighbours, multiples of the
turn, the int32 extremes, negative values, and random values.
"""
from __future__ import annotations

import math

import mpmath
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1


def classes(turn: int) -> list[int]:
    vals = {0, 1, -1, INT32_MIN, INT32_MAX, INT32_MIN + 1, INT32_MAX - 1, turn // 2,
            turn // 2 - 1, turn // 2 + 1, -(turn // 2), -(turn // 2) - 1}
    for k in range(-20, 21):
        for d in (-1, 0, 1):
            vals.add(k * turn + d)
    return sorted(v for v in vals if INT32_MIN <= v <= INT32_MAX)


def test_half_turn_is_pi_rounded(fw):
    half = fw.k("angle_half")
    exact = mpmath.pi * 2 ** fw.bits("ANGLE")
    assert abs(half - exact) <= 0.5


def check_normalized(fw, theta: int) -> None:
    turn = 2 * fw.k("angle_half")
    r = fw.lib.angle_normalize(theta)
    assert 0 <= r < turn, (theta, r)
    assert (r - theta) % turn == 0, (theta, r)


def test_normalize_every_value_class(fw):
    turn = 2 * fw.k("angle_half")
    for v in classes(turn):
        check_normalized(fw, v)


@settings(derandomize=True, max_examples=2000, deadline=None)
@given(st.integers(INT32_MIN, INT32_MAX))
def test_normalize_random(fw, theta):
    check_normalized(fw, theta)


def check_diff(fw, z: int, theta: int, impl=None) -> None:
    half = fw.k("angle_half")
    turn = 2 * half
    r = (impl or fw.lib.angle_diff)(z, theta)
    assert -half <= r < half, (z, theta, r)
    assert (z - theta - r) % turn == 0
    # the shortest of the congruent differences
    assert abs(r) <= abs(r + turn) and abs(r) <= abs(r - turn)


def test_diff_every_value_class(fw):
    turn = 2 * fw.k("angle_half")
    cl = classes(turn)
    for z in cl[::3]:
        for t in cl[::3]:
            check_diff(fw, z, t)


@settings(derandomize=True, max_examples=2000, deadline=None)
@given(st.integers(INT32_MIN, INT32_MAX), st.integers(INT32_MIN, INT32_MAX))
def test_diff_random(fw, z, theta):
    check_diff(fw, z, theta)


def test_thesis_example_1_and_359_degrees(fw):
    """10.4: state 1 deg, measurement 359 deg: the innovation is -2 deg, not 358 deg."""
    d = fw.lib.angle_diff(fw.lib.angle_from_decideg(3590), fw.lib.angle_from_decideg(10))
    lsb = 2.0 ** -fw.bits("ANGLE")
    assert d * lsb == pytest.approx(math.radians(-2.0), abs=2 * lsb)


def test_add_across_zero_and_two_pi(fw):
    turn = 2 * fw.k("angle_half")
    assert fw.lib.angle_add(turn - 1, 1) == 0
    assert fw.lib.angle_add(turn - 1, 2) == 1
    assert fw.lib.angle_add(0, -1) == turn - 1
    assert fw.lib.angle_add(5, -turn - 5) == 0
    for t in classes(turn)[::2]:
        for d in (-turn, -1, 0, 1, turn, INT32_MAX, INT32_MIN):
            r = fw.lib.angle_add(t, d)
            assert 0 <= r < turn and (r - t - d) % turn == 0


def test_from_decideg_exhaustive(fw):
    """Every valid heading word, 0..3599, converts to within half an LSB of its exact value
    (a single rounding of raw * pi/1800 from a constant with 32 extra bits)."""
    q = fw.bits("ANGLE")
    scale = mpmath.mpf(2) ** q
    worst = 0
    for raw in range(3600):
        exact = raw * mpmath.pi / 1800 * scale
        got = fw.lib.angle_from_decideg(raw)
        worst = max(worst, abs(got - exact))
    # 0.5 for the rounding, plus raw * (constant error <= 2^-33 LSB) < 1e-6
    assert worst <= 0.5 + 1e-6, worst


def test_rad_diff_and_normalize(fw):
    half = fw.k("pi_rad")
    for a in classes(2 * half)[::2]:
        r = fw.lib.rad_normalize(a)
        assert 0 <= r < 2 * half and (r - a) % (2 * half) == 0
        d = fw.lib.rad_diff(a, 12345)
        assert -half <= d < half and (a - 12345 - d) % (2 * half) == 0


def test_seeded_wrap_bug_is_caught(fw):
    """Negative test: the same checker rejects a wrap with an off-by-one boundary (d > half
    instead of d >= half), the hazard named in the fuzzing issue, on the value classes."""
    half = fw.k("angle_half")
    turn = 2 * half

    def buggy(z: int, t: int) -> int:
        d = (z - t) % turn
        return d - turn if d > half else d

    cl = classes(turn)
    failures = 0
    for z in cl:
        try:
            check_diff(fw, z, 0, impl=buggy)
        except AssertionError:
            failures += 1
    assert failures > 0
