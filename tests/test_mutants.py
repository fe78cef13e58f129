"""Structural checks of the mutation-testing catalogue (mutants/catalogue.toml, docs/mutants.md).

Fast and derandomised: no mutant is run here (that is `make mutants`).  Each mutation must
apply to the current source exactly once and still compile with the host build's flags
(warnings are errors), so that `make mutants` tests the checks and not the compiler; the
catalogue must cover the hazard classes the issue names; the runner's helpers must reject a
mutation that does not match exactly once and find the function a mutation lands in (it
selects the proofs by it).
"""
from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

from mutants.run import Mutant, apply, enclosing_function, host_cc_command, load_catalogue, relevant_proofs

TOP = Path(__file__).resolve().parents[1]
SRC = TOP / "firmware" / "src"
CAT = load_catalogue()


def test_catalogue_is_large_enough_and_ids_are_unique():
    assert len(CAT) >= 30
    ids = [m.id for m in CAT]
    assert len(ids) == len(set(ids))
    for m in CAT:
        assert re.fullmatch(r"[a-z0-9_]+", m.id), m.id
        assert m.hazard and m.description, m.id
        assert (SRC / m.file).exists(), m.file


@pytest.mark.parametrize("m", CAT, ids=[m.id for m in CAT])
def test_mutation_applies_exactly_once(m: Mutant):
    text = (SRC / m.file).read_text()
    assert text.count(m.find) == 1
    mutated = apply(m, text)
    assert mutated != text
    assert len(mutated.splitlines()) == len(text.splitlines())  # one local change, no new lines


def test_apply_rejects_a_mutation_that_does_not_match_once():
    text = (SRC / "angle.c").read_text()
    twice = Mutant("x", "angle.c", "int64_t", "int32_t", "h", "d")  # many occurrences
    absent = Mutant("y", "angle.c", "no such text", "z", "h", "d")
    with pytest.raises(ValueError):
        apply(twice, text)
    with pytest.raises(ValueError):
        apply(absent, text)


HAZARDS = {  # the classes the issue asks for, as regular expressions on `hazard`
    "wrong Q shift": r"wrong Q shift",
    "removed saturation": r"removed saturation",
    "sign flip in the Jacobian": r"sign flip in the Jacobian",
    "sign flip in the Q model": r"sign flip in the Q model",
    "off-by-one in the angle wrap": r"off-by-one in the angle wrap",
    "off-by-one in the sector search": r"off-by-one in the sector search",
    "dropped latency compensation": r"dropped latency compensation",
    "intermediate overflow": r"intermediate overflows",
    "int promotion with a 16-bit int": r"int promotion \(16-bit int only\)",
    "wrong packet field offset": r"wrong packet field offset",
    # issue 13: the new code paths of the fast IQ primitives
    "fast path: rounding test": r"wrong rounding",
    "fast path: table lookup": r"table lookup",
    "fast path: the exact fallback": r"wrong fallback",
}


@pytest.mark.parametrize("name", sorted(HAZARDS))
def test_catalogue_covers_hazard_class(name: str):
    assert any(re.search(HAZARDS[name], m.hazard) for m in CAT), name


def test_int16_promotion_mutants_expect_the_lp32_proof():
    lp32 = [m for m in CAT if "16-bit int only" in m.hazard]
    assert lp32 and all("lp32" in m.expect_killer for m in lp32)


@pytest.mark.parametrize("mid,func", [("radio_field_int16_promotion", "field"),
                                      ("ekf_jacobian_a13_sign", "ekf_jacobian"),
                                      ("vfh_search_skips_behind", "search"),
                                      ("lat_dropped_compensation", "lat_compensate"),
                                      ("cov_propagate_int32_product", "cov_propagate")])
def test_enclosing_function(mid: str, func: str):
    m = next(m for m in CAT if m.id == mid)
    text = (SRC / m.file).read_text()
    assert enclosing_function(text, text.index(m.find)) == func


def test_proof_selection_takes_the_function_own_proof_first():
    m = next(m for m in CAT if m.id == "ekf_jacobian_a13_sign")
    proofs, _ = relevant_proofs(TOP, m, "ekf_jacobian")
    assert proofs and proofs[0][0] == "iq_ranges/ekf_jacobian"
    # a proof that replaces ekf_jacobian by its contract never sees the mutated body
    names = {p for p, _, _ in proofs}
    assert "iq_ranges/ekf_predict" not in names
    assert not any(p.startswith("negative/") for p in names)


def test_every_mutant_compiles_with_the_host_flags(fw, tmp_path):
    """A mutant that does not compile would be 'stillborn': no evidence about any check."""
    failures = []
    cmds: dict[str, list[str]] = {}
    for m in CAT:
        src = tmp_path / m.file
        src.write_text(apply(m, (SRC / m.file).read_text()))
        argv = cmds.setdefault(m.file, host_cc_command(m.file)) + [f"-I{SRC}", "-fsyntax-only", str(src)]
        r = subprocess.run(argv, capture_output=True, text=True)
        if r.returncode != 0:
            failures.append(f"{m.id}: {r.stderr.strip()[:300]}")
    assert not failures, "\n".join(failures)


def test_proof_verdict_of_a_mutant():
    """The one proof step of both runners (mutants/run.py, mech.py): proved passes, a timeout
    is inconclusive and never a kill, a failure kills only if the original proves."""
    from mutants.run import proof_verdict

    class Base:
        def __init__(self, ok: bool) -> None:
            self.ok = ok

        def proof_ok(self, proof, model, pairs):
            return self.ok, "proved" if self.ok else "failed"

    failed = {"status": "failed", "property": "overflow", "file": "/x/ekf.c", "line": 7, "function": "f"}
    assert proof_verdict({"status": "proved"}, Base(True), "g/p", "lp64", ()) == ("pass", "")
    assert proof_verdict({"status": "timeout"}, Base(True), "g/p", "lp64", ()) == ("inconclusive", "timeout")
    assert proof_verdict(failed, Base(True), "g/p", "lp64", ()) == ("fail", "failed: overflow at ekf.c:7 (f)")
    v, d = proof_verdict(failed, Base(False), "g/p", "lp64", ())
    assert v == "not used" and "the original gives 'failed' too" in d
