"""The single source of ranges (firmware/ranges.toml) and its integer view (ranges.h).

Every integer constant the C code uses must be its physical value rounded to nearest in its
format, and every range must contain its physical interval with at most one LSB to spare;
checked here with exact rationals, independently of the generator's rounding code.
"""
from __future__ import annotations

from fractions import Fraction

import mpmath
import pytest

from iqp import config


def exact(x) -> Fraction:
    return Fraction(mpmath.nstr(x, 60, strip_zeros=False)) if not isinstance(x, Fraction) else x


def scaled(fw, e, x) -> Fraction:
    cfg = config.parse_q_overrides([])
    bits = cfg.bits(e.q)
    v = exact(x)
    if fw.cfg["angle_deg"] and e.is_angle:
        v = v * exact((180 / mpmath.pi) ** e.rad_power)
    return v if bits is None else v * 2 ** bits


def test_every_constant_is_rounded_to_nearest(fw):
    entries = config.load_entries(config.parse_q_overrides([]))
    n = 0
    for e in entries.values():
        if e.kind != "const":
            continue
        want = scaled(fw, e, e.value)
        got = fw.k(e.name)
        assert abs(Fraction(got) - want) <= Fraction(1, 2) + Fraction(1, 10**30), e.name
        n += 1
    assert n > 50


def test_every_range_contains_its_interval(fw):
    entries = config.load_entries(config.parse_q_overrides([]))
    for e in entries.values():
        if e.kind != "range":
            continue
        lo, hi = fw.range(e.name)
        wl, wh = scaled(fw, e, e.lo), scaled(fw, e, e.hi)
        assert lo <= wl < lo + 1 and hi - 1 < wh <= hi, e.name


def test_noise_flush_threshold_makes_the_noise_representable(fw, pp):
    """10.5: at the flush, c_x * Delta s reaches noise_flush_lsb LSBs of Q_COV."""
    n = fw.k("noise_flush_pulses")
    ds = n * min(pp.v("m_per_pulse_left_cal"), pp.v("m_per_pulse_right_cal"), pp.v("m_per_pulse_nom"))
    assert pp.v("c_x") * ds * 2 ** fw.bits("COV") >= fw.k("noise_flush_lsb")
    assert pp.v("c_x") * (ds - 2 * pp.v("m_per_pulse_nom")) * 2 ** fw.bits("COV") < fw.k("noise_flush_lsb") + 1


def test_degree_variant_does_not_fit_iq24():
    """The thesis's degrees in IQ24 (10.7): a full turn and the heading range do not fit."""
    res = config.resolve(config.parse_q_overrides(["ANGLE_UNIT=deg"]))
    problems = " ".join(res.problems)
    assert "THETA_MAX" in problems and "INNOV_ANGLE_MAX" in problems
    assert res.ints["THETA_MAX"] == 360 * 2**24
    ok = config.resolve(config.parse_q_overrides([]))
    assert not ok.problems


def test_names_agree_with_make(fw):
    assert fw.cfg["name"] == config.parse_q_overrides([]).name


@pytest.mark.parametrize("pairs", [["Q_COV=28"], ["Q_POS=20", "Q_ANGLE=26"], ["ANGLE_UNIT=deg"],
                                   ["ODO_MODEL=arc", "ODO_PARAMS=nominal"]])
def test_config_names_match_the_shell_version(pairs):
    import subprocess
    from pathlib import Path
    top = Path(__file__).resolve().parents[1]
    cfg = config.parse_q_overrides(pairs)
    out = subprocess.run([str(top / "tools" / "cfgname.sh"), "cc", *cfg.defines()],
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == cfg.name


def test_a_configuration_whose_constants_do_not_fit_fails_make_prove():
    """Q_GAIN=28 puts K_MAX = 57.9 beyond int32: the gain range then bounds nothing, and
    CBMC proves its contracts vacuously.  prove.py fails such a configuration with the
    constants as its counterexample; the default configuration has none."""
    import sys

    sys.path.insert(0, str(config.TOP / "proofs" / "tools"))
    import prove

    bad = prove.config_check(["Q_GAIN=28"])
    assert len(bad) == 1 and bad[0]["status"] == "failed"
    assert "K_K_MAX" in bad[0]["counterexamples"][0]["values"]
    assert prove.config_check([]) == []
