"""Run the radio fuzzer (robust/fuzz_radio.c, built by mk/robust.mk) and summarise the run.

    python -m robust.fuzz_radio --binary build/cfg/<cfg>/robust/fuzz_radio --time 600 \
        --work build/cfg/<cfg>/robust/corpus --report reports/robust/fuzz_radio.json
    python -m robust.fuzz_radio --binary ... --runs 150000 --seed 1 --work /tmp/w   # derandomised
    python -m robust.fuzz_radio --binary ... --replay   # run the corpus and regressions once

The committed seed corpus (fuzz/radio_corpus/) is read, never written: new inputs go to the
work directory.  Crashes, hangs (-timeout) and out-of-memory inputs are written by libFuzzer
to fuzz/radio_corpus/regressions/, where `make test` replays them.  Exit status 0 means no
crash, hang or failed check.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time
from pathlib import Path

TOP = Path(__file__).resolve().parents[1]
CORPUS = TOP / "fuzz" / "radio_corpus"
REGRESSIONS = CORPUS / "regressions"
MAX_LEN = 512       # bytes per input: 25 frames of raw bytes, enough for every decoder state
TIMEOUT_S = 5       # an input taking longer is a hang (the work per byte is constant)
ARTIFACT_KINDS = ("crash-", "timeout-", "oom-", "leak-", "slow-unit-")


def artifacts(d: Path) -> list[Path]:
    return sorted(f for f in d.glob("*") if f.is_file() and f.name.startswith(ARTIFACT_KINDS))


def run(binary: Path, work: Path, *, seconds: int | None = None, runs: int | None = None,
        seed: int = 0, jobs: int = 1, artifact_dir: Path = REGRESSIONS,
        corpus: Path = CORPUS) -> dict[str, object]:
    """One libFuzzer run; returns its summary (executions, coverage, new artifacts)."""
    work.mkdir(parents=True, exist_ok=True)
    artifact_dir.mkdir(parents=True, exist_ok=True)
    before = set(artifacts(artifact_dir))
    cmd = [str(binary), f"-max_len={MAX_LEN}", f"-timeout={TIMEOUT_S}", "-rss_limit_mb=2048",
           f"-seed={seed}", "-print_final_stats=1", f"-artifact_prefix={artifact_dir}/"]
    if seconds is not None:
        cmd.append(f"-max_total_time={seconds}")
    if runs is not None:
        cmd.append(f"-runs={runs}")
    if jobs > 1:
        cmd += [f"-jobs={jobs}", f"-workers={jobs}"]
    cmd += [str(work), str(corpus)]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, errors="replace")
    wall = time.monotonic() - t0
    log = p.stderr
    (work.parent / "fuzz_radio.log").write_text(log)
    new = sorted(set(artifacts(artifact_dir)) - before)
    execs = sum(int(m) for m in re.findall(r"stat::number_of_executed_units:\s*(\d+)", log))
    cov = re.findall(r"#\d+\s+\w+\s+cov: (\d+) ft: (\d+)", log)
    failed = [ln for ln in log.splitlines() if "check failed" in ln or "ERROR:" in ln]
    return {"returncode": p.returncode, "seconds": round(wall, 1), "executions": execs,
            "execs_per_s": round(execs / wall) if wall > 0 else 0,
            "coverage_edges": int(cov[-1][0]) if cov else None,
            "features": int(cov[-1][1]) if cov else None,
            "corpus_inputs": sum(1 for _ in work.glob("*")),
            "new_artifacts": [str(a.relative_to(TOP)) if a.is_relative_to(TOP) else str(a) for a in new],
            "failures": failed[:20], "seed": seed, "max_len": MAX_LEN, "timeout_s": TIMEOUT_S}


def replay(binary: Path, files: list[Path]) -> subprocess.CompletedProcess[str]:
    """Every file run once (libFuzzer's replay mode): exit 0 if none fails."""
    return subprocess.run([str(binary), f"-timeout={TIMEOUT_S}", *map(str, files)],
                          capture_output=True, text=True, errors="replace")


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", type=Path, required=True)
    ap.add_argument("--work", type=Path, default=None, help="corpus the fuzzer may write")
    ap.add_argument("--time", type=int, default=None, help="seconds")
    ap.add_argument("--runs", type=int, default=None, help="executions (derandomised runs)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--report", type=Path, default=None)
    ap.add_argument("--replay", action="store_true", help="run the corpus and regressions once")
    ns = ap.parse_args(argv)
    if ns.replay:
        files = [f for f in CORPUS.glob("*") if f.is_file()] + artifacts(REGRESSIONS)
        p = replay(ns.binary, files)
        print(f"fuzz_radio: replayed {len(files)} inputs: {'ok' if p.returncode == 0 else 'FAILED'}")
        return p.returncode
    if ns.time is None and ns.runs is None:
        ap.error("give --time or --runs")
    work = ns.work or (ns.binary.parent / "corpus")
    print(f"fuzz_radio: {ns.time or '-'} s / {ns.runs or '-'} runs, seed {ns.seed}, "
          f"{ns.jobs} job(s), corpus {CORPUS.relative_to(TOP)} -> {work}", flush=True)
    s = run(ns.binary, work, seconds=ns.time, runs=ns.runs, seed=ns.seed, jobs=ns.jobs)
    # every regression input still passes (a fixed bug stays fixed)
    old = artifacts(REGRESSIONS)
    s["regressions_replayed"] = len(old)
    ok = s["returncode"] == 0 and not s["new_artifacts"]
    if old and replay(ns.binary, old).returncode != 0:
        ok = False
        s["failures"] = [*s["failures"], "a regression input fails"]  # type: ignore[misc]
    s["clean"] = ok
    if ns.report:
        ns.report.parent.mkdir(parents=True, exist_ok=True)
        ns.report.write_text(json.dumps(s, indent=2) + "\n")
    print(f"fuzz_radio: {s['executions']} executions in {s['seconds']} s "
          f"({s['execs_per_s']}/s), coverage {s['coverage_edges']} edges, "
          f"{s['corpus_inputs']} corpus inputs, new artifacts: {len(s['new_artifacts'])}"  # type: ignore[arg-type]
          f" -> {'clean' if ok else 'FAILED'}")
    for f in s["failures"]:  # type: ignore[attr-defined]
        print("  ", f)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
