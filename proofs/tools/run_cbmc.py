#!/usr/bin/env python3
"""Run one CBMC proof and record its verdict (called by proofs/Makefile.common).

    run_cbmc.py --out DIR --timeout S --expect pass|fail --expect-property RE --proof NAME
                --model lp64|lp32 --function F --uses "G H" --cover 0|1 --harness-file H
                --cfg-inc INC -- cbmc ARGS... GOTO

Verdicts (result.json "status"):
  proved             every property holds, the bound is sound (unwinding assertions hold),
                     the proof is not vacuous and every property is reachable
  failed             a property fails (a real counterexample, or an unwinding failure), or a
                     negative proof unexpectedly holds
  expected-failure   a negative proof fails on a property matching --expect-property
  timeout            the solver did not finish within --timeout seconds
  vacuous            no line of the function under proof is reachable (contradictory
                     assumptions), or a property lies on a line never reached and not
                     explained in the proof folder's coverage_gaps.txt

Vacuity: proof_main.c ends the harness with an assertion that must fail (be reachable); if
CBMC proves it, the assumptions contradict and the proof is vacuous (checked in both data
models).  Coverage: a second run (LP64 only: the lines are the same in LP32)
with --cover location (time-limited) lists the reachable lines of the firmware sources under
proof; lines never reached must be explained in coverage_gaps.txt beside the harness
("file.c:/regex/ reason"), or the proof is vacuous.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from iqp import units  # noqa: E402


def run(cmd: list[str], timeout: float) -> tuple[str, float, bool]:
    t0 = time.monotonic()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.stdout, time.monotonic() - t0, False
    except subprocess.TimeoutExpired as e:
        out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        return out, time.monotonic() - t0, True


def parse_json(out: str) -> list[Any]:
    try:
        return json.loads(out)
    except json.JSONDecodeError:
        return []


def results(msgs: list[Any]) -> list[dict[str, Any]]:
    for m in msgs:
        if isinstance(m, dict) and "result" in m:
            return m["result"]
    return []


def goals(msgs: list[Any]) -> list[dict[str, Any]]:
    for m in msgs:
        if isinstance(m, dict) and "goals" in m:
            return m["goals"]
    return []


def is_firmware(loc: dict[str, Any]) -> bool:
    """Lines that count for coverage: the firmware's sources (and mutated copies of them).
    The inline helpers of firmware/include (IQmathLib.h, fxp.h) are generic: their branches
    are covered by their own proof (iq_ranges/iq_inline), not by every caller's."""
    f = loc.get("file", "")
    return "/firmware/src/" in f or f.startswith("firmware/src/") or "/src/" in f and f.endswith(".c")


def counterexample(prop: dict[str, Any], cfg: dict[str, Any]) -> dict[str, Any]:
    """The failing expression and the values that lead there, in physical units."""
    loc = prop.get("sourceLocation", {})
    values: dict[str, str] = {}
    for step in prop.get("trace", []):
        if step.get("stepType") != "assignment" or step.get("hidden"):
            continue
        lhs = step.get("lhs", "")
        last = lhs.split(".")[-1].split("->")[-1]
        if (lhs.startswith(("__CPROVER", "__ptr_pred")) or "return_value" in lhs or "#" in lhs
                or last.startswith(("$", "__")) or last in ("is_writable",)):
            continue
        v = step.get("value", {})
        data = v.get("data")
        if data is None or not re.fullmatch(r"-?\d+", str(data)):
            continue
        phys = units.physical(lhs, int(data), cfg)
        values[lhs] = f"{data}" + (f" = {phys}" if phys else "")
    # the last assignments matter most: keep the final value of each name, at most 40
    items = list(values.items())[-40:]
    return {"property": prop.get("property"), "description": prop.get("description"),
            "file": loc.get("file"), "line": loc.get("line"), "function": loc.get("function"),
            "values": dict(items)}


def _expand(spec: str) -> list[int]:
    """'12,13,15-17' -> [12, 13, 15, 16, 17]"""
    out: list[int] = []
    for part in spec.split(","):
        if "-" in part:
            a, b = part.split("-", 1)
            out.extend(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def load_gaps(harness: Path, top: Path) -> dict[tuple[str, int], str]:
    """coverage_gaps.txt: lines "file.c:/regular expression/ reason" naming source lines that
    the proof cannot reach, and why.  The expression is matched against the source text, so
    the entry survives edits that move the line."""
    gaps: dict[tuple[str, int], str] = {}
    f = harness.parent / "coverage_gaps.txt"
    if f.exists():
        for line in f.read_text().splitlines():
            m = re.match(r"\s*([\w.-]+):/(.+?)/\s+(.*)", line)
            if not m:
                continue
            src = top / "firmware" / "src" / m.group(1)
            hits = [n for n, text in enumerate(src.read_text().splitlines(), 1) if re.search(m.group(2), text)]
            if not hits:
                raise SystemExit(f"coverage_gaps.txt: /{m.group(2)}/ matches no line of {m.group(1)}")
            for n in hits:
                gaps[(m.group(1), n)] = m.group(3)
    return gaps


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    for a in ("out", "expect", "expect-property", "proof", "model", "function", "uses",
              "harness-file", "cfg-inc"):
        ap.add_argument("--" + a, required=a in ("out", "proof"))
    ap.add_argument("--timeout", type=float, default=120)
    ap.add_argument("--cover", default="exact", choices=("exact", "none"))
    ap.add_argument("--cover-timeout", type=float, default=40)
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    ns = ap.parse_args(argv)
    cmd = ns.cmd[1:] if ns.cmd and ns.cmd[0] == "--" else ns.cmd
    out = Path(ns.out)
    cfg = json.loads((Path(ns.cfg_inc).parent / "config.json").read_text())
    # Without --trace first: the reachability check always fails, and its trace (the whole
    # harness, contract machinery included) costs time and tens of MB of JSON for nothing.
    # A negative proof, and a proof with an unexpected failure, runs again with traces so
    # that its counterexamples can be reported.
    traced = ns.expect == "fail"
    stdout, secs, timed_out = run(cmd + ["--json-ui"] + (["--trace"] if traced else []), ns.timeout)
    allprops = results(parse_json(stdout))
    if not traced and not timed_out and any(p.get("status") == "FAILURE" and
                                            "iqp-reachability" not in p.get("description", "")
                                            for p in allprops):
        tstdout, tsecs, ttimeout = run(cmd + ["--json-ui", "--trace"], ns.timeout)
        secs += tsecs
        if not ttimeout and results(parse_json(tstdout)):
            stdout, allprops = tstdout, results(parse_json(tstdout))
    (out / "cbmc.json").write_text(stdout)
    reach = [p for p in allprops if "iqp-reachability" in p.get("description", "")]
    props = [p for p in allprops if p not in reach]
    reachable = bool(reach) and reach[0].get("status") == "FAILURE"
    failed = [p for p in props if p.get("status") == "FAILURE"]
    unwinding = [p for p in failed if "unwind" in (p.get("property", "") + p.get("description", ""))]
    status = "proved"
    notes: list[str] = []
    if timed_out:
        status = "timeout"
        notes.append(f"no verdict within {ns.timeout:.0f} s")
    elif not props:
        status = "failed"
        notes.append("CBMC reported no properties (error?): " + stdout[-500:])
    elif ns.expect == "fail":
        pat = re.compile(ns.expect_property)
        match = [p for p in failed if pat.search(json.dumps({k: p.get(k) for k in ("property", "description", "sourceLocation")}))]
        status = "expected-failure" if match and not unwinding else "failed"
        if not match:
            notes.append("negative proof did not fail as expected")
    elif failed:
        status = "failed"
        if unwinding:
            notes.append("unwinding assertion failed: the loop bound is not sound")
    if status in ("proved", "expected-failure") and not reachable:
        status = "vacuous"
        notes.append("the end of the harness is unreachable: the assumptions contradict")
    cover: dict[str, Any] = {}
    if ns.cover == "none":
        cover = {"method": "reachability only", "reason": "COVER = none in the proof's Makefile"}
    elif ns.model == "lp32":
        # The same source lines as the LP64 run of this proof, which measures their coverage;
        # this run's vacuity rests on its own reachability check.
        cover = {"method": "reachability only", "reason": "line coverage is measured by the LP64 run"}
    if cover == {} and not timed_out and props:
        # --cover location does not combine with the property checks: drop them (and the
        # unwinding assertions) for the coverage run; the bound stays the same.
        # The coverage run also keeps CBMC's own incremental solver (an external one is not
        # incremental, and --cover asks one query per goal) and does not slice.
        ccmd = [a for i, a in enumerate(cmd)
                if not (a.endswith("-check") or a in ("--unwinding-assertions", "--slice-formula",
                                                      "--external-sat-solver")
                        or (i > 0 and cmd[i - 1] == "--external-sat-solver"))]
        cstdout, csecs, ctimeout = run(ccmd + ["--cover", "location", "--json-ui"], ns.cover_timeout)
        (out / "coverage.json").write_text(cstdout)
        gls = [g for g in goals(parse_json(cstdout)) if is_firmware(g.get("sourceLocation", {}))]
        secs += csecs
        lines: dict[tuple[str, int], bool] = {}
        for g in gls:
            loc = g["sourceLocation"]
            sat = g.get("status") == "satisfied"
            # a block goal names the lines it spans: "(lines FILE:FN:12,13,14)"
            spans = re.findall(r"([^\s:(]+):[\w]*:([\d,-]+)", g.get("description", ""))
            keys = [(Path(f).name, int(n)) for f, ns_ in spans for n in _expand(ns_)] or \
                   [(Path(loc["file"]).name, int(loc["line"]))]
            for key in keys:
                if key[0].endswith(".c"):
                    lines[key] = lines.get(key, False) or sat
        covered = sum(1 for v in lines.values() if v)
        gaps = load_gaps(Path(ns.harness_file), Path(__file__).resolve().parents[2])
        unexplained = sorted(k for k, v in lines.items() if not v and k not in gaps)
        cover = {"method": ns.cover, "lines_reachable": covered, "lines_total": len(lines),
                 "percent": round(100.0 * covered / len(lines), 1) if lines else 0.0,
                 "uncovered_explained": sorted(f"{f}:{n} {gaps[(f, n)]}" for (f, n), v in lines.items() if not v and (f, n) in gaps),
                 "uncovered_unexplained": [f"{f}:{n}" for f, n in unexplained]}
        if ctimeout:
            cover = {"method": "reachability only", "timed_out": True}
            notes.append(f"line coverage exceeded {ns.cover_timeout:.0f} s: vacuity rests on the "
                         "reachability check alone")
        elif not gls:
            # no coverage goals at all: the coverage run failed (an error such as too many
            # addressed objects), which must not pass as a measured coverage of 0 lines
            errors = [m.get("messageText", "") for m in parse_json(cstdout)
                      if isinstance(m, dict) and m.get("messageType") == "ERROR"]
            status = "failed"
            notes.append("the coverage run reported no goals: " + ("; ".join(errors)[:400] or cstdout[-400:]))
        elif status == "proved":
            if unexplained:
                status = "vacuous"
                notes.append("unreachable lines without an explanation in coverage_gaps.txt: "
                             + ", ".join(cover["uncovered_unexplained"][:10]))
    res = {"proof": ns.proof, "model": ns.model, "tool": "cbmc", "function": ns.function,
           "uses": (ns.uses or "").split(), "expect": ns.expect, "status": status,
           "properties": len(props), "failed": len(failed), "reachable": reachable,
           "seconds": round(secs, 2),
           "coverage": cover, "notes": notes,
           "counterexamples": [counterexample(p, cfg) for p in failed[:5]]}
    (out / "result.json").write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
