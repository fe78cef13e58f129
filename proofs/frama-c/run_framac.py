#!/usr/bin/env python3
"""Frama-C on the firmware's contracts: WP (with RTE) on the IQ primitives and the angle
functions, Eva over the control tick.  Called by proofs/tools/prove.py (make prove).

    run_framac.py [KEY=VALUE ...] [--only RE] [--force] [--jobs N] [--list]
    run_framac.py --prepare | --task NAME | --collect [KEY=VALUE ...]   (make prove's tasks)

KEY=VALUE selects the configuration as on the make command line (Q_COV=28 ANGLE_UNIT=deg,
possibly none).  Writes build/framac/<config>/:

    acsl/              the ACSL copies of the headers (tools/gen_acsl.py)
    results.json       one result per analysis, in prove.py's shape
    eva_ranges.json    the ranges Eva computes (state after the tick, intermediates)
    <analysis>/        command, log, property statuses (report.csv), WP report, stamp

Every analysis is skipped when the hash of its inputs (sources, generated headers, ranges.h,
harness, options, this script, the Frama-C version) matches the stamp of its last run in this
configuration; otherwise its verdict is reused from the proof cache (proofs/tools/
proof_cache.py) when the key of what it reads matches (the preprocessed sources with their
comments and the definitions of the macros they use, every option, the tool versions: so an
analysis that reads nothing of a changed Q format is reused across configurations); WP also
keeps its prover cache (build/framac/wp-cache), so a changed input re-proves only the goals
that changed.  make prove runs each analysis as a task (--task) after one --prepare, and
--collect writes results.json and eva_ranges.json from the analyses' results.  Exits 0 whatever the verdicts (prove.py decides); non-zero only when it
cannot run at all.  proofs/frama-c/README.md describes each analysis.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[2]
HERE = TOP / "proofs" / "frama-c"
SRC = TOP / "firmware" / "src"
sys.path.insert(0, str(TOP / "tools"))
from iqp import config  # noqa: E402

import gen_acsl  # noqa: E402  (tools/gen_acsl.py)

sys.path.insert(0, str(TOP / "proofs" / "tools"))
import proof_cache as pc  # noqa: E402

FRAMAC = os.environ.get("FRAMAC", "frama-c")
WP_TIMEOUT = int(os.environ.get("IQP_WP_TIMEOUT", "2"))  # seconds per goal and prover
WP_PROVERS = os.environ.get("IQP_WP_PROVERS", "z3,cvc4")
ANALYSIS_TIMEOUT = int(os.environ.get("IQP_FRAMAC_TIMEOUT", "600"))  # per analysis, wall

# ---- the analyses ------------------------------------------------------------------------

# Header inline helpers WP sees through (they carry no contract: CBMC inlines them too), and
# the static helpers of angle.c (small, no contract of their own).
INLINE_IQ = ["iq_narrow", "iq_sat64", "iq_floor_shift64", "iq_scale_up64", "iq_frac", "iq_abs",
             "abs_u32", "round_shift", "sin_le_arg", "mul_u32", "mulhi_u32", "mul_u32_u16_hi",
             "mul_u32_u16", "plus_quarter"]
INLINE_ANGLE = ["mod_turn", "wrap_signed", "iq_narrow", "fx_round_shift64", "iq_floor_shift64",
                "iq_rmpy"]

WP_ANGLE_FUNCTIONS = ["angle_normalize", "angle_add", "angle_diff", "rad_diff", "rad_normalize",
                      "angle_from_decideg", "angle_to_rad", "angle_sincos"]
# The primitives the firmware calls, and every static helper they use (iqmath.c), in eight
# analyses (WP proves each function against its callees' contracts, so a partition proves
# the same as one analysis; it keeps each analysis under make prove's per-proof target).
# Measured cold on the 2-core machine: q63_to_iq alone 80 s (its goals need WP's range and
# bit-shift tactics over q = 1..30), round_shift 33 s, the rest 1-8 s per function; of the
# fast paths (cold WP cache, one core, the other busy): sin_fast_q62 alone 143 s (52 goals,
# mostly WP's own simplification of the table polynomial), the rest of -sin 107 s (267),
# -atan 94 s (228), -atan-fast 72 s (154).  atan_fast_q62 as one function took 690 s, over
# the 600 s limit: hence its four contracted stages.
WP_IQ_GROUPS = {
    "wp-iqmath-div": ["iq_div", "div_rounded", "recip_q30"],
    "wp-iqmath-sqrt": ["iq_sqrt", "iq_mag", "round_shift", "mul_q63"],
    "wp-iqmath-isqrt": ["isqrt_rounded", "isqrt_exact"],
    "wp-iqmath-q63": ["q63_to_iq"],
    "wp-iqmath-sin": ["iq_sincos_q", "phase_of_radians", "sin_kernel", "cos_kernel", "sin_of_phase",
                      "cos_of_phase", "phase_of_radians_fast", "phase_for_fast", "round_certain",
                      "sin_fast_rounded"],
    "wp-iqmath-sin-fast": ["sin_fast_q62"],
    "wp-iqmath-atan": ["iq_atan2", "atan_phase_of_ratio", "atan2_phase_mag", "atan2_fast_value",
                       "atan2_fast_rounded"],
    "wp-iqmath-atan-fast": ["atan_fast_q62", "atan_fast_scale", "atan_fast_rot1", "atan_fast_rot2",
                            "atan_fast_sum", "recip_q30_linear"],
}

# The covariance's minors guard (cov.c): its ENSURES_WP clauses (P_ij^2 <= P_ii P_jj, a
# product compared with a product) are goals here; cov_isqrt_floor is taken by its contract
# (its range, ENSURES_BITS, proved by CBMC).
WP_COV_FUNCTIONS = ["cov_minor_guarded", "cov_guard_minors"]


def wp_functions() -> set[str]:
    """Every function some WP analysis proves (check_proofs.py: each ENSURES_WP is a goal)."""
    return {f for a in analyses().values() if a["kind"] == "wp" for f in a["functions"]}

# The IQ primitives the tick calls, which eva-tick takes by their contracts: their bodies are
# proved free of run-time errors by WP with RTE (the wp-iqmath analyses) and their contracts
# by CBMC (iq_ranges/iq_*); prove.py requires those CBMC proofs to pass in the same run
# ("by_spec_cbmc").  Eva inside the fast paths' table arithmetic (2^-62 error terms) only
# widens intervals into false alarms.
IQ_BY_SPEC = ["iq_atan2", "iq_div", "iq_mag", "iq_sqrt"]

# Eva: precision settings that reach 0 alarms on the tick (README.md explains each).
EVA_COMMON = ["-eva-precision", "2", "-eva-split-return", "auto", "-eva-auto-loop-unroll", "64"]
EVA_TICK = EVA_COMMON + [
    "-eva-slevel-merge-after-loop", "obstacle_distances,turn_window",
    "-eva-slevel-function", "obstacle_distances:200",
    "-eva-slevel-function", "turn_window:200",
    "-eva-use-spec", ",".join(["lat_compensate", *IQ_BY_SPEC]),
]
EVA_LATENCY = EVA_COMMON + ["-eva-partition-value", "g_head,g_sensor"]

EVA_SOURCES = sorted(p.name for p in SRC.glob("*.c") if p.name != "hal_host.c")


def analyses() -> dict[str, dict[str, Any]]:
    return {
        "wp-lemmas": {"kind": "wp", "files": [HERE / "wp_lemmas.c"], "functions": [],
                      "inline": [], "lemmas_only": True},
        "wp-angle": {"kind": "wp", "files": [SRC / "angle.c", HERE / "wp_lemmas.c"],
                     "functions": WP_ANGLE_FUNCTIONS, "inline": INLINE_ANGLE},
        **{name: {"kind": "wp", "files": ["acsl:src/iqmath.c", HERE / "wp_lemmas.c"],
                  "functions": fs, "inline": INLINE_IQ} for name, fs in WP_IQ_GROUPS.items()},
        "wp-cov": {"kind": "wp", "files": [SRC / "cov.c"], "functions": WP_COV_FUNCTIONS,
                   "inline": []},
        "eva-latency": {"kind": "eva", "main": "main",
                        "files": [HERE / "eva_latency.c", SRC / "latency.c", SRC / "angle.c",
                                  "acsl:src/iqmath.c"],
                        "options": EVA_LATENCY, "require_post": ["lat_compensate"]},
        "eva-tick": {"kind": "eva", "main": "main",
                     "files": [HERE / "eva_tick.c"] +
                              [("acsl:src/" + n) if n == "iqmath.c" else SRC / n for n in EVA_SOURCES],
                     "options": EVA_TICK, "atoms": True},
    }


# ---- helpers -----------------------------------------------------------------------------

def sha(*parts: bytes | str) -> str:
    h = hashlib.sha256()
    for p in parts:
        h.update(p.encode() if isinstance(p, str) else p)
        h.update(b"\0")
    return h.hexdigest()


def framac_version() -> str:
    try:
        return subprocess.run([FRAMAC, "-version"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return ""


def framac_share() -> str:
    try:
        return subprocess.run([FRAMAC, "-print-share-path"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "/usr/share/frama-c"


def rel(p: str | Path) -> str:
    """A location as the firmware path: generated copies keep the original line numbers."""
    s = str(p)
    m = re.search(r"build/framac/[^/]+/acsl/(src/)?([^/]+)$", s)
    if m:
        return ("firmware/src/" if m.group(1) else "firmware/include/") + m.group(2)
    try:
        return str(Path(s).resolve().relative_to(TOP))
    except ValueError:
        return s


class Ctx:
    """One configuration: names, flags, directories."""

    def __init__(self, pairs: list[str], wp_par: int = 2):
        self.cfg = config.parse_q_overrides(pairs)
        self.wp_par = wp_par  # prover processes per WP analysis (-wp-par)
        self.name = self.cfg.name
        self.cfg_dir = TOP / "build" / "cfg" / self.name
        self.cfg_inc = self.cfg_dir / "include"
        self.out = TOP / "build" / "framac" / self.name
        self.acsl = self.out / "acsl"
        self.defines = self.cfg.defines()

    def prepare(self) -> None:
        subprocess.run([sys.executable, str(TOP / "tools" / "gen_config.py"), str(self.cfg_dir),
                        *self.defines], check=True, capture_output=True)
        gen_acsl.generate(self.acsl, [SRC / "iqmath.c"])

    def path(self, f: str | Path) -> Path:
        if isinstance(f, str) and f.startswith("acsl:"):
            return self.acsl / f[5:]
        return Path(f)

    def cpp_args(self, extra_inc: list[Path] | None = None) -> str:
        inc = [self.acsl, self.cfg_inc, SRC, HERE] + (extra_inc or [])
        return " ".join(["-DIQP_PROOF_Q", *self.defines] + [f"-I{p}" for p in inc])

    def inputs_hash(self, files: list[Path], options: list[str]) -> str:
        blobs: list[bytes | str] = [framac_version(), " ".join(options),
                                    Path(__file__).read_bytes(), (self.cfg_inc / "ranges.h").read_bytes()]
        for h in sorted(self.acsl.glob("*.h")) + sorted((self.acsl / "src").glob("*.c")):
            blobs += [h.name, h.read_bytes()]
        for h in sorted(SRC.glob("*.h")) + sorted(HERE.glob("*.h")):
            blobs += [h.name, h.read_bytes()]
        for f in files:
            blobs += [str(f), f.read_bytes()]
        return sha(*blobs)


def run_logged(cmd: list[str], log: Path, timeout: int) -> tuple[int, float, bool]:
    t0 = time.monotonic()
    with open(log, "w") as fh:
        fh.write("$ " + " ".join(cmd) + "\n")
        fh.flush()
        try:
            p = subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, timeout=timeout, cwd=TOP)
            return p.returncode, time.monotonic() - t0, False
        except subprocess.TimeoutExpired:
            return -1, time.monotonic() - t0, True


def read_csv(path: Path) -> list[dict[str, str]]:
    if not path.exists():
        return []
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh, delimiter="\t"))


def kernel_errors(log: Path) -> list[str]:
    text = log.read_text(errors="replace") if log.exists() else ""
    errs = [ln for ln in text.splitlines() if re.search(r"\[kernel\].*(User Error|error)|aborted", ln)]
    return errs[-20:]


# ---- WP ----------------------------------------------------------------------------------

def wp_command(ctx: Ctx, a: dict[str, Any], adir: Path, lemmas: list[str] | None = None) -> list[str]:
    """One WP run.  Function goals: z3 and cvc4, with WP's proof strategies for what they do
    not prove at once (case splits on a Q format, range enumeration, shifts by constants).
    Lemmas: first Qed alone behind the bit-shift strategy (it proves the shift lemmas by
    rewriting), then (lemmas = the names left) the provers."""
    files = [str(ctx.path(f)) for f in a["files"]]
    cmd = [FRAMAC, "-pp-annot", "-cpp-extra-args=" + ctx.cpp_args(), *files,
           "-warn-signed-downcast", "-warn-signed-overflow", "-warn-left-shift-negative",
           "-warn-right-shift-negative"]
    if a["inline"]:
        cmd += ["-inline-calls", ",".join(a["inline"])]
    common = ["-wp-par", str(ctx.wp_par), "-wp-session", str(adir / "session"),
              "-wp-cache", "update", "-wp-cache-dir", str(TOP / "build" / "framac" / "wp-cache")]
    if a.get("lemmas_only") and lemmas is None:
        cmd += ["-wp", "-wp-prop", "@lemma", "-wp-prover", "none", "-wp-auto",
                "wp:bitshift,wp:bitrange,wp:range", "-wp-auto-width", "70", *common,
                "-wp-report-json", str(adir / "wp-report-1.json")]
    elif a.get("lemmas_only"):
        cmd += ["-wp", "-wp-prop", ",".join(lemmas), "-wp-prover", WP_PROVERS,
                "-wp-timeout", str(WP_TIMEOUT * 2), "-wp-auto", "wp:bitrange", *common,
                "-wp-report-json", str(adir / "wp-report.json")]
    else:
        cmd += ["-wp", "-wp-rte", "-wp-fct", ",".join(a["functions"]), "-wp-prop=-@lemma,-" + gen_acsl.BITS_LABEL,
                "-wp-prover", WP_PROVERS, "-wp-timeout", str(WP_TIMEOUT),
                "-wp-auto", "wp:split,wp:range,wp:bitshift,wp:bitrange", "-wp-auto-width", "40",
                *common, "-wp-report-json", str(adir / "wp-report.json")]
    cmd += ["-then", "-report-csv", str(adir / ("report-1.csv" if a.get("lemmas_only") and lemmas is None
                                                 else "report.csv"))]
    return cmd


def wp_goals(report: Path) -> dict[str, dict[str, dict[str, Any]]]:
    """function -> property -> {"valid", "goals", "proved", "provers"} from -wp-report-json;
    the entry "wp:section" of a function holds its goal totals."""
    if not report.exists():
        return {}
    data = json.loads(report.read_text())
    funcs: dict[str, dict[str, dict[str, Any]]] = {}

    def entry(provers: dict[str, Any]) -> dict[str, Any]:
        main = provers.get("wp:main", {})
        total, valid = main.get("total", 0), main.get("valid", 0)
        return {"valid": total > 0 and valid == total, "goals": total, "proved": valid,
                "provers": {k: v for k, v in provers.items() if k != "wp:main"}}

    for key, val in data.items():
        if key == "wp:functions":
            for fct, props in val.items():
                for g, provers in props.items():
                    if isinstance(provers, dict):
                        funcs.setdefault(fct, {})[g] = entry(provers)
        elif key == "wp:axiomatics":
            for _ax, props in val.items():
                for g, provers in props.items():
                    if isinstance(provers, dict):
                        funcs.setdefault("lemmas", {})[g] = entry(provers)
    return funcs


def wp_failures_from_log(log: Path) -> dict[str, str]:
    """goal name -> what the provers said, from WP's [Failed]/[Timeout] lines."""
    out: dict[str, str] = {}
    lines = log.read_text(errors="replace").splitlines() if log.exists() else []
    for i, ln in enumerate(lines):
        m = re.match(r"\[wp\] \[(Failed|Timeout|Unknown|Stepout)\] Goal (\S+)", ln)
        if m:
            detail = []
            for nxt in lines[i + 1:i + 5]:
                if nxt.startswith("  ") and not nxt.startswith("[") :
                    detail.append(nxt.strip())
                else:
                    break
            out[m.group(2)] = "; ".join(detail) or m.group(1)
    return out


def finish_wp(name: str, a: dict[str, Any], adir: Path, rc: int, secs: float, timed_out: bool) -> dict[str, Any]:
    goals = wp_goals(adir / "wp-report.json")
    fails = wp_failures_from_log(adir / "log.txt")
    rows = read_csv(adir / "report.csv")
    per_fct: dict[str, dict[str, int]] = {}
    failed_goals: list[str] = []
    total = proved = 0
    for fct, props in sorted(goals.items()):
        sec = props.get("wp:section")
        named = {g: v for g, v in props.items() if not g.startswith("wp:")}
        n = sec["goals"] if sec else sum(v["goals"] for v in named.values())
        ok = sec["proved"] if sec else sum(v["proved"] for v in named.values())
        per_fct[fct] = {"goals": n, "proved": ok}
        total += n
        proved += ok
        failed_goals += [g for g, v in sorted(named.items()) if not v["valid"]]
    notes = [f"{fct}: {c['proved']}/{c['goals']} goals" for fct, c in per_fct.items()]
    for g in failed_goals:
        notes.append(f"unproved goal {g}: {fails.get('typed_' + g, fails.get(g, 'not proved'))}")
    ces = []
    wanted = set(a["functions"]) | {"lemmas"}
    hypotheses = []
    for r in rows:
        if gen_acsl.BITS_LABEL in r.get("property", ""):
            # ENSURES_BITS: proved by the function's CBMC proof (check_proofs.py), WP's hypothesis
            hypotheses.append(f"{r.get('function')}: {r.get('property')}")
            continue
        if r.get("status") in ("Valid", "Considered valid", "Valid under hyp.", "Dead", "Unreachable") :
            continue
        if a["functions"] and r.get("function") not in wanted:
            continue
        if r.get("property kind") in ("assigns clause", "from clause") and r.get("function", "").startswith("Frama_C"):
            continue
        ces.append({"description": f"{r.get('property kind')}: {r.get('property')}",
                    "file": rel(Path(r.get("directory", "")) / r.get("file", "")),
                    "line": int(r.get("line") or 0), "function": r.get("function", ""),
                    "values": {"status": r.get("status", "")}})
    if hypotheses:
        notes.append(f"{len(hypotheses)} bit-precise clauses taken as hypotheses, proved by CBMC "
                     "(ENSURES_BITS, proofs/frama-c/README.md): " + "; ".join(sorted(set(hypotheses))))
    errs = kernel_errors(adir / "log.txt")
    status = "proved"
    if timed_out:
        status = "timeout"
    elif rc != 0 or not goals or failed_goals:
        status = "failed"
    if rc != 0 and not timed_out:
        notes.append(f"frama-c exited with {rc}: " + " | ".join(errs))
    if not goals and rc == 0:
        notes.append("no WP goal was generated")
    return {"proof": f"frama-c/{name}", "model": "lp64", "tool": "frama-c", "status": status,
            "properties": total, "failed": total - proved, "seconds": round(secs, 2),
            "coverage": {}, "notes": notes, "counterexamples": ces,
            "goals_per_function": per_fct, "failed_goals": failed_goals,
            "hypotheses_by_cbmc": sorted(set(hypotheses))}


# ---- Eva ---------------------------------------------------------------------------------

def fw_ok_atoms(ctx: Ctx, adir: Path) -> list[str]:
    """FW_OK(&fw), preprocessed with the ACSL headers, split into its top-level conjuncts."""
    probe = adir / "fw_ok_probe.c"
    probe.write_text('#include "control.h"\nIQP_ATOMS_BEGIN FW_OK(&fw) IQP_ATOMS_END\n')
    cmd = ["gcc", "-E", "-P", "-DIQP_PROOF_Q", *ctx.defines, f"-I{ctx.acsl}", f"-I{ctx.cfg_inc}",
           f"-I{SRC}", str(probe)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    m = re.search(r"IQP_ATOMS_BEGIN(.*)IQP_ATOMS_END", out, re.S)
    if not m:
        raise RuntimeError("FW_OK did not expand")
    atoms = [_pretty(a) for a in split_conj(" ".join(m.group(1).split()))]
    # IN_RANGE expands to two comparisons of one lvalue: keep them together
    merged: list[str] = []
    for a in atoms:
        if merged:
            lo = re.match(r"^(.*) <= (\S+)$", merged[-1])
            hi = re.match(r"^(\S+) (<=|<) (.*)$", a)
            if lo and hi and lo.group(2) == hi.group(1) and "&&" not in merged[-1]:
                merged[-1] = f"{merged[-1]} && {a}"
                continue
        merged.append(a)
    return merged


def _pretty(a: str) -> str:
    """(&(&(&fw)->ekf)->x)->x_m -> fw.ekf.x.x_m, and redundant parentheses off."""
    prev = None
    while prev != a:
        prev = a
        a = re.sub(r"\(&([\w.\[\]]+)\)->", r"\1.", a)
        a = re.sub(r"\(\(([^()]*)\)\)", r"(\1)", a)
        a = re.sub(r"\((-?\w+|[\w.\[\]]+)\)(?![\w(])", r"\1", a)
    return _strip_parens(a)


def _strip_parens(e: str) -> str:
    e = e.strip()
    while e.startswith("(") and e.endswith(")"):
        depth = 0
        for i, c in enumerate(e):
            depth += c == "("
            depth -= c == ")"
            if depth == 0 and i < len(e) - 1:
                return e
        e = e[1:-1].strip()
    return e


def split_conj(e: str) -> list[str]:
    e = _strip_parens(e)
    parts, depth, cur, i = [], 0, [], 0
    while i < len(e):
        c = e[i]
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
        if depth == 0 and e.startswith("&&", i):
            parts.append("".join(cur))
            cur = []
            i += 2
            continue
        cur.append(c)
        i += 1
    parts.append("".join(cur))
    if len(parts) == 1:
        return [e]
    out: list[str] = []
    for p in parts:
        out += split_conj(p)
    return out


def write_atoms(atoms: list[str], path: Path) -> None:
    lines = ["/* GENERATED by proofs/frama-c/run_framac.py: FW_OK(&fw) split into its conjuncts,",
             " * each checked on its own before and after the tick (eva_tick.c). */"]
    for when in ("pre", "post"):
        lines.append(f"static void fw_ok_atoms_{when}(void)\n{{")
        for i, a in enumerate(atoms):
            lines.append(f"    /*@ assert {when}_fw_ok_{i:02d}: {a}; */")
        lines.append("}")
    path.write_text("\n".join(lines) + "\n")


def eva_command(ctx: Ctx, a: dict[str, Any], adir: Path) -> list[str]:
    files = [str(ctx.path(f)) for f in a["files"]]
    extra = " -DIQP_EVA_ATOMS" if a.get("atoms") else ""
    cmd = [FRAMAC, "-pp-annot", "-cpp-extra-args=" + ctx.cpp_args([adir]) + extra, *files,
           "-warn-signed-downcast", "-warn-signed-overflow", "-eva", "-main", a["main"],
           *a["options"], "-eva-flamegraph", str(adir / "flamegraph.txt"),
           "-then", "-report-csv", str(adir / "report.csv")]
    return cmd


ALARM_RE = re.compile(r"^\[eva:alarm\] (\S+?):(\d+): Warning:\s*(.*)$")


def eva_alarms(log: Path) -> list[dict[str, Any]]:
    """RTE alarms (not contract statuses) from Eva's log, with the assertion text."""
    lines = log.read_text(errors="replace").splitlines() if log.exists() else []
    out = []
    for i, ln in enumerate(lines):
        m = ALARM_RE.match(ln)
        if not m:
            continue
        text = [m.group(3)]
        for nxt in lines[i + 1:i + 8]:
            if nxt.startswith("[") :
                break
            text.append(nxt.strip())
        body = " ".join(t for t in text if t)
        if "assert" not in body or "got status" in body:
            continue  # a contract or user assertion status, reported from report.csv
        out.append({"file": rel(m.group(1)), "line": int(m.group(2)), "text": body})
    uniq = {(x["file"], x["line"], x["text"]): x for x in out}
    return list(uniq.values())


def eva_summary_alarms(log: Path) -> int | None:
    text = log.read_text(errors="replace") if log.exists() else ""
    m = re.search(r"(\d+) alarms? generated by the analysis", text)
    if m:
        return int(m.group(1))
    if "No alarm" in text or "0 alarms" in text:
        return 0
    return None


VALUE_RE = re.compile(r"^-?\d+$")


def parse_value(v: str) -> tuple[int, int] | None:
    """Eva's printed integer abstraction -> (min, max), or None (pointer, unknown, bottom)."""
    v = v.strip()
    if v.startswith("{") and v.endswith("}") and "{{" not in v and "&" not in v:
        items = [x.strip() for x in v[1:-1].split(";") if x.strip()]
        if items and all(VALUE_RE.match(x) for x in items):
            ints = [int(x) for x in items]
            return min(ints), max(ints)
        return None
    m = re.match(r"^\[(-?\d+|--)\.\.(-?\d+|--)\](,.*)?$", v)
    if m and "--" not in (m.group(1), m.group(2)):
        return int(m.group(1)), int(m.group(2))
    return None


def final_states(log: Path) -> dict[str, dict[str, tuple[int, int]]]:
    """function -> variable -> (min, max) from Eva's 'Values at end of function' blocks."""
    res: dict[str, dict[str, tuple[int, int]]] = {}
    lines = log.read_text(errors="replace").splitlines() if log.exists() else []
    fct = None
    base = ""
    for ln in lines:
        m = re.match(r"^\[eva:final-states\] Values at end of function (\w+):", ln)
        if m:
            fct = m.group(1)
            res.setdefault(fct, {})
            base = ""
            continue
        if fct is None:
            continue
        if not ln.startswith(" "):
            fct = None
            continue
        m = re.match(r"^(\s+)(\S.*?) ∈ (.*)$", ln)
        if not m:
            continue
        name, val = m.group(2), m.group(3)
        if name.startswith((".", "[")):
            name = base + name
        else:
            base = re.split(r"[.\[{]", name, maxsplit=1)[0]
        r = parse_value(val)
        if r is None or "{" in name:
            continue
        if name in res[fct]:
            lo, hi = res[fct][name]
            r = (min(lo, r[0]), max(hi, r[1]))
        res[fct][name] = r
    return res


def show_each(log: Path) -> dict[str, tuple[int, int]]:
    """Frama_C_show_each_<name>: value lines, joined over all states."""
    res: dict[str, tuple[int, int]] = {}
    text = log.read_text(errors="replace") if log.exists() else ""
    for m in re.finditer(r"Frama_C_show_each_(\w+):\s*(.+)", text):
        r = parse_value(m.group(2).strip())
        if r is None:
            continue
        n = m.group(1)
        if n in res:
            r = (min(res[n][0], r[0]), max(res[n][1], r[1]))
        res[n] = r
    return res


# Functions whose end-of-function values are exported as intermediates (EKF, odometry, VFH,
# latency and drive paths); eva_ranges.json lists every integer variable Eva prints for them.
RANGE_FUNCTIONS = [
    "odo_update", "odo_encoder_delta", "odo_step", "odo_step_segment", "odo_step_arc",
    "odo_wheel_distance",
    "ekf_predict", "ekf_predict_state", "ekf_jacobian", "ekf_noise_ds", "ekf_process_noise",
    "cov_propagate", "cov_add_noise", "cov_update_x", "cov_update_y", "cov_update_theta",
    "ekf_correct_scalar", "ekf_correct_compass", "ekf_correct_pose", "gated", "innovation",
    "clamp_counted",
    "lat_push", "lat_motion", "lat_compensate", "motion_between", "half_squared",
    "sensor_compass", "sensor_pose", "sensor_mm_to_m", "coll_update",
    "vfh_evaluate", "goal_geometry", "rotate_table", "wall_distance_m", "wall_quotient_m",
    "obstacle_outside", "turn_radius_m", "turn_window", "meets_turn_circle", "sector_turn", "search",
    "plan", "bhv_step", "bhv_command", "tdt_step", "drive_speed_law", "drive_delta_angle",
    "drive_ramp", "iq_div", "iq_sqrt", "iq_mag", "iq_sincos_q", "iq_atan2",
    "angle_add", "angle_diff", "rad_diff", "angle_to_rad", "tick", "fw_tick",
]


def eva_ranges(name: str, adir: Path) -> list[dict[str, Any]]:
    out = []
    for n, (lo, hi) in sorted(show_each(adir / "log.txt").items()):
        var = n.split("_", 1)[1] if "_" in n else n
        out.append({"name": n, "function": "main" if name == "eva-tick" else "main(eva-latency)",
                    "variable": var, "min": lo, "max": hi, "analysis": name, "where": "after the call"})
    fs = final_states(adir / "log.txt")
    for fct in RANGE_FUNCTIONS:
        for var, (lo, hi) in sorted(fs.get(fct, {}).items()):
            out.append({"name": f"{fct}.{var}", "function": fct, "variable": var, "min": lo,
                        "max": hi, "analysis": name, "where": "end of function"})
    return out


def finish_eva(name: str, a: dict[str, Any], adir: Path, rc: int, secs: float, timed_out: bool,
               atoms: list[str]) -> dict[str, Any]:
    log = adir / "log.txt"
    alarms = eva_alarms(log)
    n_alarms = eva_summary_alarms(log)
    rows = read_csv(adir / "report.csv")
    notes: list[str] = []
    ces: list[dict[str, Any]] = []
    for al in alarms:
        ces.append({"description": "alarm: " + al["text"], "file": al["file"], "line": al["line"],
                    "function": "", "values": {}})
    harness_bad: list[str] = []
    pre_unknown: list[str] = []
    contract_unknown: list[str] = []
    pre_props: set[str] = set()
    relational: list[str] = []
    # the pre-state checks come first in the report only by luck: order them explicitly
    rows = sorted(rows, key=lambda r: r.get("function", "") != "fw_ok_atoms_pre")
    for r in rows:
        st = r.get("status", "")
        fn = r.get("function", "")
        kind = r.get("property kind", "")
        if fn.startswith("Frama_C") or st in ("Valid", "Considered valid", "Valid under hyp."):
            continue
        if st in ("Dead", "Unreachable"):
            continue
        loc = f"{rel(Path(r.get('directory', '')) / r.get('file', ''))}:{r.get('line')}"
        harness_file = r.get("file", "") in ("eva_tick.c", "eva_latency.c", "fw_ok_atoms.h")
        if kind == "user assertion" and not harness_file:
            # an annotation of the firmware (the WP analyses prove it): information only
            contract_unknown.append(f"{fn} assertion {st}: {r.get('property')[:160]} ({loc})")
        elif kind == "user assertion" and fn == "fw_ok_atoms_pre":
            pre_unknown.append(f"{st}: {r.get('property')} ({loc})")
            pre_props.add(r.get("property", ""))
        elif kind == "user assertion" and fn == "fw_ok_atoms_post" and r.get("property", "") in pre_props:
            # Eva cannot represent this conjunct even in the entry state it was built to
            # satisfy (a relation between two fields): it is established by the CBMC proof of
            # fw_tick, which prove.py requires to be proved in the same run.
            relational.append(f"{r.get('property')} ({loc})")
        elif kind == "user assertion":
            harness_bad.append(f"{st}: {r.get('property')} ({loc})")
            ces.append({"description": f"assertion {st}: {r.get('property')}", "file": loc.rsplit(':', 1)[0],
                        "line": int(r.get("line") or 0), "function": fn, "values": {}})
        elif kind == "postcondition" and fn in a.get("require_post", []):
            harness_bad.append(f"{st}: postcondition of {fn}: {r.get('property')} ({loc})")
            ces.append({"description": f"postcondition {st}: {r.get('property')}",
                        "file": loc.rsplit(':', 1)[0], "line": int(r.get("line") or 0),
                        "function": fn, "values": {}})
        elif kind in ("precondition", "postcondition") or kind.startswith("precondition of"):
            contract_unknown.append(f"{fn} {kind} {st}: {r.get('property')[:160]} ({loc})")
    if n_alarms is None:
        notes.append("Eva did not complete")
    else:
        notes.append(f"{n_alarms} alarms")
    if atoms:
        notes.append(f"FW_OK: {len(atoms)} conjuncts, each checked before and after the tick; "
                     f"{len(harness_bad)} not proved after the tick")
        for h in pre_unknown:
            notes.append("entry state over-approximates FW_OK on (relational, not expressible "
                         "in Eva's state; the harness admits more states, which is sound): " + h)
    for h in relational:
        notes.append("relational conjunct of FW_OK, not representable by Eva, established by "
                     "CBMC (iq_ranges/fw_tick): " + h)
    for h in harness_bad:
        notes.append("harness assertion " + h)
    if contract_unknown:
        notes.append(f"{len(contract_unknown)} contract clauses Eva could not establish "
                     "(listed in contracts_unknown; not alarms: relational or nonlinear facts the "
                     "CBMC proofs establish)")
    errs = kernel_errors(log)
    if rc != 0 and not timed_out:
        notes.append(f"frama-c exited with {rc}: " + " | ".join(errs))
    status = "proved"
    if timed_out:
        status = "timeout"
    elif rc != 0 or n_alarms is None or n_alarms > 0 or harness_bad:
        status = "failed"
    return {"proof": f"frama-c/{name}", "model": "lp64", "tool": "frama-c", "status": status,
            "properties": len(rows), "failed": (n_alarms or 0) + len(harness_bad),
            "seconds": round(secs, 2), "coverage": {}, "notes": notes, "counterexamples": ces,
            "alarms": n_alarms, "contracts_unknown": contract_unknown,
            "relational_by_cbmc": relational,
            "by_spec_cbmc": [f for o, f in zip(a["options"], a["options"][1:]) if o == "-eva-use-spec"
                             for f in f.split(",")],
            "options": a["options"]}


# ---- driver ------------------------------------------------------------------------------

def stamp_options(cmd: list[str], out: Path) -> list[str]:
    """The options that decide an analysis' result: not its output paths, and not the number
    of prover processes (-wp-par: make prove runs WP with one, make test with two), so that a
    make test between two make prove runs does not make the second one redo WP."""
    keep: list[str] = []
    skip = False
    for c in cmd:
        if skip:
            skip = False
        elif c == "-wp-par":
            skip = True
        elif not c.startswith(str(out)):
            keep.append(c)
    return keep


def cache_components(ctx: Ctx, name: str, a: dict[str, Any], cmd: list[str], adir: Path) -> dict[str, str]:
    """What the analysis reads, for the proof cache: every file as the preprocessor gives it to
    Frama-C (comments kept: the ACSL annotations; the #define lines of the macros the code, the
    annotations or a used macro name: an annotation's macros are expanded later, with
    -pp-annot), every option but the preprocessor flags (their effect is in that text) and the
    output paths, the tool versions, and this script."""
    # Frama-C's own preprocessor command (-kernel-msg-key pp prints it), with its libc
    cpp = ["gcc", "-E", "-C", "-I.", f"-I{framac_share()}/libc", "-D__FRAMAC__", "-D__FC_MACHDEP_X86_64",
           "-dD", "-nostdinc", "-m64", *ctx.cpp_args([adir] if a.get("atoms") else None).split()]
    if a.get("atoms"):
        cpp.append("-DIQP_EVA_ATOMS")
    texts = []
    for f in a["files"]:
        out = subprocess.run(cpp + [str(ctx.path(f))], capture_output=True, text=True, check=True).stdout
        texts.append(pc.sha(pc.normalise(pc.used_macros_only(out))))
    opts = [o for o in stamp_options(cmd, ctx.out) if not o.startswith("-cpp-extra-args=")]
    return {"analysis": name, "tools": pc.digest(pc.framac_tools()), "sources": pc.digest(texts),
            "options": pc.digest(pc.normalise_args(opts)), "wp_timeout": str(WP_TIMEOUT),
            "logic": pc.sha(Path(__file__).read_bytes(), (TOP / "proofs" / "tools" / "proof_cache.py").read_bytes())}


def run_analysis(ctx: Ctx, name: str, a: dict[str, Any], force: bool) -> dict[str, Any]:
    adir = ctx.out / name
    adir.mkdir(parents=True, exist_ok=True)
    atoms: list[str] = []
    if a.get("atoms"):
        atoms = fw_ok_atoms(ctx, adir)
        write_atoms(atoms, adir / "fw_ok_atoms.h")
    cmd = wp_command(ctx, a, adir) if a["kind"] == "wp" else eva_command(ctx, a, adir)
    files = [ctx.path(f) for f in a["files"]] + ([adir / "fw_ok_atoms.h"] if atoms else [])
    stamp = ctx.inputs_hash(files, stamp_options(cmd, ctx.out))
    stamp_file, res_file = adir / "stamp", adir / "result.json"
    if not force and stamp_file.exists() and res_file.exists() and stamp_file.read_text() == stamp:
        res = json.loads(res_file.read_text())
        if res.get("status") == "proved":  # a failure is never reused: it runs again
            res.update(reused=True, reuse="unchanged", seconds=0.0)
            res_file.write_text(json.dumps(res, indent=1) + "\n")
            return res
    cache = pc.Cache()
    comps = cache_components(ctx, name, a, cmd, adir)
    key = pc.key_of(comps)
    if not force and cache.reads and (entry := cache.load(key)):
        res = dict(entry["result"], reused=True, reuse="cache", cache_key=key, seconds=0.0)
        res_file.write_text(json.dumps(res, indent=1) + "\n")
        stamp_file.write_text(stamp)
        return res
    (adir / "command.txt").write_text(" ".join(cmd) + "\n")
    for stale in ("report.csv", "wp-report.json", "report-1.csv", "wp-report-1.json"):
        (adir / stale).unlink(missing_ok=True)
    rc, secs, timed_out = run_logged(cmd, adir / "log.txt", ANALYSIS_TIMEOUT)
    if a.get("lemmas_only") and rc == 0 and not timed_out:
        first = wp_goals(adir / "wp-report-1.json").get("lemmas", {})
        left = [g[len("lemma_"):] for g, v in first.items() if not v["valid"] and g.startswith("lemma_")]
        if left:
            cmd2 = wp_command(ctx, a, adir, left)
            (adir / "command.txt").write_text(" ".join(cmd) + "\n" + " ".join(cmd2) + "\n")
            rc, secs2, timed_out = run_logged(cmd2, adir / "log-2.txt", ANALYSIS_TIMEOUT)
            secs += secs2
            second = wp_goals(adir / "wp-report.json").get("lemmas", {})
        else:
            second = {}
        # the per-lemma results of both phases (not WP's section total, which counts the
        # second phase only)
        merged = {g: (second.get(g, v) if not v["valid"] else v) for g, v in first.items()
                  if not g.startswith("wp:")}
        (adir / "wp-report.json").write_text(json.dumps({"wp:axiomatics": {"": {
            g: {"wp:main": {"total": 1, "valid": 1 if v["valid"] else 0}, **v["provers"]}
            for g, v in merged.items()}}}))
        shutil.copy(adir / ("report.csv" if left else "report-1.csv"), adir / "report.csv") \
            if (adir / ("report.csv" if left else "report-1.csv")).exists() and not left else None
        if (adir / "log-2.txt").exists() and left:
            with open(adir / "log.txt", "a") as fh:
                fh.write((adir / "log-2.txt").read_text())
    if a["kind"] == "wp":
        res = finish_wp(name, a, adir, rc, secs, timed_out)
    else:
        res = finish_eva(name, a, adir, rc, secs, timed_out, atoms)
        res["ranges"] = eva_ranges(name, adir)
    res.update(reused=False, reuse=None, cache_key=key)
    if cache.mode == "verify" and (stored := cache.load(key)):
        diff = pc.disagreement(stored["result"], res)
        res["cache_verify"] = "agrees" if not diff else "DISAGREES"
        if diff:
            res["status"] = "failed"
            res["notes"].append(f"cache verify: the rerun disagrees with the cached verdict (key {key[:16]}...): "
                                + "; ".join(diff[:4]))
            pc.error(f"frama-c/{name}: rerun disagrees with the cached verdict: {diff[0]}")
            cache.discard(key)
    cache.store(key, "frama-c", comps, res)
    res_file.write_text(json.dumps(res, indent=1) + "\n")
    if not timed_out and rc == 0 and res["status"] == "proved":
        stamp_file.write_text(stamp)
    else:
        stamp_file.unlink(missing_ok=True)
    return res


KEEP = ("proof", "model", "tool", "status", "properties", "failed", "seconds", "coverage",
        "notes", "counterexamples", "goals_per_function", "failed_goals", "alarms",
        "contracts_unknown", "hypotheses_by_cbmc", "relational_by_cbmc", "by_spec_cbmc", "reused", "reuse",
        "cache_key")


def collect(ctx: Ctx, names: list[str]) -> list[dict[str, Any]]:
    """results.json and eva_ranges.json of the configuration, from each analysis' result.json
    (the analyses of this run; results.json keeps the other names' last results)."""
    results = {n: json.loads((ctx.out / n / "result.json").read_text()) for n in names
               if (ctx.out / n / "result.json").exists()}
    res_path = ctx.out / "results.json"
    old = []
    if res_path.exists():
        old = [r for r in json.loads(res_path.read_text()) if r["proof"].split("/", 1)[1] not in results]
    out = old + [{k: r[k] for k in KEEP if k in r} for r in results.values()]
    out.sort(key=lambda r: r["proof"])
    res_path.write_text(json.dumps(out, indent=1) + "\n")
    ranges = [x for n in names if n in results for x in results[n].get("ranges", [])]
    if ranges or not (ctx.out / "eva_ranges.json").exists():
        (ctx.out / "eva_ranges.json").write_text(json.dumps(ranges, indent=1) + "\n")
    return [results[n] for n in names if n in results]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description="Frama-C analyses of one configuration")
    ap.add_argument("pairs", nargs="*", help="KEY=VALUE configuration (as for make)")
    ap.add_argument("--only", default="", help="regular expression on analysis names")
    ap.add_argument("--force", action="store_true", help="ignore the stamps and the proof cache")
    ap.add_argument("--jobs", type=int, default=2,
                    help="analyses run at once, and prover processes per WP analysis (-wp-par)")
    ap.add_argument("--list", action="store_true", help="list the analyses")
    ap.add_argument("--prepare", action="store_true", help="only generate the ACSL copies and headers")
    ap.add_argument("--task", help="run one analysis (prepared before) and write its result.json")
    ap.add_argument("--collect", action="store_true", help="write results.json and eva_ranges.json")
    ns = ap.parse_args(argv)
    pairs = config.cli_pairs(ns.pairs)
    table = analyses()
    if ns.list:
        print("\n".join(table))
        return 0
    if shutil.which(FRAMAC) is None:
        print("frama-c: not installed (make setup)", file=sys.stderr)
        return 2
    # --jobs 1 inside make prove, where each analysis is one of the proof tasks beside CBMC
    ctx = Ctx(pairs, wp_par=max(1, ns.jobs))
    ctx.out.mkdir(parents=True, exist_ok=True)
    if ns.collect:
        collect(ctx, list(table))
        return 0
    if ns.task:
        if ns.task not in table:
            print(f"frama-c: no analysis {ns.task!r} (--list)", file=sys.stderr)
            return 2
        run_analysis(ctx, ns.task, table[ns.task], ns.force)
        return 0
    ctx.prepare()
    if ns.prepare:
        return 0
    t0 = time.monotonic()
    names = [n for n in table if re.search(ns.only, n)]
    print(f"frama-c: {len(names)} analyses, configuration {ctx.name}", flush=True)
    # Eva is single-threaded: it runs beside the WP analyses (which use -wp-par JOBS).
    with cf.ThreadPoolExecutor(max_workers=max(1, ns.jobs)) as ex:
        futs = {ex.submit(run_analysis, ctx, n, table[n], ns.force): n for n in names}
        for f in cf.as_completed(futs):
            n = futs[f]
            r = f.result()
            extra = f", {r['alarms']} alarms" if "alarms" in r else ""
            reuse = {"cache": "  (cache)", "unchanged": "  (unchanged)"}.get(r.get("reuse") or "", "")
            print(f"  frama-c/{n:<12} {r['status']:<8} {r['properties'] - r.get('failed', 0):>5}/"
                  f"{r['properties']:<5} {r['seconds']:>7.1f} s{extra}{reuse}", flush=True)
            for note in r["notes"]:
                if note.startswith(("unproved goal", "harness assertion", "frama-c exited")):
                    print(f"      {note[:200]}")
    ordered = collect(ctx, names)
    bad = [r for r in ordered if r["status"] != "proved"]
    print(f"frama-c: {len(ordered) - len(bad)} of {len(ordered)} analyses proved, "
          f"{time.monotonic() - t0:.0f} s; {(ctx.out / 'results.json').relative_to(TOP)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
