"""make report: python -m report [--sweep SPEC] [--shard i/N] [--baseline FILE|REF] [Q_*=.. pairs]"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from iqp import config

from . import baseline, build, render, sweep

TOP = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=TOP / "reports")
    ap.add_argument("--sweep", default="")
    ap.add_argument("--shard", default="")
    ap.add_argument("--sweep-jobs", type=int, default=1, help="configurations at once")
    ap.add_argument("--prove-jobs", type=int, default=1)
    ap.add_argument("--fuzz-ticks", type=int, default=1500)
    ap.add_argument("--fuzz-worlds", type=int, default=64)
    ap.add_argument("--baseline", default="")
    ap.add_argument("pairs", nargs="*")
    ns = ap.parse_args(argv)
    pairs = config.cli_pairs(ns.pairs)
    cfg = config.parse_q_overrides(pairs)
    doc = build.document(cfg)
    if ns.sweep:
        part = sweep.run(ns.sweep, ns.shard or None, ns.sweep_jobs, ns.fuzz_ticks, ns.fuzz_worlds, ns.prove_jobs)
        print(f"sweep part -> {part.relative_to(TOP)}")
        doc["sweep"] = sweep.merge(ns.sweep)
    if ns.baseline:
        base, label = baseline.load(ns.baseline)
        doc["diff"] = baseline.diff(doc, base, label)
    paths = render.write_all(doc, ns.out)
    missing = [q["name"] for q in doc["quantities"] if q["kind"] == "contract" and
               any(q.get(k) is None for k in ("derived_max", "proven_max"))]
    print(f"report: {len(doc['quantities'])} quantities of {cfg.name}; " +
          ", ".join(str(p.relative_to(TOP)) if p.is_relative_to(TOP) else str(p) for p in paths))
    if missing:
        print(f"  without a derived or proven bound: {', '.join(missing)}")
    for field, names in doc["completeness"]["unfilled"].items():
        print(f"  {field} not filled for {len(names)} of {len(doc['quantities'])}: " + ", ".join(names[:8])
              + (", ..." if len(names) > 8 else ""))
    if doc.get("diff"):
        print(f"  against {doc['diff']['baseline']}: {len(doc['diff']['changes'])} quantities changed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
