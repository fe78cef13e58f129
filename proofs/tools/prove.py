#!/usr/bin/env python3
"""make prove: every CBMC proof in both data models, Frama-C, and the summary.

    prove.py [--jobs N] [--only RE] [Q_POS=.. Q_COV=.. ANGLE_UNIT=..]

Runs each proof folder (proofs/<group>/<proof>/) in the LP64 and the LP32 data model, in
parallel, through its Makefile (so an unchanged proof is not run again), then checks that
every contract used by replacement has its own enforcement proof and that every harness
calls its function, runs Frama-C (proofs/frama-c/), and writes reports/prove/:
summary.json, junit.xml, summary.sarif, and per proof the CBMC results (and cbmc-viewer
HTML where available).  Exits non-zero on any failure, timeout, unwinding failure, vacuous
proof, or negative proof that passes.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(TOP / "tools"))
from iqp import config  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import report  # noqa: E402  (proofs/tools/report.py)

REPORTS = TOP / "reports" / "prove"
MODELS = ("lp64", "lp32")


def proof_dirs() -> list[Path]:
    return sorted(p.parent for p in TOP.glob("proofs/*/*/Makefile") if (p.parent / "harness.c").exists())


def make_vars(mk: Path) -> dict[str, str]:
    out: dict[str, str] = {}
    for line in mk.read_text().splitlines():
        m = re.match(r"^\s*([A-Z_]+)\s*\??=\s*(.*)$", line)
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


_CFG_LOCK = threading.Lock()
_CFG_DONE: dict[str, tuple[config.QConfig, Path]] = {}


def cfg_for(pairs: list[str]) -> tuple[config.QConfig, Path]:
    """The configuration's generated headers (made once per run and configuration)."""
    cfg = config.parse_q_overrides(pairs)
    with _CFG_LOCK:
        if cfg.name not in _CFG_DONE:
            d = TOP / "build" / "cfg" / cfg.name
            subprocess.run([sys.executable, str(TOP / "tools" / "gen_config.py"), str(d),
                            *cfg.defines()], check=True, env=env())
            _CFG_DONE[cfg.name] = (cfg, d)
        return _CFG_DONE[cfg.name]


def env() -> dict[str, str]:
    e = dict(os.environ)
    e["PYTHONPATH"] = f"{TOP}:{TOP / 'tools'}"
    e["PATH"] = f"{TOP / '.tools' / 'bin'}:{e['PATH']}"
    return e


TIMEOUT_OVERRIDE: list[str] = []


def run_proof(pdir: Path, model: str, base_pairs: list[str]) -> dict[str, Any]:
    v = make_vars(pdir / "Makefile")
    pairs = base_pairs + v.get("PROOF_CFG", "").split()
    cfg, cdir = cfg_for(pairs)
    group = pdir.parent.name
    out = cdir / "proofs" / group / pdir.name / model
    before = (out / "result.json").stat().st_mtime_ns if (out / "result.json").exists() else None
    t0 = time.monotonic()
    r = subprocess.run(["make", "-s", "-C", str(pdir), "result", f"MODEL={model}", f"OUT={out}",
                        f"CFG_INC={cdir / 'include'}", f"CFG_FLAGS={' '.join(cfg.defines())}",
                        f"TOP={TOP}", *TIMEOUT_OVERRIDE], capture_output=True, text=True, env=env())
    wall = time.monotonic() - t0
    res_file = out / "result.json"
    if r.returncode != 0 or not res_file.exists():
        return {"proof": f"{group}/{pdir.name}", "model": model, "tool": "cbmc", "status": "failed",
                "properties": 0, "seconds": round(wall, 2), "coverage": {},
                "notes": ["build failed: " + (r.stdout + r.stderr)[-1500:]], "counterexamples": [],
                "config": cfg.name, "cached": False}
    res = json.loads(res_file.read_text())
    res["proof"] = f"{group}/{pdir.name}"
    res["config"] = cfg.name
    res["cached"] = before is not None and res_file.stat().st_mtime_ns == before  # make ran nothing
    res["dir"] = str(out)
    if not res["cached"] and os.environ.get("IQP_VIEWER", "1") == "1":
        res["viewer"] = report.viewer(res, REPORTS)  # in this worker, beside the other proofs
    return res


def cross_tool_check(results: list[dict[str, Any]], partial: bool = False) -> None:
    """What Frama-C leaves to CBMC must be proved by CBMC in this run: the ENSURES_BITS clauses
    WP takes as hypotheses (by each function's enforcement proof) and the relational conjuncts
    of FW_OK that Eva cannot represent (by iq_ranges/fw_tick).  Otherwise the analysis fails."""
    cbmc_ok: dict[str, set[str]] = {}
    for r in results:
        if r.get("tool") == "cbmc" and r.get("status") == "proved" and r.get("expect") != "fail":
            cbmc_ok.setdefault(r.get("function") or "", set()).add(r["model"])
    for r in results:
        if r.get("tool") != "frama-c":
            continue
        need = {h.split(":", 1)[0].strip() for h in r.get("hypotheses_by_cbmc", [])}
        if r.get("relational_by_cbmc"):
            need.add("fw_tick")
        missing = sorted(f for f in need if cbmc_ok.get(f, set()) != set(MODELS))
        if missing and partial:
            r.setdefault("notes", []).append("partial run (ONLY=): the CBMC proofs it relies on "
                                             "were not checked here: " + ", ".join(missing))
            continue
        if missing and r["status"] == "proved":
            r["status"] = "failed"
        if missing:
            r.setdefault("notes", []).append(
                "relies on CBMC proofs that did not pass (or did not run) here: " + ", ".join(missing))


def fmt_row(r: dict[str, Any]) -> str:
    cov = r.get("coverage") or {}
    c = (" reach" if cov.get("method") == "reachability only"
         else f"{cov.get('percent', 0):5.1f}%" if cov else "    - ")
    return (f"{r['proof']:<40} {r['model']:<5} {r['tool']:<7} {r['status']:<17} "
            f"{r.get('properties', 0):>6} {c} {r.get('seconds', 0):>8.1f}")


def config_check(pairs: list[str]) -> list[dict[str, Any]]:
    """A failed result when a constant or range end of the configuration does not fit its C
    type (iqp.config.resolve): every contract over such a range holds for any word (a gain
    range beyond int32 is no bound on an int32 gain), so whatever CBMC says is vacuous there."""
    problems = config.resolve(config.parse_q_overrides(pairs)).problems
    if not problems:
        return []
    return [{"proof": "config/constants_fit", "model": "-", "tool": "config", "status": "failed",
             "properties": len(problems), "seconds": 0, "coverage": {}, "cached": False,
             "notes": ["constants that do not fit make the contracts over them vacuous"] + problems,
             "counterexamples": [{"description": "constants that do not fit their C type",
                                  "values": dict(p.split(" = ", 1) for p in problems)}]}]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--only", default="")
    ap.add_argument("--no-framac", action="store_true")
    ap.add_argument("--timeout", type=int, help="override every proof's time limit (measuring)")
    ap.add_argument("--summary", type=Path, default=REPORTS / "summary.json",
                    help="where to write summary.json (and its reports beside it); "
                         "the what-if sweep of make report uses its own")
    ap.add_argument("pairs", nargs="*")
    ns = ap.parse_args(argv)
    pairs = config.cli_pairs(ns.pairs)
    if ns.timeout:
        TIMEOUT_OVERRIDE.append(f"TIMEOUT={ns.timeout}")
    dirs = [d for d in proof_dirs() if re.search(ns.only, f"{d.parent.name}/{d.name}")]
    # the heavy proofs first (those that need more objects or skip line coverage), so that no
    # long proof starts last and runs alone
    heavy = {d: int(any(k in (d / "Makefile").read_text() for k in ("OBJECT_BITS", "COVER = none",
                                                                   "LOOP_CONTRACTS"))) for d in dirs}
    tasks = sorted(((d, m) for d in dirs for m in MODELS), key=lambda t: -heavy[t[0]])
    print(f"prove: {len(dirs)} proofs x {len(MODELS)} data models, {ns.jobs} jobs "
          f"(configuration {config.parse_q_overrides(pairs).name})", flush=True)
    t0 = time.monotonic()
    results: list[dict[str, Any]] = []
    want_framac = not ns.no_framac and (not ns.only or re.search(ns.only, "frama-c"))
    with cf.ThreadPoolExecutor(max_workers=ns.jobs) as ex:
        # Frama-C first, in one of the workers, so that it runs beside the CBMC proofs
        # (--jobs 1: one analysis and one prover process at a time, in its one worker)
        fr_fut = ex.submit(subprocess.run, [sys.executable, str(TOP / "proofs" / "frama-c" / "run_framac.py"),
                                            "--jobs", "1", *pairs], capture_output=True, text=True, env=env()) \
            if want_framac else None
        futs = {ex.submit(run_proof, d, m, pairs): (d, m) for d, m in tasks}
        for i, f in enumerate(cf.as_completed(futs), 1):
            r = f.result()
            results.append(r)
            print(f"[{i:>3}/{len(tasks)}] {fmt_row(r)}{'  (cached)' if r.get('cached') else ''}", flush=True)
    checks = subprocess.run([sys.executable, str(TOP / "proofs" / "tools" / "check_proofs.py")],
                            capture_output=True, text=True, env=env())
    if fr_fut is not None:
        fr = fr_fut.result()
        print(fr.stdout, end="")
        fres = TOP / "build" / "framac" / config.parse_q_overrides(pairs).name / "results.json"
        if fres.exists():
            results.extend(json.loads(fres.read_text()))
        elif fr.returncode != 0:
            results.append({"proof": "frama-c", "model": "lp64", "tool": "frama-c", "status": "failed",
                            "properties": 0, "seconds": 0, "coverage": {}, "notes": [fr.stderr[-1500:]],
                            "counterexamples": []})
    cross_tool_check(results, partial=bool(ns.only))
    results += config_check(pairs)
    wall = time.monotonic() - t0
    results.sort(key=lambda r: (r["proof"], r["model"], r["tool"]))
    ok_status = {"proved", "expected-failure"}
    bad = [r for r in results if r["status"] not in ok_status]
    ns.summary.parent.mkdir(parents=True, exist_ok=True)
    summary = {"configuration": config.parse_q_overrides(pairs).name, "wall_seconds": round(wall, 1),
               "proofs": results, "check_proofs": {"ok": checks.returncode == 0, "output": checks.stdout},
               "ok": not bad and checks.returncode == 0}
    ns.summary.write_text(json.dumps(summary, indent=1) + "\n")
    # The last whole cold run (every CBMC proof ran) and unchanged rerun (none ran) of this
    # configuration, for make bench: build/cfg/<config>/prove-{cold,rerun}.json.
    cbmc = [r for r in results if r.get("tool") == "cbmc"]
    if not ns.only and cbmc:
        kind = "cold" if not any(r.get("cached") for r in cbmc) else (
            "rerun" if all(r.get("cached") for r in cbmc) else "")
        if kind:
            (TOP / "build" / "cfg" / summary["configuration"] / f"prove-{kind}.json").write_text(
                json.dumps(summary, indent=1) + "\n")
    subprocess.run([sys.executable, str(TOP / "proofs" / "tools" / "report.py"), str(ns.summary)],
                   env=env())
    print()
    print(f"{'proof':<40} {'model':<5} {'tool':<7} {'result':<17} {'props':>6} {'cover':>6} {'seconds':>8}")
    for r in results:
        print(fmt_row(r))
    print(checks.stdout, end="")
    for r in bad:
        print(f"\nFAILED {r['proof']} [{r['model']}, {r['tool']}]: {r['status']}")
        for n in r.get("notes", []):
            print(f"  {n}")
        for ce in r.get("counterexamples", [])[:2]:
            where = f" at {ce.get('file')}:{ce.get('line')} ({ce.get('function')})" if ce.get("file") else ""
            print(f"  {ce.get('description')}{where}")
            for k, v in list(ce.get("values", {}).items())[-12:]:
                print(f"    {k} = {v}")
    neg = [r for r in results if r.get("expect") == "fail" and r["status"] == "expected-failure"]
    for r in neg:
        ce = (r.get("counterexamples") or [{}])[0]
        print(f"\nnegative proof {r['proof']} [{r['model']}] fails as it must: {ce.get('description')} "
              f"at {Path(str(ce.get('file'))).name}:{ce.get('line')}")
        for k, v in list(ce.get("values", {}).items())[-6:]:
            print(f"    {k} = {v}")
    print(f"\nprove: {len(results) - len(bad)} of {len(results)} as expected, wall {wall:.0f} s; "
          f"reports in {ns.summary.parent}/")
    return 0 if summary["ok"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
