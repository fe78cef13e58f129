"""The diff against a baseline report: BASELINE=<overflow.json> or a git ref (whose
reports/overflow.json is read with `git show`, so the baseline is whatever was committed)."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

TOP = Path(__file__).resolve().parents[1]
FIELDS = ("headroom_bits", "contract_min", "contract_max", "derived_min", "derived_max", "proven_min",
          "proven_max", "observed_min", "observed_max", "max_error_lsb", "underflow", "min_safe_q", "q", "proof_status")
REL = 1e-9  # floats are compared relative to their size: a change of a printed digit is a change


def load(spec: str) -> tuple[dict[str, Any], str]:
    p = Path(spec)
    if p.exists():
        return json.loads(p.read_text()), str(p)
    r = subprocess.run(["git", "-C", str(TOP), "show", f"{spec}:reports/overflow.json"], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"BASELINE={spec}: neither a file nor a git ref with reports/overflow.json ({r.stderr.strip()})")
    return json.loads(r.stdout), f"{spec}:reports/overflow.json"


def _differs(a: Any, b: Any) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return abs(a - b) > REL * max(abs(a), abs(b), 1e-300)
    return a != b


def diff(new: dict[str, Any], base: dict[str, Any], label: str) -> dict[str, Any]:
    old = {q["name"]: q for q in base.get("quantities", [])}
    changes = []
    for q in new["quantities"]:
        o = old.get(q["name"])
        if o is None:
            changes.append({"name": q["name"], "fields": {"added": (None, q["q"])}})
            continue
        f = {k: (o.get(k), q.get(k)) for k in FIELDS if _differs(o.get(k), q.get(k))}
        if f:
            changes.append({"name": q["name"], "fields": f})
    removed = sorted(set(old) - {q["name"] for q in new["quantities"]})
    # headroom changes first: they are what a Q-format change is about
    changes.sort(key=lambda c: (0 if "headroom_bits" in c["fields"] else 1, c["name"]))
    return {"baseline": label, "baseline_configuration": base.get("configuration"), "changes": changes,
            "removed": removed}
