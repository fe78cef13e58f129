"""Readers of the report's inputs.  Each returns plain data and says where it came from;
a missing input is None (the caller decides whether to run its producer)."""
from __future__ import annotations

import glob
import json
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[1]
REPORTS = TOP / "reports"


def _load(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def proofs(cfg_name: str, summary: Path | None = None, only_summary: bool = False) -> dict[str, Any] | None:
    """make prove's results for one configuration.

    The per-proof results (build/cfg/<cfg>/proofs/<group>/<proof>/<model>/result.json, what
    prove.py's make-cached runs leave) are complete even after a partial run (ONLY=);
    summary.json adds Frama-C and the cross-tool check when it is of this configuration.
    only_summary: just that summary's proofs (a sweep's subset)."""
    results: dict[tuple[str, str, str], dict[str, Any]] = {}
    for f in [] if only_summary else sorted(glob.glob(str(TOP / "build" / "cfg" / cfg_name / "proofs" / "*" / "*" / "*" / "result.json"))):
        r = _load(Path(f))
        if not r:
            continue
        parts = Path(f).parts
        r["proof"] = f"{parts[-4]}/{parts[-3]}"
        results[(r["proof"], r.get("model", parts[-2]), "cbmc")] = r
    summ = _load(summary or REPORTS / "prove" / "summary.json")
    src = ["per-proof result.json"] if results else []
    if summ and summ.get("configuration") == cfg_name:
        for r in summ.get("proofs", []):
            results[(r["proof"], r.get("model", ""), r.get("tool", "cbmc"))] = r
        src.append("reports/prove/summary.json")
    if not results:
        return None
    return {"results": list(results.values()), "sources": src,
            "summary_ok": (summ or {}).get("ok") if summ and summ.get("configuration") == cfg_name else None,
            "wall_seconds": (summ or {}).get("wall_seconds")}


def eva(cfg_name: str) -> list[dict[str, Any]] | None:
    return _load(TOP / "build" / "framac" / cfg_name / "eva_ranges.json")


def fuzz(dir_: Path | None = None) -> tuple[dict[str, Any] | None, dict[str, Any] | None]:
    d = dir_ or REPORTS / "fuzz"
    return _load(d / "summary.json"), _load(d / "observed_ranges.json")


def function_errors(dir_: Path | None = None) -> dict[str, Any] | None:
    """The function-level replay's errors (fuzz/functions.py)."""
    return _load((dir_ or REPORTS / "fuzz") / "function_errors.json")


def accuracy() -> dict[str, Any] | None:
    for name in ("accuracy.json", "accuracy-quick.json"):
        a = _load(REPORTS / name)
        if a:
            a["file"] = f"reports/{name}"
            return a
    return None
