"""The verdict logic of make prove (proofs/tools/run_cbmc.py, check_proofs.py, prove.py): each
seeded fault below makes `make prove` fail, with a message that names it.  They run in a copy
of the source tree (tests/test_proof_cache.py's), with no proof cache, so that every verdict
is computed.
"""
from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from test_proof_cache import _env, _tree

TOP = Path(__file__).resolve().parents[1]


def _prove(root: Path, only: str) -> tuple[int, dict, str]:
    p = subprocess.run([sys.executable, str(root / "proofs" / "tools" / "prove.py"), "--jobs", "2",
                        "--no-framac", "--cache", "off", "--only", only], capture_output=True, text=True,
                       env=_env(root, root / "nocache"), cwd=root, timeout=1800)
    return p.returncode, json.loads((root / "reports" / "prove" / "summary.json").read_text()), p.stdout + p.stderr


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, (path, old)
    path.write_text(text.replace(old, new))


@pytest.mark.slow
def test_a_contradictory_requires_is_vacuous(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    _edit(root / "firmware" / "include" / "angle.h", "angle_t angle_normalize(int32_t theta)\n",
          "angle_t angle_normalize(int32_t theta)\n    REQUIRES(theta > 5 && theta < 3)\n")
    rc, s, out = _prove(root, "^angle_wrap/angle_normalize$")
    assert rc == 1, out
    assert [r["status"] for r in s["proofs"]] == ["vacuous", "vacuous"]
    assert "the end of the harness is unreachable: the assumptions contradict" in out


@pytest.mark.slow
def test_an_unsatisfiable_stage_postcondition_is_caught_by_its_reachability_goal(tmp_path: Path) -> None:
    """sensor_compass's postcondition made unsatisfiable when the word is valid: the correction
    stage (COVER = goals) still completes through its other branches, so only the goal after
    the compass fix can show it."""
    root = _tree(tmp_path)
    _edit(root / "firmware" / "include" / "sensors.h", "int sensor_compass(uint16_t raw_decideg, angle_t *z)\n",
          "int sensor_compass(uint16_t raw_decideg, angle_t *z)\n    ENSURES(RESULT != SENSOR_OK)\n")
    # the enforcement proof of sensor_compass now fails too; the stage proof is the point here
    rc, s, out = _prove(root, "^iq_ranges/fw_correct$")
    assert rc == 1, out
    for r in s["proofs"]:
        assert r["status"] == "vacuous", r
        assert any("a compass fix used" in n for n in r["notes"]), r["notes"]


@pytest.mark.slow
def test_a_harness_that_calls_another_function_fails(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    h = root / "proofs" / "angle_wrap" / "angle_normalize" / "harness.c"
    h.write_text(re.sub(r"\bangle_normalize\s*\(", "angle_add(0, ", h.read_text()))
    rc, s, out = _prove(root, "^angle_wrap/angle_normalize$")
    assert rc == 1 and not s["check_proofs"]["ok"], out
    assert "angle_wrap/angle_normalize: harness does not call angle_normalize" in out


@pytest.mark.slow
def test_a_replaced_contract_without_its_own_proof_fails(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    mk = root / "proofs" / "iq_ranges" / "sensor_mm_to_m" / "Makefile"
    mk.write_text(mk.read_text().replace("FUNCTION = sensor_mm_to_m", "FUNCTION = sensor_mm_to_m\nEXPECT = fail"))
    rc, s, out = _prove(root, "^angle_wrap/angle_add$")
    assert rc == 1 and not s["check_proofs"]["ok"], out
    assert "contract of sensor_mm_to_m is used by" in out and "has no enforcement proof" in out


def test_a_deeply_nested_contract_is_still_seen(tmp_path: Path) -> None:
    """The old check_proofs regex allowed three levels of parentheses inside a clause; a
    contract nested deeper was invisible, so a contracted function without a proof passed.
    The one contract parser (gen_acsl.contracts) sees it, and check_proofs names it."""
    root = _tree(tmp_path)
    (root / "firmware" / "include" / "zz_nested.h").write_text(
        "#include <stdint.h>\n#include \"contracts.h\"\n"
        "int32_t zz_nested(int32_t a)\n    REQUIRES(((((((a > 0) && (a < 9))))))) ENSURES(RESULT >= 0);\n")
    p = subprocess.run([sys.executable, str(root / "proofs" / "tools" / "check_proofs.py")],
                       capture_output=True, text=True, env=_env(root, root / "nocache"), timeout=120)
    assert p.returncode == 1
    assert "zz_nested has a contract but no proof" in p.stdout


def test_an_ensures_wp_clause_no_wp_analysis_proves_fails(tmp_path: Path) -> None:
    """An ENSURES_WP clause vanishes for CBMC (contracts.h): unless a WP analysis proves it,
    nothing does.  Seeded: cov_minor_guarded taken out of run_framac's wp-cov analysis."""
    root = _tree(tmp_path)
    _edit(root / "proofs" / "frama-c" / "run_framac.py",
          'WP_COV_FUNCTIONS = ["cov_minor_guarded", "cov_guard_minors"]',
          'WP_COV_FUNCTIONS = ["cov_guard_minors"]')
    p = subprocess.run([sys.executable, str(root / "proofs" / "tools" / "check_proofs.py")],
                       capture_output=True, text=True, env=_env(root, root / "nocache"), timeout=120)
    assert p.returncode == 1, p.stdout
    assert "cov_minor_guarded has ENSURES_WP clauses" in p.stdout and "no WP analysis" in p.stdout


def test_ensures_wp_is_a_wp_goal_and_invisible_to_cbmc(fw) -> None:
    """gen_acsl writes an ENSURES_WP clause as an ACSL ensures named wp_nonlinear (a goal:
    run_framac excludes only cbmc_bitprecise and lemmas), and contracts.h makes it vanish
    under IQP_CBMC (preprocessed cov.h has no trace of the minors' product)."""
    sys.path.insert(0, str(TOP / "tools"))
    import gen_acsl

    src = ("int32_t f(int32_t a)\n    REQUIRES(a >= 0)\n    ENSURES_WP((int64_t)a * a >= 0);\n")
    assert [k for k, _ in gen_acsl.contracts(src, "f.h")[0].clauses] == ["REQUIRES", "ENSURES_WP"]
    out, n = gen_acsl.translate(src, "f.h")
    assert n == 1 and f"ensures {gen_acsl.WP_LABEL}: (int64_t)a * a >= 0;" in out, out
    cpp = subprocess.run(["gcc", "-E", "-P", "-DIQP_CBMC", f"-I{TOP / 'firmware' / 'include'}",
                          f"-I{TOP / 'build' / 'cfg' / fw.cfg['name'] / 'include'}", "-"],
                         input='#include "cov.h"\n', capture_output=True, text=True)
    assert cpp.returncode == 0, cpp.stderr[-2000:]
    proto = cpp.stdout[cpp.stdout.index("cov_minor_guarded"):]
    proto = proto[:proto.index(";")]
    assert "__CPROVER_ensures" in proto and "(int64_t)(pii) * (pjj)" not in proto.replace("\n", " ")


@pytest.mark.slow
def test_a_cbmc_warning_fails_the_proof_unless_allowed(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    h = root / "proofs" / "angle_wrap" / "angle_add" / "harness.c"
    h.write_text(h.read_text().rstrip() + "\n\nvoid iqp_seeded(void) { iqp_undeclared(); }\n")
    rc, s, out = _prove(root, "^angle_wrap/angle_add$")
    assert rc == 1, out
    for r in s["proofs"]:
        assert r["status"] == "failed" and any("CBMC warnings" in n and "iqp_undeclared" in n
                                               for n in r["notes"]), r
    (h.parent / "allowed_warnings.txt").write_text("function 'iqp_undeclared' is not declared  # seeded by the test\n")
    rc, s, out = _prove(root, "^angle_wrap/angle_add$")
    assert rc == 0, out


@pytest.mark.slow
def test_a_negative_proof_must_fail_on_its_named_property(tmp_path: Path) -> None:
    """negative/angle_sum_q28 names the overflowing sum in angle_add; named elsewhere, the
    same failure does not count."""
    root = _tree(tmp_path)
    mk = root / "proofs" / "negative" / "angle_sum_q28" / "Makefile"
    rc, s, out = _prove(root, "^negative/angle_sum_q28$")
    assert rc == 0 and all(r["status"] == "expected-failure" for r in s["proofs"]), out
    mk.write_text(re.sub(r"(?m)^EXPECT_FUNCTION *=.*$", "", mk.read_text()) + "EXPECT_FUNCTION = ^angle_diff$$\n")
    rc, s, out = _prove(root, "^negative/angle_sum_q28$")
    assert rc == 1 and all(r["status"] == "failed" for r in s["proofs"]), out
    assert "did not fail on its named property" in out
