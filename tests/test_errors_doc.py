"""docs/errors.md (tools/errors.py, `make errors`) is current in structure.

Not a re-measurement: a tiny run of every module (one drawn input each, plus the fixed edge
grids) gives the outputs the table must have; the checked-in doc must have a section per
module and a row per output, with counts, a consistent ratio column and no row beyond its
tolerance that the Findings section fails to name.  The structural check is shown to catch a
deleted row and a stale configuration line (the negative tests at the end).
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

import errors as E

TOP = Path(__file__).resolve().parents[1]
DOC = TOP / "docs" / "errors.md"


@pytest.fixture(scope="module")
def expected(fw) -> set[tuple[str, str]]:
    table = E.collect(fw, scale=1e-9)
    return set(table.rows)


def problems(text: str, expected: set[tuple[str, str]], cfg_name: str) -> list[str]:
    out = []
    if f"Configuration: `{cfg_name}`" not in text:
        out.append(f"the doc is not of the configuration {cfg_name}")
    doc = E.parse_doc(text)
    for m in E.MODULES:
        if m.name not in doc:
            out.append(f"no section '{m.name}'")
        elif not (TOP / "tests" / f"{m.test}.py").exists():
            out.append(f"{m.name}: tests/{m.test}.py does not exist")
    for module, name in sorted(expected):
        cells = doc.get(module, {}).get(name.replace("|", "\\|"))
        if cells is None:
            out.append(f"{module}: no row '{name}'")
            continue
        if len(cells) != 9 or not cells[2].isdigit() or int(cells[2]) < 1:
            out.append(f"{module}: row '{name}' malformed: {cells}")
            continue
        ratio = cells[8].strip("*")
        if ratio == "—":  # a measured-only row (no bound asserted): its tolerance cell says so
            if cells[6] != "— (measured)":
                out.append(f"{module}: row '{name}' has no ratio but a tolerance {cells[6]}")
            continue
        if ratio not in ("exact",) and not ratio.endswith("mismatches"):
            r = float(ratio)
            if r > 1 and name not in text.split("## Findings", 1)[-1]:
                out.append(f"{module}: '{name}' beyond its tolerance but not in the Findings")
    return out


def test_doc_exists_and_names_its_configuration():
    assert DOC.exists(), "docs/errors.md missing: run `make errors`"
    assert (TOP / "docs" / "img" / "errors_ratio.png").exists()


def test_doc_has_every_module_and_output(fw, expected):
    bad = problems(DOC.read_text(), expected, fw.cfg["name"])
    assert not bad, "docs/errors.md is stale (run `make errors`):\n" + "\n".join(bad)


def test_every_module_of_the_issue_is_in_the_table():
    """The modules the error-table issue names, each with its outputs."""
    names = " ".join(m.name for m in E.MODULES)
    for word in ("segment", "arc", "EKF prediction", "compass", "local vision", "global vision",
                 "latency", "VFH+", "drive", "radio", "angle"):
        assert word in names, word


def test_check_catches_a_deleted_row(fw, expected):
    text = DOC.read_text()
    module, name = next(k for k in sorted(expected) if "|" not in k[1])
    lines = [ln for ln in text.splitlines() if not ln.startswith(f"| {name} |")]
    assert any(f"no row '{name}'" in p for p in problems("\n".join(lines), expected, fw.cfg["name"]))


def test_check_catches_another_configuration(fw, expected):
    text = re.sub(r"Configuration: `[^`]+`", "Configuration: `angle24-cov28-other`", DOC.read_text())
    assert any("configuration" in p for p in problems(text, expected, fw.cfg["name"]))
