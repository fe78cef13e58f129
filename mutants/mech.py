"""make mutants SAMPLE= / CHANGED= / SHARD=: mechanical mutation testing (docs/mutants.md).

    python -m mutants.mech [--sample N --seed S | --changed REF] [--shard i/N] [--jobs J]
    python -m mutants.mech --merge [PART ...]          the parts of a sharded run in one report

Every mutant of mutants/generate.py is compiled (mutants/tce.py: stillborn, equivalent and
duplicate mutants are dropped and counted); the rest, or a uniform sample of them, or those on
the lines changed since a git ref, or one shard, go through the staged runner, each in a
worker copy of the tree, stopping at the first check that kills it:

    tests    the tests that execute the mutated line (mutants/covmap.py: a line-to-test map
             from one coverage run of the suite), cheapest first, pytest -x; a failing test is
             rerun at once and counts only if it fails again (mutants/killplugin.py)
    proofs   the CBMC proofs whose function reaches the mutated function (LP64 and LP32), the
             function's own first, within a per-mutant budget
    fuzz     the bounded differential campaign, if the coverage run's campaign reached the line
    radio    the libFuzzer radio harness, for radio.c and control.c

Results are cached in build/mutants/mech/ by mutant and the hash of firmware/ and proofs/
(a change to the tests keeps a kill; --rerun reruns the rest).  A survivor must be answered
in mutants/reviewed.toml: equivalent (with the argument) or killed by a named new check; the
run fails while one is not.  reports/mutants-mech.json and reports/mutants.html are written.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import json
import math
import os
import random
import re
import resource
import shutil
import statistics
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
import tomllib
from pathlib import Path
from typing import Any

from mutants import covmap, generate, tce
from mutants.generate import MechMutant
from mutants.run import (PY, SOURCE_HASHED, TOP, Baseline, call_graph, copy_tree, env_for, main_tree_proof_result,
                         make_vars, proof_dirs, proof_name, proof_verdict, reaches, run_fuzz, run_proof,
                         run_radio_fuzz, sh, tree_hash)

RUNNER_VERSION = 1
TARGET = 0.90  # lower bound of the 95 % interval of the kill rate
Z95 = 1.959963984540054
CACHE = Path(os.environ.get("IQP_MUTANTS_CACHE", str(TOP / "build" / "mutants")))
REVIEWED = TOP / "mutants" / "reviewed.toml"
RECORD = TOP / "mutants" / "sample_run.json"
REPORT = TOP / "reports" / "mutants-mech.json"
HTML = TOP / "reports" / "mutants.html"
SHARDS = TOP / "reports" / "mutants-mech" / "shards"
FUZZ_SECONDS = 20.0
PROOF_BUDGET_S = 300.0
RADIO_FILES = ("src/radio.c", "src/control.c")
PROOF_GROUPS_SKIPPED = ("negative",)


# ---- statistics ---------------------------------------------------------------------------------

def wilson(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion k/n (95 % for the default z).  Unlike the
    normal approximation it stays inside [0, 1] and keeps its coverage near k = n, where a kill
    rate of a good harness lies."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def parse_shard(spec: str | None) -> tuple[int, int] | None:
    if not spec:
        return None
    m = re.fullmatch(r"(\d+)/(\d+)", spec.strip())
    if not m:
        raise SystemExit(f"SHARD={spec!r}: expected i/N, e.g. SHARD=2/4")
    i, n = int(m.group(1)), int(m.group(2))
    if not (n >= 1 and 1 <= i <= n):
        raise SystemExit(f"SHARD={spec}: i must lie in 1..N")
    return i, n


def shard_of(mid: str, n: int) -> int:
    """1..n: a deterministic part of a mutant id (the same on every machine)."""
    import hashlib
    return int(hashlib.sha256(mid.encode()).hexdigest()[:8], 16) % n + 1


def changed_lines(ref: str, root: Path = TOP) -> dict[str, set[int]]:
    """firmware-relative source -> the lines of the working tree changed since ref (a pure
    deletion marks the lines on both sides of it)."""
    p = subprocess.run(["git", "-C", str(root), "diff", "-U0", "--no-color", ref, "--", "firmware"],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"CHANGED={ref}: git diff failed: {p.stderr.strip()}")
    out: dict[str, set[int]] = {}
    cur = ""
    for line in p.stdout.splitlines():
        if line.startswith("+++ "):
            path = line[4:].strip()
            cur = path[len("b/firmware/"):] if path.startswith("b/firmware/") else ""
        elif line.startswith("@@") and cur:
            m = re.match(r"@@ -\d+(?:,\d+)? \+(\d+)(?:,(\d+))? @@", line)
            if m:
                a, n = int(m.group(1)), int(m.group(2) or "1")
                out.setdefault(cur, set()).update(range(a, a + n) if n else (a, a + 1))
    return out


# ---- the reviewed list --------------------------------------------------------------------------

@dataclasses.dataclass
class Review:
    id: str
    answer: str          # "equivalent" | "killed"
    diff: str = ""
    argument: str = ""
    killer: str = ""


def load_reviewed(path: Path = REVIEWED) -> dict[str, Review]:
    if not path.exists():
        return {}
    data = tomllib.loads(path.read_text())
    out = {}
    for e in data.get("mutant", []):
        r = Review(**e)
        if r.answer not in ("equivalent", "killed"):
            raise SystemExit(f"{path.name}: {r.id}: answer must be 'equivalent' or 'killed'")
        out[r.id] = r
    return out


# ---- worker trees -------------------------------------------------------------------------------

@dataclasses.dataclass
class Build:
    pairs: tuple[str, ...]
    variant: str
    cfg_dir: Path = Path()
    cc: list[str] = dataclasses.field(default_factory=list)    # compile command up to "-c"
    so_cmd: list[str] = dataclasses.field(default_factory=list)  # libfirmware.so link, if built


def config_pairs(cfg: dict[str, Any]) -> tuple[str, ...]:
    """The make words that select a configuration, from its config.json."""
    q = [f"{k}={v}" for k, v in sorted(cfg["q"].items())]
    return tuple(q + ["ANGLE_UNIT=" + ("deg" if cfg["angle_deg"] else "rad"),
                      "ODO_MODEL=" + ("arc" if cfg["odo_arc"] else "segment"),
                      "ODO_PARAMS=" + ("nominal" if cfg["odo_nominal"] else "calibrated")])


class WorkTree:
    """A copy of the tree with every (configuration, variant) the tests load built once.  A
    mutant is applied in place and only what it changes is rebuilt: for a .c source its object
    in each build, the archive, libfirmware.so and the binding's extension (relinked from the
    wrapper object cffi left; san is rebuilt through make, its link flags are binding.py's).
    A header mutant rebuilds through make.  Afterwards the source and the pristine artefacts
    are put back, newer than the source, so make rebuilds nothing; anything else built from the
    mutant is older than the restored source and is rebuilt when next needed."""

    def __init__(self, root: Path, builds: list[tuple[tuple[str, ...], str]], log=print):
        self.root, self.log = root, log
        self.builds = [Build(p, v) for p, v in builds]
        self.stash = root.parent / "stash"
        self.ldshared = (sysconfig.get_config_var("LDSHARED") or "cc -shared").split()

    def make(self, *args: str, timeout: float = 1800) -> tuple[int | None, str]:
        return sh(["make", "-s", *args], self.root, timeout=timeout)

    def prepare(self) -> None:
        rc, out = self.make("build", "binding")
        if rc != 0:
            raise SystemExit("mutants: the worker tree does not build:\n" + out[-2000:])
        for b in self.builds:
            rc, out = self.make("binding", f"VARIANT={b.variant}", *b.pairs)
            if rc != 0:
                raise SystemExit(f"mutants: the worker tree does not build {b.variant} {b.pairs}:\n{out[-2000:]}")
            rc, out = self.make("print-cfg-dir", *b.pairs)
            b.cfg_dir = Path(out.split()[-1])
            vdir = b.cfg_dir / b.variant
            src = self.root / "firmware" / "src" / "angle.c"
            rc, out = self.make("-n", "-B", "V=1", str(vdir / "obj" / "angle.o"), *b.pairs)
            line = next(ln for ln in out.splitlines() if f" -c {src} " in ln + " ")
            argv = line.split()
            b.cc = argv[:argv.index("-c")]
            if (vdir / "libfirmware.so").exists():
                rc, out = self.make("-n", "-B", "V=1", str(vdir / "libfirmware.so"), *b.pairs)
                so = [ln for ln in out.splitlines() if " -shared " in ln and "libfirmware.so" in ln]
                b.so_cmd = so[-1].split() if so else []
        self.make("build")  # build/host back to the default configuration

    def artefacts(self, b: Build, rel: str) -> list[Path]:
        if b.variant == "san":
            return []
        vdir = b.cfg_dir / b.variant
        objs = [vdir / "obj" / (Path(rel).stem + ".o")] if rel.endswith(".c") else sorted((vdir / "obj").glob("*.o"))
        bind = sorted((vdir / "bind").glob("*.so")) + sorted((vdir / "bind").glob("*.o")) + [vdir / "bind" / ".built"]
        return [p for p in objs + [vdir / "libfirmware.a", vdir / "libfirmware.so"] + bind if p.exists()]

    def apply(self, m: MechMutant, text: str, only: set[str] | None = None) -> tuple[bool, str]:
        """Writes the mutant and rebuilds the builds named in only ("<config>/<variant>"; None:
        all); (built, error).  Call restore() afterwards.  A build left out is older than the
        mutated source: make rebuilds it if a test loads it."""
        shutil.rmtree(self.stash, ignore_errors=True)
        self.stash.mkdir(parents=True)
        self._saved = []
        chosen = [b for b in self.builds if only is None or f"{b.cfg_dir.name}/{b.variant}" in only]
        for b in chosen:
            for p in self.artefacts(b, m.file):
                dst = self.stash / str(len(self._saved))
                shutil.copy2(p, dst)
                self._saved.append((p, dst))
        path = self.root / "firmware" / m.file
        self._orig = (path, text)
        path.write_text(m.apply(text))
        for b in chosen:
            if b.variant == "san":
                continue  # rebuilt by make when a test loads it (its sources are newer)
            ok, err = self._rebuild(b, m.file)
            if not ok:
                return False, f"{b.variant} {' '.join(b.pairs)}: {err}"
        return True, ""

    def _rebuild(self, b: Build, rel: str) -> tuple[bool, str]:
        vdir = b.cfg_dir / b.variant
        if not rel.endswith(".c"):
            rc, out = self.make("binding", f"VARIANT={b.variant}", *b.pairs)
            return rc == 0, " ".join(ln for ln in out.splitlines() if "error" in ln)[:400]
        src = self.root / "firmware" / rel
        obj = vdir / "obj" / (Path(rel).stem + ".o")
        p = subprocess.run(b.cc + ["-c", str(src), "-o", str(obj)], capture_output=True, text=True)
        if p.returncode != 0:
            return False, " ".join(ln for ln in p.stderr.splitlines() if "error" in ln)[:400]
        subprocess.run(["ar", "rcs", str(vdir / "libfirmware.a"), str(obj)], check=True, capture_output=True)
        if b.so_cmd:
            subprocess.run(b.so_cmd, check=True, capture_output=True, cwd=self.root)
        for so in (vdir / "bind").glob("*.so"):
            wrapper = so.parent / (so.name.split(".")[0] + ".o")
            if wrapper.exists():
                subprocess.run(self.ldshared + [str(wrapper), str(vdir / "libfirmware.a"), "-o", str(so)],
                               check=True, capture_output=True)
        built = vdir / "bind" / ".built"
        if built.exists():
            os.utime(built)
        return True, ""

    def restore(self) -> None:
        path, text = self._orig
        path.write_text(text)
        t = path.stat().st_mtime_ns + 1_000_000
        for p, dst in self._saved:
            shutil.copy2(dst, p)
            os.utime(p, ns=(t, t))
        shutil.rmtree(self.stash, ignore_errors=True)


# ---- proofs -------------------------------------------------------------------------------------

def header_call_graph(root: Path) -> dict[str, set[str]]:
    """call_graph of the sources plus the inline function bodies of the headers."""
    g = call_graph(root / "firmware" / "src")
    for h in sorted((root / "firmware" / "include").glob("*.h")):
        text = h.read_text()
        toks = generate.tokenize(text)
        for b in generate.function_bodies(toks):
            body = text[toks[b.open].start:toks[b.close].end]
            g.setdefault(b.name, set()).update(re.findall(r"\b([A-Za-z_]\w*)\s*\(", body))
    return g


def relevant_proofs(root: Path, m: MechMutant) -> tuple[list[tuple[str, str]], list[str]]:
    """(proof, model) whose function reaches the mutated function (not through one it replaces
    by its contract), its own proof first, then by the main tree's last time; and the ones
    left out (a timeout on the original)."""
    if not m.function:
        return [], []
    graph = header_call_graph(root)
    todo: list[tuple[int, float, str, str]] = []
    skipped: list[str] = []
    base = Path(m.file).name
    for d in proof_dirs(root):
        group, name = d.parent.name, d.name
        if group in PROOF_GROUPS_SKIPPED:
            continue
        v = make_vars(d / "Makefile")
        srcs = (v.get("SOURCES", "") + " " + v.get("INCLUDED_SOURCES", "")).split()
        uses = set(v.get("USES", "").split())
        target = v.get("FUNCTION", "")
        if m.file.endswith(".c") and base not in srcs:
            continue
        if m.function in uses or not reaches(graph, target, m.function, uses):
            continue
        for model in ("lp64", "lp32"):
            hint = main_tree_proof_result(group, name, model)
            if hint and hint.get("status") == "timeout":
                skipped.append(f"{group}/{name}[{model}]: times out on the original")
                continue
            todo.append((0 if target == m.function else 1, float((hint or {}).get("seconds", 60)),
                         f"{group}/{name}", model))
    todo.sort()
    return [(p, mo) for _, _, p, mo in todo], skipped


# ---- one mutant ---------------------------------------------------------------------------------

@dataclasses.dataclass
class Options:
    fuzz_time: float = FUZZ_SECONDS
    proof_budget: float = PROOF_BUDGET_S
    proofs: bool = True


def _events(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    return [json.loads(ln) for ln in path.read_text().splitlines() if ln.strip()]


def run_tests(w: WorkTree, nodes: list[str], expected_s: float) -> tuple[str, str, str, int]:
    """(verdict pass|kill|hang|error, killer node, evidence, tests run)."""
    out = w.root.parent / "kill.jsonl"
    out.unlink(missing_ok=True)
    args = w.root.parent / "nodes.txt"
    args.write_text("\n".join(nodes) + "\n")
    timeout = min(3600.0, 120.0 + 5.0 * expected_s)
    env = env_for(w.root)
    env["IQP_KILL_OUT"] = str(out)
    cmd = [PY, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", "-o", "addopts=", "-p", "mutants.killplugin",
           "--tb=short", f"@{args}"]
    try:
        p = subprocess.run(cmd, cwd=w.root, env=env, capture_output=True, text=True, errors="replace",
                           timeout=timeout)
        rc, text = p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        rc, text = None, ""
    ev = _events(out)
    started = [e["nodeid"] for e in ev if e["event"] == "start"]
    fails = [e for e in ev if e["event"] == "fail"]
    if rc is None:
        last = started[-1] if started else "?"
        return "hang", last, f"timeout after {timeout:.0f} s (expected {expected_s:.0f} s) in {last}", len(started)
    if fails:
        f = fails[0]
        detail = f["detail"]
        if "CalledProcessError" in detail and "'make'" in detail:
            return "error", f["nodeid"], "a build failed: " + detail[-400:], len(started)
        lines = [ln for ln in detail.splitlines() if ln.startswith("E ")]
        return "kill", f["nodeid"], (" ".join(lines[:4]) or detail[-300:])[:500], len(started)
    if rc in (0, 5):
        return "pass", "", "", len(started)
    if rc < 0 and started:  # the test process died of a signal (a trap, a segfault) in a test
        return "crash", started[-1], f"signal {-rc} in {started[-1]}", len(started)
    return "error", "", f"pytest exit {rc}: {text[-500:]}", len(started)


def run_mutant(m: MechMutant, text: str, w: WorkTree, sel: covmap.Selector, base: Baseline, opts: Options,
               config: tuple[str, ...], log) -> dict[str, Any]:
    t0 = time.monotonic()
    stages: list[dict[str, Any]] = []
    res: dict[str, Any] = {"id": m.id, "file": m.file, "line": m.line, "function": m.function, "op": m.op,
                           "diff": m.diff(text), "config": list(config), "stages": stages}

    def stage(check: str, verdict: str, t: float, detail: str = "", **extra: Any) -> None:
        stages.append({"check": check, "verdict": verdict, "seconds": round(time.monotonic() - t, 1),
                       "detail": detail, **extra})

    def done(status: str, killer: str = "", evidence: str = "") -> dict[str, Any]:
        res.update(status=status, killed_by=killer, evidence=evidence, seconds=round(time.monotonic() - t0, 1))
        return res

    nodes, how = sel.select(m, text)
    res["tests_selected"], res["selection"] = len(nodes), how
    t = time.monotonic()
    ok, err = w.apply(m, text, sel.builds_for(nodes))
    try:
        if not ok:
            stage("build", "stillborn", t, err)
            return done("stillborn", "build", err)
        stage("build", "pass", t)
        if nodes:
            t = time.monotonic()
            expected = sum(x["seconds"] for x in sel.tests if x["nodeid"] in set(nodes))
            v, node, ev, n = run_tests(w, nodes, expected + 30.0 * len(sel.unmapped_files))
            stage("tests", v, t, ev, ran=n)
            if v in ("kill", "hang", "crash"):
                return done("killed", {"kill": "test:", "hang": "hang:", "crash": "crash:"}[v] + node, ev)
            if v == "error":
                return done("stillborn" if "build failed" in ev else "error", "", ev)
        else:
            stage("tests", "none", time.monotonic(), "no test executes this line")
        if opts.proofs:
            proofs, skipped = relevant_proofs(w.root, m)
            res["proofs_skipped"] = skipped
            spent = 0.0
            inconclusive = []
            for i, (proof, model) in enumerate(proofs):
                if opts.proof_budget and spent >= opts.proof_budget:
                    rest = [proof_name(p, mo, config) for p, mo in proofs[i:]]
                    res["proofs_not_run"] = rest
                    stage("proofs", "budget", time.monotonic(), f"{len(rest)} proof(s) not run: budget "
                          f"{opts.proof_budget:.0f} s spent")
                    break
                t = time.monotonic()
                r = run_proof(w.root, proof, model, config)
                spent += time.monotonic() - t
                name = "proof:" + proof_name(proof, model, config)
                verdict, detail = proof_verdict(r, base, proof, model, config)
                stage(name, verdict, t, detail)
                if verdict == "inconclusive":
                    inconclusive.append(name)
                elif verdict == "fail":
                    return done("killed", name, detail)
            if inconclusive:
                res["inconclusive"] = inconclusive
        if opts.fuzz_time > 0 and sel.fuzz_reaches(m, text):
            t = time.monotonic()
            v, ev = run_fuzz(w.root, opts.fuzz_time)
            if v != "pass" and not base.fuzz_ok():
                stage("fuzz", "not used", t, "the campaign fails on the original too")
            else:
                stage("fuzz", v, t, ev)
                if v != "pass":
                    return done("killed", "fuzz:differential", ev)
        if m.file in RADIO_FILES:
            t = time.monotonic()
            v, ev = run_radio_fuzz(w.root, w.root.parent)
            if v == "fail" and not base.radio_ok():
                stage("radio-fuzz", "not used", t, "the radio fuzzer fails on the original too")
            else:
                stage("radio-fuzz", v, t, ev)
                if v == "fail":
                    return done("killed", "fuzz:radio", ev)
        return done("survived", "", "no check failed" + ("; proofs timed out: " + ", ".join(res["inconclusive"])
                                                         if res.get("inconclusive") else ""))
    finally:
        w.restore()


def verify_killers(reviews: list[Review], work: Path, log=print) -> dict[str, str]:
    """For each review answered "killed": its killer fails on the mutant (in a worker copy of
    the tree, default host build).  id -> "" when it does, else what happened."""
    by_id = {m.id: m for m in generate.generate(TOP)}
    wt = WorkTree(copy_tree(work / "verify" / "tree"), [((), "host")], log)
    wt.prepare()
    out: dict[str, str] = {}
    for r in reviews:
        m = by_id.get(r.id)
        if m is None:
            out[r.id] = "no such mutant in the current tree"
            continue
        text = (wt.root / "firmware" / m.file).read_text()
        ok, err = wt.apply(m, text)
        try:
            if not ok:
                out[r.id] = "does not build: " + err
                continue
            v, node, ev, _ = run_tests(wt, [r.killer], 60.0)
            out[r.id] = "" if v in ("kill", "crash", "hang") else f"{r.killer}: {v} {ev[:300]}"
        finally:
            wt.restore()
    return out


# ---- the campaign -------------------------------------------------------------------------------

def cache_key(m: MechMutant, source: str) -> str:
    import hashlib
    blob = json.dumps([RUNNER_VERSION, source, m.id, m.replacement])
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def cache_file(m: MechMutant, source: str) -> Path:
    safe = re.sub(r"[^A-Za-z0-9_.-]", "_", m.id)
    return CACHE / "mech" / f"{safe}-{cache_key(m, source)}.json"


def summarise(rows: list[dict[str, Any]], pop: dict[str, Any], sel: dict[str, Any], reviewed: dict[str, Review],
              wall: float | None, extra: dict[str, Any]) -> dict[str, Any]:
    """The report: population (generation and TCE), the selection, the verdicts, the score."""
    for r in rows:
        rv = reviewed.get(r["id"])
        if r.get("status") == "survived" and rv:
            if rv.answer == "equivalent":
                r["status"] = "equivalent"
                r["argument"] = rv.argument
            else:
                r["review_note"] = f"reviewed as killed by {rv.killer}, but it survived this run"
    count = lambda s: sum(1 for r in rows if r.get("status") == s)  # noqa: E731
    killed, survived = count("killed"), count("survived")
    scored = killed + survived
    lo, hi = wilson(killed, scored)
    secs = [r["seconds"] for r in rows if r.get("status") in ("killed", "survived") and "seconds" in r]
    by_check: dict[str, int] = {}
    for r in rows:
        if r.get("status") == "killed":
            k = r["killed_by"].split(":")[0]
            by_check[k] = by_check.get(k, 0) + 1
    unanswered = [r["id"] for r in rows if r.get("status") == "survived"]
    return {
        "runner_version": RUNNER_VERSION,
        "population": pop,
        "selection": sel,
        "ran": len(rows),
        "killed": killed, "survived": survived, "equivalent_reviewed": count("equivalent"),
        "stillborn_in_a_variant": count("stillborn"), "errors": count("error"), "not_run": count("not run"),
        "score": round(killed / scored, 4) if scored else None,
        "interval95": [round(lo, 4), round(hi, 4)],
        "interval_method": "Wilson score interval, z = 1.96, over killed / (killed + survived)",
        "target_lower_bound": TARGET,
        "meets_target": bool(scored) and lo >= TARGET,
        "median_seconds_per_mutant": round(statistics.median(secs), 1) if secs else None,
        "killed_by_check": dict(sorted(by_check.items())),
        "unanswered_survivors": unanswered,
        "wall_seconds": wall,
        **extra,
        "mutants": rows,
    }


def draw_sample(snapshot: Path, muts: list[MechMutant], work: Path, n: int, seed: int, jobs: int,
                reviewed: dict[str, Review], log=print) -> tuple[list[MechMutant], dict[str, tce.Verdict]]:
    """n mutants drawn uniformly (Random(seed) over the generated mutants in id order) from those
    that compile and whose object code differs from the original's and from every mutant drawn
    before (a TCE class is drawn at most once, by the first of its members the shuffle meets),
    less the reviewed equivalents.  Only the drawn mutants are compiled, in chunks."""
    order = sorted(muts, key=lambda m: m.id)
    random.Random(seed).shuffle(order)
    chosen: list[MechMutant] = []
    verdicts: dict[str, tce.Verdict] = {}
    seen: dict[tuple[str, str, tuple[str, ...]], str] = {}
    i = 0
    while len(chosen) < n and i < len(order):
        chunk = order[i:i + max(32, 2 * (n - len(chosen)))]
        i += len(chunk)
        got = tce.classify(snapshot, chunk, work, jobs=jobs, cache_dir=CACHE / "tce", log=log)
        for m in chunk:
            v = got[m.id]
            if v.status == "duplicate":  # of one earlier in this chunk: that one is the class's
                v = tce.Verdict("unique", v.digest, config=v.config)
            key = (m.file, v.digest, v.config)
            if v.status == "unique" and key in seen:
                v = tce.Verdict("duplicate", v.digest, seen[key], config=v.config)
            elif v.status == "unique":
                seen[key] = m.id
                if len(chosen) < n and not (m.id in reviewed and reviewed[m.id].answer == "equivalent"):
                    chosen.append(m)
            verdicts[m.id] = v
        log(f"mutants: sample: {len(chosen)}/{n} drawn after compiling {len(verdicts)} of {len(order)}")
    return chosen, verdicts


def population(muts: list[MechMutant], verdicts: dict[str, tce.Verdict], reviewed: dict[str, Review]) -> dict[str, Any]:
    c = {s: sum(1 for v in verdicts.values() if v.status == s) for s in ("stillborn", "equivalent", "duplicate", "unique")}
    dead = sum(1 for v in verdicts.values() if v.status == "equivalent" and v.note.startswith("dead"))
    by_op: dict[str, dict[str, int]] = {}
    for m in muts:
        d = by_op.setdefault(m.op, {"generated": 0, "unique": 0})
        d["generated"] += 1
        d["unique"] += verdicts[m.id].status == "unique"
    return {"generated": len(muts), "stillborn": c["stillborn"], "equivalent_tce": c["equivalent"] - dead,
            "dead_code": dead, "duplicates": c["duplicate"], "unique": c["unique"],
            "reviewed_equivalent": sum(1 for r in reviewed.values() if r.answer == "equivalent"),
            "files": sorted({m.file for m in muts}), "by_operator": by_op,
            "left_out": generate.HOST_ONLY}


def write_reports(rep: dict[str, Any], path: Path, html: Path | None) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(rep, indent=1) + "\n")
    tmp.replace(path)
    if html is not None:
        from mutants import html_report
        html.write_text(html_report.render(rep))


def campaign(ns: argparse.Namespace, work: Path) -> int:
    t0 = time.monotonic()
    load0 = os.getloadavg()
    log = lambda s: print(s, flush=True)  # noqa: E731
    snapshot = copy_tree(work / "snapshot")
    tree = tree_hash(snapshot)
    source = tree_hash(snapshot, SOURCE_HASHED)
    reviewed = load_reviewed()
    muts = generate.generate(snapshot)
    texts = {rel: (snapshot / "firmware" / rel).read_text() for rel in {m.file for m in muts}}
    sel_info: dict[str, Any] = {}
    changed = changed_lines(ns.changed) if ns.changed else None
    if changed is not None:
        muts = [m for m in muts if any(ln in changed.get(m.file, set()) for ln in m.lines(texts[m.file]))]
        sel_info["changed_since"] = ns.changed
        sel_info["changed_lines"] = sum(len(v) for v in changed.values())
    if ns.only:  # a subset (development, or one function): compiled and compared among itself
        muts = [m for m in muts if re.search(ns.only, m.id)]
    log(f"mutants: {len(muts)} mechanical mutants generated{' on the changed lines' if changed is not None else ''}; "
        f"tree {tree}")

    # the line-to-test map (a coverage run in parallel with the compilation, if none is stored)
    m_map = covmap.find(CACHE, tree) if ns.map != "fresh" else None
    cov_thread = None
    cov_box: dict[str, Any] = {}
    if m_map is None or (ns.map == "exact" and m_map["tree"] != tree):
        def cover() -> None:
            try:
                cm = covmap.coverage_run(snapshot, work, log, files=ns.map_tests.split() or None)
                covmap.store(cm, CACHE)
                cov_box["map"] = cm
            except BaseException as e:  # noqa: BLE001 - reported below
                cov_box["error"] = e
        cov_thread = threading.Thread(target=cover)
        cov_thread.start()
    tce_jobs = max(1, ns.jobs - 1) if cov_thread else ns.jobs
    drawn: list[MechMutant] | None = None
    if ns.sample and not ns.shard:
        # A sample compiles only what it draws (the whole population is ~10,000 compilations)
        drawn, verdicts = draw_sample(snapshot, muts, work, ns.sample, ns.seed, tce_jobs, reviewed, log)
        classified = [m for m in muts if m.id in verdicts]
        pop = {**population(classified, verdicts, reviewed), "generated": len(muts),
               "classified": len(classified)}
    else:
        verdicts = tce.classify(snapshot, muts, work, jobs=tce_jobs, cache_dir=CACHE / "tce", log=log)
        pop = population(muts, verdicts, reviewed)
    log(f"mutants: TCE: {pop['stillborn']} stillborn, {pop['equivalent_tce']} equivalent, {pop['dead_code']} in dead "
        f"code, {pop['duplicates']} duplicates; {pop['unique']} to score")
    if cov_thread:
        cov_thread.join()
        if "error" in cov_box:
            raise cov_box["error"]
        m_map = cov_box["map"]
    assert m_map is not None
    sel = covmap.Selector(m_map, snapshot)
    sel_info["map"] = {"tree": m_map["tree"], "exact": sel.exact, "made": m_map["made"],
                       "coverage_seconds": m_map["seconds"], "remapped": sel.remapped,
                       "unmapped_test_files": sel.unmapped_files}

    # which mutants: the population less the reviewed equivalents, then sample / shard
    pool = [m for m in muts if m.id in verdicts and verdicts[m.id].status == "unique" and
            not (m.id in reviewed and reviewed[m.id].answer == "equivalent")]
    if drawn is not None:
        pool = drawn
        sel_info.update(sample=ns.sample, seed=ns.seed, population=pop["generated"],
                        population_classified=pop["classified"])
    elif ns.sample:
        order = sorted(pool, key=lambda m: m.id)
        random.Random(ns.seed).shuffle(order)
        pool = order[:ns.sample]
        sel_info.update(sample=ns.sample, seed=ns.seed, population=len(order))
    shard = parse_shard(ns.shard)
    if shard:
        pool = [m for m in pool if shard_of(m.id, shard[1]) == shard[0]]
        sel_info["shard"] = list(shard)
    sel_info["mutants"] = len(pool)

    rows: dict[str, dict[str, Any]] = {}
    todo: list[MechMutant] = []
    for m in pool:
        f = cache_file(m, source)
        if f.exists() and not ns.fresh:
            r = json.loads(f.read_text())
            if not (ns.rerun and r.get("status") != "killed"):
                rows[m.id] = {**r, "cached": True}
                continue
        todo.append(m)
    log(f"mutants: {len(pool)} selected, {len(todo)} to run ({len(pool) - len(todo)} cached), {ns.jobs} job(s)")
    extra = {"tree": tree, "sources_hash": source, "jobs": ns.jobs, "fuzz_seconds": ns.fuzz_time,
             "proof_budget_seconds": ns.proof_budget, "load_average_start": [round(x, 2) for x in load0]}
    out_json = shard_path(shard) if shard else Path(ns.report)

    def current(wall: float | None) -> dict[str, Any]:
        ordered = [rows.get(m.id) or {"id": m.id, "file": m.file, "line": m.line, "function": m.function,
                                      "op": m.op, "diff": m.diff(texts[m.file]), "status": "not run"} for m in pool]
        return summarise([dict(r) for r in ordered], pop, sel_info, reviewed, wall, extra)

    if todo:
        # the builds the selected tests execute firmware code in (all, if a test of an unmapped
        # file is among them); the rest are built by make if anything loads them
        need: set[str] | None = set()
        for m in todo:
            b = sel.builds_for(sel.select(m, texts[m.file])[0])
            need = None if b is None or need is None else need | b
        builds = [(tuple(b["pairs"]), b["variant"]) for b in m_map.get("builds", [])
                  if need is None or f"{b['config']}/{b['variant']}" in need]
        base = Baseline(tree, work, snapshot, ns.fuzz_time)
        trees: list[WorkTree] = []
        for j in range(min(ns.jobs, len(todo))):
            wt = WorkTree(copy_tree(work / f"w{j}" / "tree", snapshot), builds, log)
            trees.append(wt)
        log(f"mutants: preparing {len(trees)} worker tree(s) ({len(builds)} builds each) ...")
        with cf.ThreadPoolExecutor(max_workers=len(trees)) as ex:
            list(ex.map(lambda wt: wt.prepare(), trees))
        free: list[WorkTree] = list(trees)
        lock = threading.Lock()
        opts = Options(ns.fuzz_time, ns.proof_budget, not ns.no_proofs)
        # a worker keeps to one file as long as it can (each switch rebuilds nothing extra, but
        # keeps the stash small); the order within is the sample's
        todo.sort(key=lambda m: (m.file, m.start))

        def one(m: MechMutant) -> dict[str, Any]:
            with lock:
                wt = free.pop()
            try:
                return run_mutant(m, texts[m.file], wt, sel, base, opts, verdicts[m.id].config, log)
            finally:
                with lock:
                    free.append(wt)

        done = 0
        with cf.ThreadPoolExecutor(max_workers=len(trees)) as ex:
            futs = {ex.submit(one, m): m for m in todo}
            for fu in cf.as_completed(futs):
                m = futs[fu]
                r = fu.result()
                r["cached"] = False
                rows[m.id] = r
                f = cache_file(m, source)
                f.parent.mkdir(parents=True, exist_ok=True)
                f.write_text(json.dumps(r, indent=1) + "\n")
                done += 1
                log(f"[{done:>4}/{len(todo)}] {m.id:<44} {r['status']:<9} {r.get('killed_by', '')[:60]} "
                    f"({r['seconds']:.0f} s)")
                if done % 10 == 0:
                    write_reports(current(None), out_json, None)
    wall = round(time.monotonic() - t0, 1)
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    extra.update(load_average_end=[round(x, 2) for x in os.getloadavg()],
                 cpu_seconds_children=round(ru.ru_utime + ru.ru_stime, 1))
    rep = current(wall if todo else None)
    write_reports(rep, out_json, None if shard else Path(ns.html))
    return finish(rep, out_json, record=ns.record, gate=not ns.changed and not shard)


def shard_path(shard: tuple[int, int]) -> Path:
    return SHARDS / f"part-{shard[0]}-of-{shard[1]}.json"


def finish(rep: dict[str, Any], out: Path, record: bool = False, gate: bool = True) -> int:
    lo, hi = rep["interval95"]
    sc = rep["score"]
    print(f"\nmutants (mechanical): {rep['killed']} killed, {rep['survived']} survived unanswered, "
          f"{rep['equivalent_reviewed']} equivalent (reviewed), {rep['stillborn_in_a_variant']} stillborn in a "
          f"variant, {rep['errors']} errors, {rep['not_run']} not run; score "
          f"{'-' if sc is None else f'{sc:.1%}'} (95 % Wilson {lo:.1%}..{hi:.1%}; target: lower bound >= "
          f"{TARGET:.0%}); median {rep['median_seconds_per_mutant']} s per mutant; wall {rep['wall_seconds']} s "
          f"-> {out.relative_to(TOP) if out.is_relative_to(TOP) else out}")
    for r in rep["mutants"]:
        if r.get("status") == "survived":
            print(f"  SURVIVED {r['id']} ({r['file']}:{r['line']} in {r['function'] or '-'}):"
                  f" {r.get('review_note') or 'not in mutants/reviewed.toml'}")
            print("    " + r["diff"].replace("\n", "\n    "))
        elif r.get("status") == "error":
            print(f"  ERROR {r['id']}: {r.get('evidence', '')[:300]}")
    if record:
        rec = {k: rep[k] for k in ("selection", "killed", "survived", "equivalent_reviewed", "score", "interval95",
                                   "median_seconds_per_mutant", "wall_seconds", "tree")}
        rec["population"] = {k: v for k, v in rep["population"].items() if k not in ("files", "left_out")}
        rec["survivors"] = sorted(r["id"] for r in rep["mutants"] if r.get("status") in ("survived", "equivalent"))
        RECORD.write_text(json.dumps(rec, indent=1) + "\n")
        print(f"  recorded in {RECORD.relative_to(TOP)}")
    bad = rep["unanswered_survivors"] or rep["errors"]
    if gate and rep["not_run"] == 0 and rep["score"] is not None and not rep["meets_target"]:
        bad = True
    return 1 if bad else 0


def merge(parts: list[str], ns: argparse.Namespace) -> int:
    files = [Path(p) for p in parts] if parts else sorted(SHARDS.glob("part-*-of-*.json"))
    if not files:
        raise SystemExit(f"mutants-merge: no parts in {SHARDS.relative_to(TOP)}")
    reps = [json.loads(f.read_text()) for f in files]
    ns_ = {tuple(r["selection"]["shard"])[1] for r in reps}
    trees = {r["sources_hash"] for r in reps}
    if len(ns_) != 1 or len(trees) != 1:
        raise SystemExit(f"mutants-merge: the parts come from different runs (N {sorted(ns_)}, trees {sorted(trees)})")
    n = ns_.pop()
    have = {r["selection"]["shard"][0] for r in reps}
    missing = sorted(set(range(1, n + 1)) - have)
    if missing:
        raise SystemExit(f"mutants-merge: part(s) {missing} of {n} missing")
    rows = [r for rep in sorted(reps, key=lambda x: x["selection"]["shard"][0]) for r in rep["mutants"]]
    sel = {k: v for k, v in reps[0]["selection"].items() if k not in ("shard", "mutants")}
    sel["shards"] = n
    sel["mutants"] = len(rows)
    walls = {str(r["selection"]["shard"][0]): r["wall_seconds"] for r in reps}
    extra = {"tree": reps[0]["tree"], "sources_hash": reps[0]["sources_hash"], "shard_walls": walls}
    rep = summarise(rows, reps[0]["population"], sel, load_reviewed(), max((w or 0) for w in walls.values()), extra)
    write_reports(rep, Path(ns.report), Path(ns.html))
    return finish(rep, Path(ns.report), gate=True)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sample", type=int, default=0, help="a uniform sample of N mutants (SAMPLE=)")
    ap.add_argument("--seed", type=int, default=0, help="the sample's seed (SEED=)")
    ap.add_argument("--changed", default="", help="only the mutants of lines changed since this git ref (CHANGED=)")
    ap.add_argument("--shard", default="", help="i/N: one part of the run (SHARD=)")
    ap.add_argument("--only", default="", help="regular expression on mutant ids")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--fuzz-time", type=float, default=FUZZ_SECONDS)
    ap.add_argument("--proof-budget", type=float, default=PROOF_BUDGET_S, help="seconds of proofs per mutant (0: all)")
    ap.add_argument("--no-proofs", action="store_true")
    ap.add_argument("--map", choices=("auto", "exact", "fresh"), default="auto",
                    help="auto: a stored map, remapped if it is of another tree; exact: only this tree's; fresh: rerun")
    ap.add_argument("--map-tests", default="", help="a coverage run of these test files only (development)")
    ap.add_argument("--fresh", action="store_true", help="ignore cached results")
    ap.add_argument("--rerun", action="store_true", help="rerun cached mutants that were not killed")
    ap.add_argument("--record", action="store_true", help=f"record the run's survivors in {RECORD.relative_to(TOP)}")
    ap.add_argument("--report", default=str(REPORT))
    ap.add_argument("--html", default=str(HTML))
    ap.add_argument("--merge", nargs="*", metavar="PART")
    ns = ap.parse_args(argv)
    if ns.merge is not None:
        return merge(ns.merge, ns)
    work = Path(tempfile.mkdtemp(prefix="iqp-mech-", dir=os.environ.get("MUTANTS_TMP")))
    try:
        return campaign(ns, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
