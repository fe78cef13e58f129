"""The observe build's value probes (firmware/include/observe.h, fuzz/campaign.read_sites):
they change nothing the firmware computes, the report finds a probe for every quantity it
reads from them (report/quantities.probe_sites), and the firmware's own values at those
probes lie inside the contracts of the quantities they belong to.  Three short closed-loop
runs (a goal approach through obstacles, a square drive, wheel-speed commands), 16 worlds
each: about 10-40 s."""
from __future__ import annotations

import pytest

from fuzz import campaign as cp
from report import quantities


SCENARIOS = (cp.Scenario("goto", 5, worlds=16, ticks=1500, obstacles=6),
             cp.Scenario("square", 2, worlds=16, ticks=1500),
             cp.Scenario("wheels", 1, worlds=16, ticks=800))  # wheel-speed commands


@pytest.fixture(scope="module")
def observed(fw_observe, pq):
    """(records of the observe build, its probes) over SCENARIOS."""
    fw_observe.lib.fw_observe_reset()
    recs = [cp.build(sc, fw_observe, pq).run(sc.ticks) for sc in SCENARIOS]
    return recs, cp.read_sites(fw_observe)


def differing_fields(fw_a, fw_b, pq) -> list[str]:
    """The parts of a record (inputs: closed loop, they depend on the outputs; outputs; every
    traced value) that are not bit-identical between two builds over SCENARIOS."""
    out = []
    for sc in SCENARIOS:
        ra, rb = (cp.build(sc, f, pq).run(sc.ticks) for f in (fw_a, fw_b))
        out += [f"{sc.kind}.{k}" for k in ("inputs", "outputs", "traces")
                if getattr(ra, k).tobytes() != getattr(rb, k).tobytes()]
    return out


def test_probes_change_nothing_the_firmware_computes(fw, fw_observe, pq):
    assert differing_fields(fw, fw_observe, pq) == []


def test_a_probe_with_a_side_effect_is_caught(fw, fw_observe, pq, tmp_path_factory):
    """Seeded: a probe whose argument changes the firmware (it runs in the observe build only)."""
    from fuzz.mutant import build_mutant

    bad = build_mutant(fw_observe, "odometry.c", 'OBSERVE("odo_step_segment", "d", d);',
                       'OBSERVE("odo_step_segment", "d", d++);', tmp_path_factory.mktemp("probe"),
                       tag="probe-side-effect", variant="observe")
    assert "square.traces" in differing_fields(fw, bad, pq)


def test_the_host_build_has_no_probes(fw, pq):
    sc = SCENARIOS[1]
    cp.build(sc, fw, pq).run(50)
    assert fw.lib.fw_observe_count() == 0
    assert cp.read_sites(fw) == {}


def test_every_intermediate_of_the_report_has_its_probe(observed):
    """A probe named differently from report/quantities.EVA_OF would leave its row without an
    observed range; each must also have seen values on these runs."""
    _, sites = observed
    missing = [k for k in quantities.probe_sites() if k not in sites]
    assert not missing, f"no probe (or no value) for {missing}"
    assert all(n > 0 for _lo, _hi, n in sites.values())


def test_a_misnamed_probe_is_reported_missing(observed):
    """The check above fails when a probe's name does not match (seeded: one name dropped)."""
    _, sites = observed
    victim = quantities.probe_sites()[0]
    seeded = {k: v for k, v in sites.items() if k != victim}
    assert [k for k in quantities.probe_sites() if k not in seeded] == [victim]


def outside_contracts(sites: dict, fw) -> tuple[int, list[str]]:
    """(how many probes were compared, those whose values leave their quantity's range): for
    each probe that the report reads as a value of a range of ranges.toml
    (quantities.contract_sites)."""
    ints = fw.cfg["ints"]
    sites_of = quantities.contract_sites({name: e["q"] for name, e in fw.cfg["entries"].items()})
    checked, bad = 0, []
    for key, name in ((k, name) for name, ks in sites_of.items() for k in ks):
        if key not in sites:
            continue
        lo, hi, _n = sites[key]
        cmin, cmax = ints[f"{name.upper()}_MIN"], ints[f"{name.upper()}_MAX"]
        checked += 1
        if not cmin <= lo <= hi <= cmax:
            bad.append(f"{key} observed [{lo}, {hi}] outside {name} [{cmin}, {cmax}]")
    return checked, bad


def test_probe_values_lie_in_their_quantities_contracts(observed, fw):
    """Every value the firmware computed at such a probe lies inside the range (the proofs
    say it must)."""
    _, sites = observed
    checked, bad = outside_contracts(sites, fw)
    assert not bad
    assert checked >= 30, checked


def test_a_value_beyond_its_contract_is_reported(observed, fw):
    """Seeded: the Jacobian's probe one LSB beyond JACOBIAN_MAX."""
    _, sites = observed
    lo, _hi, n = sites["ekf_predict.a13"]
    seeded = dict(sites, **{"ekf_predict.a13": (lo, fw.cfg["ints"]["JACOBIAN_MAX"] + 1, n)})
    _, bad = outside_contracts(seeded, fw)
    assert len(bad) == 1 and bad[0].startswith("ekf_predict.a13"), bad


def test_derived_intervals_of_the_intermediates_hold_what_the_firmware_computed(observed, fw):
    """report/derive.py's interval of each intermediate without a range of its own (derived
    from the input contracts by the equation it computes) contains every value the firmware
    computed there: two independent sources agree.  Slack: one LSB of the firmware's
    rounding."""
    from iqp import config
    from reference.params import from_cfg
    from report.derive import derive_all

    _, sites = observed
    cfg = config.parse_q_overrides([f"{k}={v}" for k, v in fw.cfg["q"].items()] +
                                   (["ANGLE_UNIT=deg"] if fw.cfg["angle_deg"] else []))
    derived = derive_all(from_cfg(cfg, quantized=False))
    checked = 0
    for (func, var), (name, q_spec, *_rest) in quantities.EVA_OF.items():
        key = f"{func}.{var}"
        if name is not None or key not in derived or key not in sites:
            continue
        (lo, hi), _how = derived[key]
        scale = 2.0 ** -cfg.bits(q_spec)
        vlo, vhi = sites[key][0] * scale, sites[key][1] * scale
        assert float(lo) - scale <= vlo and vhi <= float(hi) + scale, (key, (vlo, vhi), (float(lo), float(hi)))
        checked += 1
    assert checked >= 10, checked
