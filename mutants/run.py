"""make mutants: mutation testing of the harness (docs/mutants.md).

    python -m mutants.run [--jobs N] [--only REGEX] [--fresh] [--fuzz-time S]

Every seeded fault of mutants/catalogue.toml is applied to its own copy of the tree (build/,
reports/ and the VCS left out; .venv and .tools linked, not copied) and put through a cascade
of checks, cheapest first, stopping at the first one that kills it:

    build        the host build and binding (a compile error is "stillborn", not a kill)
    tests        the unit tests of the mutated module (pytest, tests/ of the copy)
    proofs       the CBMC proofs whose sources contain the mutated function (both data models,
                 reachability goals only, the proof cache; a timeout is "inconclusive", never a kill)
    tests-rest   the rest of the unit tests
    fuzz         the bounded differential fuzz campaign (fuzz/campaign.py, fixed seed)
    radio-fuzz   the libFuzzer radio harness (radio.c and control.c only, derandomised)

A check counts as a kill only if it passes on the unmutated tree: the baseline (unit tests,
fuzz) is computed once per tree and a failing proof is rerun on the original before it is
believed.  Results are cached in build/mutants/cache/ by (mutation, hash of the tree), and
reports/mutants.json always describes the whole catalogue (a mutant not run yet is "not run").
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import dataclasses
import hashlib
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[1]
CATALOGUE = TOP / "mutants" / "catalogue.toml"
CACHE = TOP / "build" / "mutants"
REPORT = TOP / "reports" / "mutants.json"
RUNNER_VERSION = 2
TARGET = 0.95

# Left out of each copy: outputs, tools, the VCS, caches.
SKIP_NAMES = {"build", ".venv", ".tools", ".git", "reports", ".hypothesis", "__pycache__", ".frama-c",
              ".pytest_cache"}
# A mutant's cached result is keyed by its mutation and the hash of the code it mutates and
# is proved against (SOURCE_HASHED): a change there reruns it.  Changes to the checks (tests,
# fuzzers) keep cached results: a recorded kill stays a kill (its evidence names the check),
# and `--rerun-survivors` (make mutants MUTANTS_RERUN=1) reruns those that were not killed.
# The baselines (checks on the original) are keyed by the whole tree (TREE_HASHED).
# The runner's own logic is versioned by RUNNER_VERSION.
SOURCE_HASHED = ("firmware", "proofs")
TREE_HASHED = ("firmware", "proofs", "tests", "reference", "fuzz", "robust", "tools", "Makefile", "mk",
               "conftest.py", "pytest.ini")

# Unit tests per mutated module: run first.
TESTS_FOR = {
    "angle.c": ["test_angle.py"], "iqmath.c": ["test_iqmath.py"], "ekf.c": ["test_ekf.py"],
    "cov.c": ["test_ekf.py"], "matrix_gen.c": ["test_ekf.py"], "latency.c": ["test_latency.py"],
    "odometry.c": ["test_odometry.py"], "radio.c": ["test_radio.py"],
    "vfh.c": ["test_vfh_identity.py", "test_vfh.py"],
    "drive.c": ["test_drive.py"], "behaviour.c": ["test_drive.py", "test_system.py"],
    "sensors.c": ["test_sensors.py"], "control.c": ["test_system.py"],
}
# Tests that are no evidence against a mutant: why.
NOT_KILLERS = {
    "test_generated.py": "compares generated sources with their generator: it would 'kill' any "
                         "mutant of matrix_gen.c without looking at what the code does",
    "test_bench.py": "benchmarks measure speed, not behaviour",
    "test_framac.py": "Frama-C is part of make prove; its test runs the analysis of the whole "
                      "firmware (minutes), and the CBMC proofs cover the same contracts",
    "test_mutants.py": "this harness's own structural tests",
    "test_vfh_identity_faults.py": "seeds its own faults into vfh.c by text: a mutant that changes "
                                   "the same text fails it for that reason, not for its behaviour",
    "test_mutants_mech.py": "the mechanical mutation tooling's own structural tests",
}
PROOF_GROUPS_SKIPPED = {"negative": "negative proofs run on their own mutated sources and must fail"}
FUZZ_WORLDS = 128
RADIO_RUNS = 200_000
TEST_TIMEOUT_S = 1200


@dataclasses.dataclass
class Mutant:
    id: str
    file: str
    find: str
    replace: str
    hazard: str
    description: str
    expect_killer: str = ""
    equivalent: str = ""
    # further configurations (KEY=VALUE words, e.g. "Q_COV=28") in which the mutated function's
    # proofs also run: a Q-format hazard that only bites where a format has no headroom left
    configs: list[str] = dataclasses.field(default_factory=list)

    def key(self, tree: str) -> str:
        blob = json.dumps([RUNNER_VERSION, tree, self.file, self.find, self.replace])
        return hashlib.sha256(blob.encode()).hexdigest()[:16]


def load_catalogue(path: Path = CATALOGUE) -> list[Mutant]:
    data = tomllib.loads(path.read_text())
    return [Mutant(**m) for m in data["mutant"]]


def apply(m: Mutant, text: str) -> str:
    """text with the mutation applied; it must match exactly once and change the text."""
    n = text.count(m.find)
    if n != 1:
        raise ValueError(f"mutant {m.id}: the text to replace occurs {n} times in {m.file}, not once")
    if m.find == m.replace:
        raise ValueError(f"mutant {m.id}: replacement equals the original")
    return text.replace(m.find, m.replace)


# C function definitions at column 0: "type name(args)" followed by "{" (args without ';').
_FUNC_DEF = re.compile(r"^[A-Za-z_][\w \t\*]*?\b([A-Za-z_]\w*)\s*\(([^;{}]*?)\)\s*\{", re.M)


def enclosing_function(text: str, offset: int) -> str:
    """Name of the C function whose body contains text[offset] (the last definition before)."""
    name = ""
    for mt in _FUNC_DEF.finditer(text):
        if mt.start() > offset:
            break
        name = mt.group(1)
    return name


def tree_hash(root: Path = TOP, parts: tuple[str, ...] = TREE_HASHED) -> str:
    h = hashlib.sha256()
    for rel in parts:
        p = root / rel
        files = [p] if p.is_file() else sorted(f for f in p.rglob("*") if f.is_file()) if p.exists() else []
        for f in files:
            if any(part in SKIP_NAMES for part in f.relative_to(root).parts) or f.suffix == ".pyc":
                continue
            if "failures" in f.relative_to(root).parts and f.relative_to(root).parts[0] == "fuzz":
                continue
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def copy_tree(dst: Path, src: Path = TOP) -> Path:
    """A copy of the working tree src at dst (mtimes kept: make sees the setup stamp as
    current), with .venv and .tools linked to the main tree's."""
    def ignore(d: str, names: list[str]) -> set[str]:
        skip = {n for n in names if n in SKIP_NAMES}
        if Path(d) == src / "fuzz":
            skip |= {"db"}
        return skip
    shutil.copytree(src, dst, ignore=ignore, symlinks=True)
    for link in (".venv", ".tools"):
        (dst / link).symlink_to(TOP / link)
    return dst


def env_for(root: Path) -> dict[str, str]:
    e = {k: v for k, v in os.environ.items()
         if k not in ("MAKEFLAGS", "MAKELEVEL", "MFLAGS", "IQP_TEST_CFG", "PYTEST_ADDOPTS")}
    e["PYTHONPATH"] = f"{root}:{root / 'tools'}"
    e["PATH"] = f"{root / '.tools' / 'bin'}:{e.get('PATH', '/usr/bin:/bin')}"
    e["PYTHONDONTWRITEBYTECODE"] = "1"
    return e


def sh(cmd: list[str], root: Path, timeout: float | None = None,
       extra: dict[str, str] | None = None) -> tuple[int | None, str]:
    """Run cmd in root; (returncode or None on timeout, combined output)."""
    try:
        p = subprocess.run(cmd, cwd=root, env={**env_for(root), **(extra or {})}, capture_output=True, text=True,
                           errors="replace", timeout=timeout)
        return p.returncode, p.stdout + p.stderr
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"") + (e.stderr or b"")
        return None, out.decode(errors="replace") if isinstance(out, bytes) else str(out)


PY = str(TOP / ".venv" / "bin" / "python")


def host_cc_command(source: str, root: Path = TOP) -> list[str]:
    """The host build's own compiler command for firmware/src/<source> (from make -n, so that
    the flags are not restated anywhere else), up to and without its "-c <file> -o <obj>"."""
    cfg_dir = subprocess.run(["make", "-s", "-C", str(root), "print-cfg-dir"], check=True,
                             capture_output=True, text=True, env=env_for(root)).stdout.split()[-1]
    obj = f"{cfg_dir}/host/obj/{Path(source).stem}.o"
    out = subprocess.run(["make", "-s", "-n", "-B", "-C", str(root), "V=1", obj], check=True,
                         capture_output=True, text=True, env=env_for(root)).stdout
    src = root / "firmware" / "src" / source
    line = next(ln for ln in out.splitlines() if f" -c {src} " in ln + " ")
    cmd = shlex.split(line)
    return cmd[:cmd.index("-c")]


# ---- the checks ---------------------------------------------------------------------------------

def unit_tests() -> list[str]:
    return sorted(p.name for p in (TOP / "tests").glob("test_*.py") if p.name not in NOT_KILLERS)


_FAILED = re.compile(r"^(?:FAILED|ERROR) (\S+)", re.M)


def run_pytest(root: Path, files: list[str], deselect: list[str], stop_first: bool,
               nodes: tuple[str, ...] | list[str] = ()) -> tuple[str, str]:
    """('pass' | 'fail' | 'hang', first failing test or output tail)."""
    cmd = [PY, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-o", "addopts=", "-rfE"]
    cmd += ["-x"] if stop_first else []
    cmd += [f"--deselect={d}" for d in deselect]
    cmd += [f"tests/{f}" for f in files] + list(nodes)
    rc, out = sh(cmd, root, timeout=TEST_TIMEOUT_S)
    if rc is None:
        return "hang", f"pytest did not finish in {TEST_TIMEOUT_S} s: " + out[-500:]
    failed = _FAILED.findall(out)
    if rc == 0 or rc == 5:  # 5: nothing collected (all deselected)
        return "pass", ""
    if failed:
        lines = [ln for ln in out.splitlines() if ln.startswith(("FAILED", "ERROR", "E "))]
        return "fail", "; ".join(failed) + " | " + " ".join(lines[:6])[:600]
    return "fail", "pytest exit %s: %s" % (rc, out[-600:])


def proof_dirs(root: Path) -> list[Path]:
    return sorted(p.parent for p in root.glob("proofs/*/*/Makefile") if (p.parent / "harness.c").exists())


def make_vars(mk: Path) -> dict[str, str]:
    out: dict[str, str] = {}
    for line in mk.read_text().splitlines():
        mt = re.match(r"^\s*([A-Z_]+)\s*\??=\s*(.*)$", line)
        if mt:
            out[mt.group(1)] = mt.group(2).strip()
    return out


def main_tree_proof_result(group: str, name: str, model: str) -> dict[str, Any] | None:
    """The main tree's last result of a proof in the default configuration (a hint only: the
    order of the proofs and which ones time out on the original)."""
    sys.path.insert(0, str(TOP / "tools"))
    from iqp import config
    f = TOP / "build" / "cfg" / config.parse_q_overrides([]).name / "proofs" / group / name / model / "result.json"
    try:
        return json.loads(f.read_text())
    except (OSError, json.JSONDecodeError):
        return None


_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")


def call_graph(src_dir: Path) -> dict[str, set[str]]:
    """Function -> identifiers called in its body, over every firmware source (textual: a
    static function of the same name in two files is merged, which only adds proofs)."""
    graph: dict[str, set[str]] = {}
    for f in sorted(src_dir.glob("*.c")):
        text = f.read_text()
        for mt in _FUNC_DEF.finditer(text):
            depth, i = 1, mt.end()
            while depth and i < len(text):
                depth += {"{": 1, "}": -1}.get(text[i], 0)
                i += 1
            graph.setdefault(mt.group(1), set()).update(_CALL.findall(text[mt.end():i]))
    return graph


def reaches(graph: dict[str, set[str]], start: str, target: str, cut: set[str]) -> bool:
    """start's body (or a body it calls, not through a function in cut) calls target.
    Macros are not expanded: a call through a macro is missed (the proof is then not tried)."""
    seen, todo = set(), [start]
    while todo:
        f = todo.pop()
        if f == target:
            return True
        if f in seen or (f in cut and f != start):
            continue
        seen.add(f)
        todo.extend(graph.get(f, ()))
    return False


def relevant_proofs(root: Path, m: Mutant, func: str) -> tuple[list[tuple[str, str, float]], list[str]]:
    """(proof, model, expected seconds) to try, cheapest first, and the ones left out (why).
    A proof is relevant when its sources hold the mutated file and its function reaches the
    mutated function without going through a function it replaces by its contract."""
    graph = call_graph(root / "firmware" / "src")
    todo: list[tuple[int, float, str, str]] = []
    skipped: list[str] = []
    for d in proof_dirs(root):
        group, name = d.parent.name, d.name
        if group in PROOF_GROUPS_SKIPPED:
            continue
        v = make_vars(d / "Makefile")
        srcs = (v.get("SOURCES", "") + " " + v.get("INCLUDED_SOURCES", "")).split()
        uses = set(v.get("USES", "").split())
        target = v.get("FUNCTION", "")
        if m.file not in srcs or func in uses or not reaches(graph, target, func, uses):
            continue
        direct = 0 if target == func else 1
        for model in ("lp64", "lp32"):
            hint = main_tree_proof_result(group, name, model)
            if hint and hint.get("status") == "timeout":
                skipped.append(f"{group}/{name}[{model}]: times out on the original")
                continue
            secs = float(hint.get("seconds", 60)) if hint else 60.0
            todo.append((direct, secs, f"{group}/{name}", model))
    todo.sort()
    return [(p, mo, s) for _, s, p, mo in todo], skipped


# One proof through make prove's own task runner (proofs/tools/prove.py), with its proof cache
# (a verdict whose key is cached is reused: the original's, or a mutant's whose program the
# mutation does not change), with the reachability goals for coverage (COVER=goals: vacuity is
# still decided, without the line-coverage pass) and without the viewer.
_PROOF_SNIPPET = (
    "import json, sys\n"
    "from pathlib import Path\n"
    "sys.path.insert(0, 'proofs/tools')\n"
    "import prove\n"
    "prove.TIMEOUT_OVERRIDE.append('COVER=goals')\n"
    "pdir = Path(sys.argv[1]).resolve()\n"
    "r = prove.run_cbmc_task(prove.Task('cbmc', prove.proof_name(pdir), sys.argv[2], pdir), sys.argv[3:], False)\n"
    "ce = (r.get('counterexamples') or [{}])[0]\n"
    "print('@@RESULT@@' + json.dumps({'status': r.get('status'), 'seconds': r.get('seconds'),\n"
    "      'reused': r.get('reused', False), 'property': ce.get('description'), 'file': ce.get('file'),\n"
    "      'line': ce.get('line'), 'function': ce.get('function'), 'notes': r.get('notes', [])[:2]}))\n"
)
# The proof cache every copy of the tree shares: the main tree's (IQP_PROOF_CACHE if set).
PROOF_CACHE = os.environ.get("IQP_PROOF_CACHE", str(TOP / "build" / "proof-cache"))


def run_proof(root: Path, proof: str, model: str, pairs: tuple[str, ...] = ()) -> dict[str, Any]:
    rc, out = sh([PY, "-c", _PROOF_SNIPPET, f"proofs/{proof}", model, *pairs], root, timeout=1800,
                 extra={"IQP_PROOF_CACHE": PROOF_CACHE, "IQP_VIEWER": "0"})
    for line in out.splitlines():
        if line.startswith("@@RESULT@@"):
            return json.loads(line[len("@@RESULT@@"):])
    return {"status": "error", "notes": [out[-600:]]}


def proof_verdict(r: dict[str, Any], base: Any, proof: str, model: str,
                  pairs: tuple[str, ...]) -> tuple[str, str]:
    """The stage verdict of one proof run on a mutant: pass (proved), inconclusive (a timeout,
    never a kill), not used (it fails on the original too: base.proof_ok) or fail (a kill),
    with the detail the report shows."""
    st = r.get("status")
    if st == "proved":
        return "pass", ""
    if st == "timeout":
        return "inconclusive", "timeout"
    detail = f"{st}: {r.get('property')} at {Path(str(r.get('file'))).name}:{r.get('line')} " \
             f"({r.get('function')})" if r.get("property") else f"{st}: {' '.join(r.get('notes', []))[:300]}"
    ok, bst = base.proof_ok(proof, model, pairs)
    if not ok:
        return "not used", f"{detail}; the original gives '{bst}' too"
    return "fail", detail


def proof_name(proof: str, model: str, pairs: tuple[str, ...]) -> str:
    """group/proof[model], with the configuration when it is not the default one."""
    return f"{proof}[{model}]" + (f"{{{' '.join(pairs)}}}" if pairs else "")


def print_cfg_dir(root: Path) -> Path:
    rc, out = sh(["make", "-s", "print-cfg-dir"], root, timeout=120)
    return Path(out.strip().splitlines()[-1])


def run_fuzz(root: Path, seconds: float) -> tuple[str, str]:
    rc, out = sh([PY, "-m", "fuzz.campaign", "--time", str(seconds), "--jobs", "1", "--seed", "0",
                  "--worlds", str(FUZZ_WORLDS), "--db", ""], root, timeout=seconds * 4 + 300)
    if rc == 0:
        return "pass", ""
    if rc is None:
        return "hang", "the campaign did not finish"
    summ = root / "reports" / "fuzz" / "summary.json"
    if rc == 1 and summ.exists():
        fails = json.loads(summ.read_text()).get("failures", [])
        if fails:
            return "fail", f"{len(fails)} failing scenario(s); first: {fails[0]['violation']} " \
                           f"({fails[0]['scenario'].get('kind')}, seed {fails[0]['scenario'].get('seed')})"
    return "fail", f"campaign exit {rc}: {out[-600:]}"


def run_radio_fuzz(root: Path, work: Path) -> tuple[str, str]:
    binary = print_cfg_dir(root) / "robust" / "fuzz_radio"
    rc, out = sh(["make", "-s", str(binary)], root, timeout=600)
    if rc != 0:
        return "error", "fuzzer build failed: " + out[-400:]
    rc, out = sh([PY, "-m", "robust.fuzz_radio", "--binary", str(binary), "--runs", str(RADIO_RUNS),
                  "--seed", "1", "--work", str(work / "radio_corpus_work")], root, timeout=1800)
    if rc == 0:
        return "pass", ""
    lines = [ln.strip() for ln in out.splitlines() if "check failed" in ln or "ERROR" in ln or "SUMMARY" in ln]
    return "fail", " | ".join(lines[:4])[:600] or out[-600:]


# ---- the baseline (the unmutated tree) ----------------------------------------------------------

class Baseline:
    """Checks on the original tree: a mutant's failing check counts only if the original passes."""

    def __init__(self, tree: str, work: Path, snapshot: Path, fuzz_time: float):
        self.tree, self.work, self.fuzz_time = tree, work, fuzz_time
        # the copy every mutant starts from: edits to the working tree during a run do not
        # reach it
        self.snapshot = snapshot
        self.file = CACHE / f"baseline-{tree}.json"
        self.data: dict[str, Any] = json.loads(self.file.read_text()) if self.file.exists() else {}
        self.lock = threading.Lock()
        self._root: Path | None = None

    def save(self) -> None:
        self.file.parent.mkdir(parents=True, exist_ok=True)
        self.file.write_text(json.dumps(self.data, indent=1) + "\n")

    def root(self) -> Path:
        if self._root is None:
            self._root = copy_tree(self.work / "original", self.snapshot)
            rc, out = sh(["make", "-s", "build", "binding"], self._root, timeout=900)
            if rc != 0:
                raise SystemExit("mutants: the original tree does not build:\n" + out[-2000:])
        return self._root

    def test_ok(self, node: str) -> bool:
        """The test node passes on the original tree."""
        with self.lock:
            tests = self.data.setdefault("tests", {})
            if node not in tests:
                v, ev = run_pytest(self.root(), [], [], stop_first=True, nodes=[node])
                tests[node] = v
                self.save()
                if v != "pass":
                    print(f"mutants: {node} fails on the original too: not used as a killer", flush=True)
            return tests[node] == "pass"

    def proof_ok(self, proof: str, model: str, pairs: tuple[str, ...] = ()) -> tuple[bool, str]:
        key = proof_name(proof, model, pairs)
        with self.lock:
            if key not in self.data.setdefault("proofs", {}):
                r = run_proof(self.root(), proof, model, pairs)
                self.data["proofs"][key] = r.get("status")
                self.save()
            st = self.data["proofs"][key]
        return st == "proved", st

    def fuzz_ok(self) -> bool:
        with self.lock:
            if "fuzz" not in self.data:
                print(f"mutants: baseline fuzz ({self.fuzz_time:.0f} s) on the original tree ...", flush=True)
                v, ev = run_fuzz(self.root(), self.fuzz_time)
                self.data["fuzz"] = {"verdict": v, "evidence": ev, "seconds": self.fuzz_time}
                self.save()
            return self.data["fuzz"]["verdict"] == "pass"

    def radio_ok(self) -> bool:
        with self.lock:
            if "radio_fuzz" not in self.data:
                v, ev = run_radio_fuzz(self.root(), self.work / "original-radio")
                self.data["radio_fuzz"] = {"verdict": v, "evidence": ev}
                self.save()
            return self.data["radio_fuzz"]["verdict"] == "pass"


# ---- one mutant ---------------------------------------------------------------------------------

def run_mutant(m: Mutant, base: Baseline, work_root: Path, fuzz_time: float, log: Any) -> dict[str, Any]:
    t0 = time.monotonic()
    stages: list[dict[str, Any]] = []
    res: dict[str, Any] = {"id": m.id, "file": m.file, "hazard": m.hazard, "description": m.description,
                           "stages": stages}

    def stage(check: str, verdict: str, t: float, detail: str = "") -> None:
        stages.append({"check": check, "verdict": verdict, "seconds": round(time.monotonic() - t, 1),
                       "detail": detail})
        log(f"  {m.id}: {check}: {verdict}{(' - ' + detail[:160]) if detail and verdict != 'pass' else ''}")

    def done(status: str, killer: str = "", evidence: str = "") -> dict[str, Any]:
        res.update(status=status, killed_by=killer, evidence=evidence,
                   seconds=round(time.monotonic() - t0, 1))
        if m.expect_killer:
            res["expect_killer"] = m.expect_killer
            res["expect_met"] = bool(killer and re.search(m.expect_killer, killer))
        if m.equivalent:
            res["equivalent"] = m.equivalent
        return res

    src_text = (base.snapshot / "firmware" / "src" / m.file).read_text()
    mutated = apply(m, src_text)
    func = enclosing_function(src_text, src_text.index(m.find))
    res["function"] = func
    work = Path(tempfile.mkdtemp(prefix=f"{m.id}-", dir=work_root))
    try:
        root = copy_tree(work / "tree", base.snapshot)
        (root / "firmware" / "src" / m.file).write_text(mutated)
        # build
        t = time.monotonic()
        rc, out = sh(["make", "-s", "build", "binding"], root, timeout=900)
        if rc != 0:
            err = [ln for ln in out.splitlines() if "error" in ln]
            stage("build", "stillborn", t, " ".join(err[:3])[:400])
            return done("stillborn", "build", " ".join(err[:3])[:400])
        stage("build", "pass", t)
        deselect: list[str] = []

        def tests_stage(check: str, files: list[str]) -> str:
            """Runs the files (stopping at the first failure); a failing test counts only if it
            passes on the original, else it is deselected and the run goes on."""
            while True:
                t = time.monotonic()
                v, ev = run_pytest(root, files, deselect, stop_first=True) if files else ("pass", "")
                node = ev.split(" ")[0].rstrip(";") if v == "fail" else ""
                if v == "fail" and node.startswith("tests/") and not base.test_ok(node):
                    deselect.append(node)
                    stage(check, "not used", t, f"{node} fails on the original too")
                    continue
                if v == "fail" and node.startswith("tests/"):
                    # a kill must reproduce: the failing test alone, once more, on the mutant
                    again, _ = run_pytest(root, [], [], stop_first=True, nodes=[node])
                    if again == "pass":
                        deselect.append(node)
                        stage(check, "not used", t, f"{node} failed once but passes when rerun: flaky")
                        continue
                stage(check, v, t, ev)
                return "" if v == "pass" else ("test:" + node if node else "test:" + check) + "\t" + ev

        # unit tests of the module
        first = [f for f in TESTS_FOR.get(m.file, []) if f in unit_tests()]
        k = tests_stage("tests", first)
        if k:
            return done("killed", *k.split("\t", 1))
        # proofs
        proofs, skipped = relevant_proofs(root, m, func)
        res["proofs_skipped"] = skipped
        inconclusive: list[str] = []
        for proof, model, pairs in [(pr, mo, ()) for pr, mo, _ in proofs] + \
                [(pr, mo, tuple(c.split())) for c in m.configs for pr, mo, _ in proofs]:
            t = time.monotonic()
            name = "proof:" + proof_name(proof, model, pairs)
            verdict, detail = proof_verdict(run_proof(root, proof, model, pairs), base, proof, model, pairs)
            stage(name, verdict, t, detail)
            if verdict == "inconclusive":
                inconclusive.append(name)
            elif verdict == "fail":
                return done("killed", name, detail)
        # the rest of the unit tests
        rest = [f for f in unit_tests() if f not in first]
        k = tests_stage("tests-rest", rest)
        if k:
            return done("killed", *k.split("\t", 1))
        # bounded differential fuzz
        if fuzz_time > 0:
            t = time.monotonic()
            v, ev = run_fuzz(root, fuzz_time)
            if v != "pass" and not base.fuzz_ok():
                stage("fuzz", "not used", t, "the campaign fails on the original too")
            else:
                stage("fuzz", v, t, ev)
                if v != "pass":
                    return done("killed", "fuzz:differential", ev)
        # the radio fuzzer (its harness runs the decoder and the firmware's command path)
        if m.file in ("radio.c", "control.c"):
            t = time.monotonic()
            v, ev = run_radio_fuzz(root, work)
            if v == "fail" and not base.radio_ok():
                stage("radio-fuzz", "not used", t, "the radio fuzzer fails on the original too")
            else:
                stage("radio-fuzz", v, t, ev)
                if v == "fail":
                    return done("killed", "fuzz:radio", ev)
        if m.equivalent:
            return done("equivalent", "", m.equivalent)
        return done("inconclusive" if inconclusive else "survived", "",
                    ("proofs timed out: " + ", ".join(inconclusive)) if inconclusive else
                    "no check failed")
    finally:
        shutil.rmtree(work, ignore_errors=True)


# ---- the campaign -------------------------------------------------------------------------------

def report(cat: list[Mutant], results: dict[str, dict[str, Any]], tree: str, wall: float | None,
           jobs: int, fuzz_time: float) -> dict[str, Any]:
    rows = []
    for m in cat:
        r = results.get(m.id) or {"id": m.id, "file": m.file, "hazard": m.hazard,
                                  "description": m.description, "status": "not run"}
        rows.append(r)
    count = lambda s: sum(1 for r in rows if r["status"] == s)  # noqa: E731
    total = len(rows)
    killed = count("killed")
    equivalent = count("equivalent")
    scored = total - equivalent
    by_check: dict[str, int] = {}
    for r in rows:
        if r["status"] == "killed":
            k = r["killed_by"].split(":")[0]
            if k == "proof":
                k += "-" + ("lp32" if r["killed_by"].endswith("[lp32]") else "lp64")
            by_check[k] = by_check.get(k, 0) + 1
    out = {
        "total": total, "killed": killed, "survived": count("survived"), "equivalent": equivalent,
        "inconclusive": count("inconclusive"), "stillborn": count("stillborn"), "not_run": count("not run"),
        "score": round(killed / scored, 4) if scored else 0.0, "score_note": "killed / (total - equivalent)",
        "target": TARGET, "meets_target": scored > 0 and killed / scored >= TARGET and count("not run") == 0,
        "killed_by_check": dict(sorted(by_check.items())),
        "hazard_classes": sorted({m.hazard for m in cat}),
        "sources_hash": tree, "runner_version": RUNNER_VERSION, "jobs": jobs, "fuzz_seconds_per_mutant": fuzz_time,
        "wall_seconds_last_run": wall,
        "mutant_seconds_total": round(sum(r.get("seconds", 0) for r in rows), 1),
        "mutants": rows,
    }
    return out


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--only", default="", help="regular expression on mutant ids (MUTANTS=)")
    ap.add_argument("--fresh", action="store_true", help="ignore cached results")
    ap.add_argument("--fuzz-time", type=float, default=60.0, help="seconds of differential fuzz per mutant")
    ap.add_argument("--report", type=Path, default=REPORT)
    ap.add_argument("--rerun-survivors", action="store_true", help="rerun cached mutants that were not killed")
    ap.add_argument("--report-only", action="store_true", help="write the report from the cache, run nothing")
    ns = ap.parse_args(argv)
    cat = load_catalogue()
    work_root = Path(tempfile.mkdtemp(prefix="iqp-mutants-", dir=os.environ.get("MUTANTS_TMP")))
    try:
        return campaign(ns, cat, work_root)
    finally:
        shutil.rmtree(work_root, ignore_errors=True)


def campaign(ns: argparse.Namespace, cat: list[Mutant], work_root: Path) -> int:
    t0 = time.monotonic()
    snapshot = copy_tree(work_root / "snapshot")
    for m in cat:  # every mutation applies to the snapshot's source
        apply(m, (snapshot / "firmware" / "src" / m.file).read_text())
    tree = tree_hash(snapshot)
    source = tree_hash(snapshot, SOURCE_HASHED)
    base = Baseline(tree, work_root, snapshot, ns.fuzz_time)
    cache_dir = CACHE / "cache"
    if not ns.report_only:
        base.root()  # the original must build, or every mutant would be stillborn
    cache_dir.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, Any]] = {}
    for m in cat:
        f = cache_dir / f"{m.id}-{m.key(source)}.json"
        if f.exists() and not ns.fresh:
            results[m.id] = {**json.loads(f.read_text()), "cached": True}
    rerun = {"survived", "inconclusive", "equivalent"} if ns.rerun_survivors else set()
    todo = [] if ns.report_only else \
        [m for m in cat if re.search(ns.only, m.id) and
         (ns.fresh or m.id not in results or results[m.id]["status"] in rerun)]
    print(f"mutants: {len(cat)} in the catalogue, {len(todo)} to run ({len(results)} cached), "
          f"{ns.jobs} job(s), sources {source}, tree {tree}", flush=True)
    lock = threading.Lock()

    def log(s: str) -> None:
        with lock:
            print(s, flush=True)

    with cf.ThreadPoolExecutor(max_workers=max(1, ns.jobs)) as ex:
        futs = {ex.submit(run_mutant, m, base, work_root, ns.fuzz_time, log): m for m in todo}
        for i, fu in enumerate(cf.as_completed(futs), 1):
            m = futs[fu]
            r = fu.result()
            r["cached"] = False
            results[m.id] = r
            r["tree"] = tree
            (cache_dir / f"{m.id}-{m.key(source)}.json").write_text(json.dumps(r, indent=1) + "\n")
            # the report as it stands (a long run can be read while it goes on)
            part = report(cat, results, source, None, ns.jobs, ns.fuzz_time)
            ns.report.parent.mkdir(parents=True, exist_ok=True)
            ns.report.write_text(json.dumps(part, indent=1) + "\n")
            log(f"[{i:>3}/{len(todo)}] {m.id:<36} {r['status']:<12} {r.get('killed_by', '')} "
                f"({r['seconds']:.0f} s)")
    wall = round(time.monotonic() - t0, 1)
    rep = report(cat, results, source, wall if todo else None, ns.jobs, ns.fuzz_time)
    ns.report.parent.mkdir(parents=True, exist_ok=True)
    ns.report.write_text(json.dumps(rep, indent=1) + "\n")
    print(f"\nmutants: {rep['killed']} of {rep['total']} killed ({rep['equivalent']} equivalent, "
          f"{rep['survived']} survived, {rep['inconclusive']} inconclusive, {rep['stillborn']} stillborn, "
          f"{rep['not_run']} not run); score {rep['score']:.1%} (target {TARGET:.0%}); "
          f"by check {rep['killed_by_check']}; wall {wall:.0f} s -> {ns.report.relative_to(TOP)}")
    for r in rep["mutants"]:
        if r["status"] in ("survived", "inconclusive", "stillborn"):
            print(f"  {r['status'].upper()} {r['id']} ({r['file']}): {r.get('evidence', '')}")
        if r.get("expect_killer") and r["status"] == "killed" and not r.get("expect_met"):
            print(f"  NOTE {r['id']}: killed by {r['killed_by']}, expected {r['expect_killer']}")
    return 0 if rep["meets_target"] or ns.only else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
