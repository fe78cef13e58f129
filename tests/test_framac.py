"""Frama-C: the ACSL generated from the firmware's contracts, the analyses' results, and a
seeded bug that WP must catch (proofs/frama-c/README.md).

The fast tests (a few seconds each) need only frama-c; the one that runs every analysis is
marked slow (it is quick when make prove has run for this configuration: its stamps hold).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(TOP / "tools"))
import gen_acsl  # noqa: E402
from iqp import config  # noqa: E402

CFG_PAIRS = [p for p in os.environ.get("IQP_TEST_CFG", "").split() if p]
CFG = config.parse_q_overrides(CFG_PAIRS)
CFG_DIR = TOP / "build" / "cfg" / CFG.name
OUT = TOP / "build" / "framac" / CFG.name
EXPECTED = {"frama-c/wp-lemmas", "frama-c/wp-angle", "frama-c/wp-iqmath-div", "frama-c/wp-iqmath-q63",
            "frama-c/wp-iqmath-sin", "frama-c/wp-iqmath-atan", "frama-c/eva-latency", "frama-c/eva-tick"}

pytestmark = pytest.mark.skipif(shutil.which("frama-c") is None, reason="frama-c not installed")


@pytest.fixture(scope="module")
def cfg_inc() -> Path:
    subprocess.run([sys.executable, str(TOP / "tools" / "gen_config.py"), str(CFG_DIR),
                    *CFG.defines()], check=True, capture_output=True)
    return CFG_DIR / "include"


def test_translation_moves_every_clause() -> None:
    text = ("int f(int32_t *p, const int32_t *q, int n)\n"
            "    REQUIRES(VALID(p) && VALID(q) && 0 <= n) /* a comment */\n"
            "    ASSIGNS(*p)\n"
            "    ENSURES(IMPLIES(n > 0, RESULT == *q));\n"
            "int g(int x)\n    ENSURES(RESULT >= x);\n")
    out, n = gen_acsl.translate(text)
    assert n == 2
    assert out.count("\n") == text.count("\n"), "line numbers must be kept"
    first = out.splitlines()[0]
    assert first.startswith("/*@ requires \\separated(p, q); requires VALID(p) && VALID_READ(q)")
    assert "ensures IMPLIES(n > 0, RESULT == *q);" in first and "assigns *p;" in first
    assert first.endswith("int f(int32_t *p, const int32_t *q, int n);")
    assert "assigns \\nothing;" in out.splitlines()[4], "no ASSIGNS: CBMC's empty write set"
    assert "REQUIRES" not in out and "a comment" not in out


def test_generated_acsl_parses(cfg_inc: Path, tmp_path: Path) -> None:
    """Every header's contracts (and iqmath.c's static ones) type-check under frama-c."""
    outdir = tmp_path / "acsl"
    counts = gen_acsl.generate(outdir, [TOP / "firmware" / "src" / "iqmath.c"])
    assert sum(counts.values()) > 50
    for h in (TOP / "firmware" / "include").glob("*.h"):
        gen = outdir / h.name
        assert gen.exists()
        if h.name != "contracts.h":
            assert gen.read_text().count("\n") == h.read_text().count("\n"), h.name
    assert gen_acsl.check(outdir, CFG.defines(), cfg_inc) == 0


def test_a_broken_clause_does_not_parse(cfg_inc: Path, tmp_path: Path) -> None:
    outdir = tmp_path / "acsl"
    gen_acsl.generate(outdir)
    bad = outdir / "bad.h"
    text, _ = gen_acsl.translate("int h(int x)\n    ENSURES(RESULT >= no_such_name);\n")
    bad.write_text('#include "contracts.h"\n' + text)
    unit = tmp_path / "unit.c"
    unit.write_text('#include "bad.h"\n')
    r = gen_acsl.parse(unit, outdir, CFG.defines(), cfg_inc)
    assert r.returncode != 0


SEEDED = r"""
/* angle_normalize with the firmware's contract (angle.h) but without the negative case: C's
 * % keeps the sign of theta, so a negative heading stays negative. */
#include "angle.h"
#include "IQmathLib.h"

angle_t angle_normalize(int32_t theta)
{
    return iq_narrow(theta % ANGLE_TURN);
}
"""


def test_wp_catches_a_seeded_bug(cfg_inc: Path, tmp_path: Path) -> None:
    outdir = tmp_path / "acsl"
    gen_acsl.generate(outdir)
    src = tmp_path / "angle_seeded.c"
    src.write_text(SEEDED)
    report = tmp_path / "wp.json"
    cpp = " ".join(["-DIQP_PROOF_Q", *CFG.defines(), f"-I{outdir}", f"-I{cfg_inc}",
                    f"-I{TOP / 'firmware' / 'src'}"])
    cmd = ["frama-c", "-pp-annot", f"-cpp-extra-args={cpp}", str(src), "-warn-signed-downcast",
           "-inline-calls", "iq_narrow", "-wp", "-wp-rte", "-wp-fct", "angle_normalize",
           "-wp-prover", "z3", "-wp-timeout", "5", "-wp-report-json", str(report)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    props = json.loads(report.read_text())["wp:functions"]["angle_normalize"]
    ens = props["angle_normalize_ensures"]["wp:main"]
    assert ens.get("valid", 0) < ens["total"], "the range postcondition must not be proved"
    assert "Failed" in r.stdout or "Timeout" in r.stdout or "Unknown" in r.stdout


def test_stamp_ignores_output_paths_and_prover_processes() -> None:
    """An analysis reruns when an option that decides its result changes, not when only the
    number of WP prover processes or an output path does (make test runs WP with -wp-par 2
    between make prove runs that use 1)."""
    sys.path.insert(0, str(TOP / "proofs" / "frama-c"))
    import run_framac

    out = OUT / "wp-x"
    base = ["frama-c", "a.c", "-wp", "-wp-timeout", "2", "-wp-session", str(out / "session")]
    one = run_framac.stamp_options(base + ["-wp-par", "1"], OUT)
    assert one == run_framac.stamp_options(base + ["-wp-par", "2"], OUT)
    assert one == ["frama-c", "a.c", "-wp", "-wp-timeout", "2", "-wp-session"]
    assert one != run_framac.stamp_options(["frama-c", "a.c", "-wp", "-wp-timeout", "3", "-wp-session",
                                            str(out / "session"), "-wp-par", "1"], OUT)


@pytest.mark.slow
def test_run_framac_writes_results() -> None:
    """run_framac.py runs every analysis (or reuses their stamps) and writes results.json in
    prove.py's shape, and eva_ranges.json."""
    r = subprocess.run([sys.executable, str(TOP / "proofs" / "frama-c" / "run_framac.py"),
                        "--jobs", "2", *CFG_PAIRS], capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    results = json.loads((OUT / "results.json").read_text())
    assert {x["proof"] for x in results} >= EXPECTED
    for x in results:
        assert x["tool"] == "frama-c" and x["model"] == "lp64"
        assert x["status"] in ("proved", "failed", "timeout")
        for k in ("properties", "failed", "seconds", "coverage", "notes", "counterexamples"):
            assert k in x, (x["proof"], k)
        if x["status"] == "failed":
            assert x["notes"] or x["counterexamples"], "a failure names what failed"
    by = {x["proof"]: x for x in results}
    assert by["frama-c/wp-angle"]["properties"] > 50
    assert by["frama-c/eva-tick"]["alarms"] == 0
    ranges = json.loads((OUT / "eva_ranges.json").read_text())
    names = {x["name"] for x in ranges}
    assert {"state_x_m", "state_theta", "state_p_xx", "out_vl_mps"} <= names
    assert any(x["function"] == "ekf_predict" for x in ranges)
    assert all(isinstance(x["min"], int) and x["min"] <= x["max"] for x in ranges)
