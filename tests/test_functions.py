"""fuzz/functions.py: the function-level replay that gives the overflow report its errors of
the intermediates.  The exact model must predict every value each probe logs (the replay
raises otherwise), cover every probe the report reads, keep the single-rounding sites within
their rounding budget, and see a seeded rounding bug.  About 20 s."""
from __future__ import annotations

import pytest

from fuzz import functions
from report import quantities

SAMPLES = 60


@pytest.fixture(scope="module")
def replay(fw_observe):
    return functions.run([], SAMPLES, seed=1, progress=False, fw=fw_observe)


def needs_replay() -> list[str]:
    """The probes whose rows get their error from the replay alone: the intermediates that
    the trace does not carry, and the probes of contracted quantities that the campaign's
    stage comparisons do not cover (quantities.ERR_OF)."""
    inter = [f"{f}.{v}" for (f, v), e in quantities.EVA_OF.items() if e[4] is None]
    return inter + [k for name, ks in quantities.CONTRACT_PROBES.items() if name not in quantities.ERR_OF
                    for k in ks]


def test_every_probe_the_report_reads_is_replayed(replay):
    """Each probe whose row has no other source of its error is replayed, so no such row is
    left without one (the replay also refuses a logged site that its model does not know)."""
    missing = [k for k in needs_replay() if k not in replay["sites"]]
    assert not missing, missing
    assert all(e["n"] > 0 for e in replay["sites"].values())


def test_the_log_counts_what_the_model_predicts(fw_observe):
    """The model's occurrence count is checked, not assumed: a model that forgets one
    occurrence of a site (seeded: drive_delta_angle logs `half` twice) is refused."""
    r = functions.Replay([], 0, fw_observe)
    _, log = r.logged(lambda: fw_observe.lib.drive_delta_angle(1 << 20, 1 << 22, fw_observe.ffi.new("int32_t *"),
                                                                  fw_observe.ffi.new("int32_t *")))
    assert len(log["drive_delta_angle.half"]) == 2
    with pytest.raises(AssertionError, match="logged 2 values, the model has 1"):
        r.sites(log, {"drive_delta_angle.half": [(0, 24)]}, {})


def budgets(fw) -> dict[str, float]:
    """Largest error in LSB of sites whose value is one rounding of an exact expression of the
    call's arguments (constants exact: the replay uses the quantized ones):

    * one round-to-nearest of an exact 64-bit value: 0.5 LSB (sensor_mm_to_m.m,
      odo_step_segment.d, turn_radius_m.v2, ekf_predict.motion.theta: a copy, 0);
    * sin/cos of an exact angle: the IQ trig bound 0.5 + 2^-20 LSB (docs/accuracy.md);
    * sin/cos of odometry's rounded dtheta (0.5 LSB_a): 0.5 * 2^(t-a) LSB_t more, |d sin| <= |d angle|;
    * the Jacobian a13 = -dx c - dy s: one rounding plus |dx| + |dy| <= 2 * ODO_FORWARD_MAX
      times the trig error (0.5 + 2^-20 LSB_t);
    * the turning radius r = v2 / (mu g): v2's 0.5 LSB_s times 1/(mu g), then 0.5 LSB_p.
    """
    t, a, pq, sp = (fw.bits(c) for c in ("TRIG", "ANGLE", "POS", "SPEED"))
    trig = 0.5 + 2.0 ** -20
    fwd = 2 * fw.lib.ODO_FORWARD_MAX / 2.0 ** pq
    inv_mu_g = fw.k("vfh_inv_mu_g") / 2.0 ** 30
    return {
        "sensor_mm_to_m.m": 0.5, "odo_step_segment.d": 0.5, "turn_radius_m.v2": 0.5,
        "ekf_predict.motion.theta": 0.0,
        "ekf_predict.s": trig, "ekf_predict.c": trig,
        "odo_step_segment.s": trig + 0.5 * 2.0 ** (t - a), "odo_step_segment.c": trig + 0.5 * 2.0 ** (t - a),
        "ekf_predict.a13": 0.5 + fwd * trig, "ekf_predict.a23": 0.5 + fwd * trig,
        "turn_radius_m.r": 0.5 + 0.5 * inv_mu_g * 2.0 ** (pq - sp),
    }


def test_single_rounding_sites_stay_within_their_budget(replay, fw_observe):
    over = {k: (replay["sites"][k]["max_lsb"], b) for k, b in budgets(fw_observe).items()
            if replay["sites"][k]["max_lsb"] > b}
    assert not over, over


def test_a_truncating_shift_is_seen(fw_observe, tmp_path_factory):
    """Seeded: sensor_mm_to_m truncates instead of rounding (an arithmetic shift of a positive
    product): its error reaches past the 0.5 LSB budget."""
    from fuzz.mutant import build_mutant

    bad = build_mutant(fw_observe, "sensors.c", "iq_narrow(fx_round_shift64((int64_t)mm * K_M_PER_MM, 24))",
                       "iq_narrow(((int64_t)mm * K_M_PER_MM) >> 24)", tmp_path_factory.mktemp("trunc"),
                       tag="mm-truncates", variant="observe")
    r = functions.Replay([], 1, bad)
    for _ in range(SAMPLES):
        r.sensor()
    assert r.err.max["sensor_mm_to_m.m"] > budgets(fw_observe)["sensor_mm_to_m.m"]


def test_configurations_the_replay_cannot_model_are_skipped_with_a_reason():
    """The degree build (models in radians) and a configuration whose ranges leave int32
    (Q_POS=28: no input can be drawn from them) are skipped, and say why."""
    assert "degree" in functions.run(["ANGLE_UNIT=deg"], 1, 0, progress=False)["skipped"]
    assert "do not fit" in functions.run(["Q_POS=28"], 1, 0, progress=False)["skipped"]
