"""One configuration's report document (the content of reports/overflow.json)."""
from __future__ import annotations

import datetime
from pathlib import Path
from typing import Any

from iqp import config
from reference.params import from_cfg

from . import collect, quantities
from .derive import derive_all

SCHEMA_VERSION = 1


def document(cfg: config.QConfig, prove_summary: Path | None = None, fuzz_dir: Path | None = None) -> dict[str, Any]:
    res = config.resolve(cfg)
    derived = derive_all(from_cfg(cfg, quantized=False))
    proofs = collect.proofs(cfg.name, prove_summary, only_summary=prove_summary is not None)
    eva = collect.eva(cfg.name)
    fsum, fobs = collect.fuzz(fuzz_dir)
    if fuzz_dir is None and (not fsum or fsum.get("config") != cfg.name):
        # make fuzz ran another configuration: a sweep's bounded fuzz of this one will do
        alt = collect.TOP / "build" / "report" / "sweep" / cfg.name / "fuzz"
        if (alt / "summary.json").exists():
            fsum, fobs = collect.fuzz(alt)
            fuzz_dir = alt
    ferr = collect.function_errors(fuzz_dir)
    if fuzz_dir is None and (not ferr or ferr.get("config") != cfg.name):
        ferr = replay_functions(cfg)
    ctx = quantities.Context(cfg, res, derived, proofs, eva, fsum, fobs, ferr)
    qs = quantities.build(ctx)
    doc: dict[str, Any] = {
        "schema": SCHEMA_VERSION,
        "generated": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "configuration": cfg.name, "q": cfg.q, "angle_unit": "deg" if cfg.angle_deg else "rad",
        "config_problems": res.problems,
        "inputs": {
            "proofs": proofs["sources"] if proofs else None,
            "eva": f"build/framac/{cfg.name}/eva_ranges.json" if eva else None,
            "fuzz": str(fuzz_dir or "reports/fuzz") if ctx.fuzz_summary else None,
            "function_replay": "reports/fuzz/function_errors.json" if ctx.function_errors else None,
        },
        "quantities": qs,
        "completeness": completeness(qs),
        "proof_summary": proof_summary(proofs),
        "fuzz_summary": fuzz_summary(ctx.fuzz_summary),
        "accuracy": accuracy_table(collect.accuracy()),
        "robustness": robustness(),
    }
    return doc


def replay_functions(cfg: config.QConfig) -> dict[str, Any]:
    """Run the function-level replay of this configuration (fuzz/functions.py, about a minute)
    and keep its result beside the campaign's in reports/fuzz/."""
    from fuzz import functions

    print(f"report: no function replay of {cfg.name}: running it ({functions.SAMPLES} calls per function)")
    r = functions.run(cfg.make_args(), functions.SAMPLES, seed=0)
    functions.save(r)
    return r


# the fields every quantity should have (the report issue's list); None means not filled
REQUIRED_FIELDS = ("contract_min", "contract_max", "derived_min", "derived_max", "proven_min", "proven_max",
                   "observed_min", "observed_max", "headroom_bits", "lsb_physical", "max_error_lsb", "min_safe_q")


def completeness(qs: list[dict[str, Any]]) -> dict[str, Any]:
    """Which quantities leave which required fields unfilled (each row's *_source says why)."""
    unfilled = {f: [q["name"] for q in qs if q.get(f) is None] for f in REQUIRED_FIELDS}
    return {"quantities": len(qs), "unfilled": {f: n for f, n in unfilled.items() if n}}


def proof_summary(p: dict[str, Any] | None) -> dict[str, Any] | None:
    if not p:
        return None
    rows = sorted(p["results"], key=lambda r: (r.get("proof", ""), r.get("model", ""), r.get("tool", "")))
    count: dict[str, int] = {}
    for r in rows:
        count[r.get("status", "?")] = count.get(r.get("status", "?"), 0) + 1
    fails = [{"proof": r["proof"], "model": r.get("model"), "tool": r.get("tool", "cbmc"), "status": r.get("status"),
              "expect": r.get("expect"),
              "counterexample": (r.get("counterexamples") or [{}])[0].get("values", {})}
             for r in rows if r.get("status") not in ("proved", "expected-failure")]
    return {"sources": p["sources"], "counts": count, "total": len(rows), "not_proved": fails,
            "negative": [{"proof": r["proof"], "model": r.get("model"), "status": r.get("status")}
                         for r in rows if r.get("expect") == "fail"],
            "wall_seconds": p.get("wall_seconds")}


def fuzz_summary(s: dict[str, Any] | None) -> dict[str, Any] | None:
    if not s:
        return None
    worst = sorted(s.get("max_error", {}).items(), key=lambda kv: -kv[1]["lsb"])[:10]
    me = s.get("max_error", {})
    pos = [v["physical"] for k, v in me.items() if k.split(".")[-1] in ("x", "y") and not k.startswith("fix.")]
    hd = [v["physical"] for k, v in me.items() if k.split(".")[-1] == "theta" and not k.startswith("fix.")]
    return {"max_pos_err_m": max(pos) if pos else None, "max_heading_err_rad": max(hd) if hd else None,
            "examples": s.get("examples"), "ticks": s.get("ticks"), "seconds": s.get("seconds"),
            "ticks_per_second": s.get("ticks_per_second"), "regimes": s.get("regimes"),
            "failures": len(s.get("failures", [])),
            "largest_errors": [{"stage": k, "lsb": v["lsb"], "physical": v["physical"]} for k, v in worst]}


def robustness() -> dict[str, Any] | None:
    """Issue 6's robustness section (mutants/robustness.py gathers it from the runs' own
    reports: make fuzz, make fuzz-radio, make soak, make mutants); None if none was made."""
    from mutants import robustness as rb

    d = rb.gather()
    return d if d["sources"] else None


def accuracy_table(a: dict[str, Any] | None) -> dict[str, Any] | None:
    if not a:
        return None
    rows = [{"function": r["function"], "q": r["q"], "max_err_lsb": r["max_err_lsb"], "samples": r.get("samples"),
             "exhaustive": r.get("exhaustive"), "domain": r.get("domain")} for r in a.get("rows", [])]
    return {"file": a["file"], "configuration": a.get("configuration"), "bound_lsb": a.get("bound_lsb"), "rows": rows}
