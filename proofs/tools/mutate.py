#!/usr/bin/env python3
"""Apply a mutation (a seeded hazard) to copies of firmware sources.

    mutate.py MUTATION.json OUTDIR SRC...

MUTATION.json: a list of {"file": "cov.c", "find": "<regular expression>", "replace": "...",
"count": 1}.  Every SRC is copied to OUTDIR (mutated where a rule names it) and the paths of
the copies are printed, in order, for the proof's Makefile to compile.  A rule that matches
nothing is an error: a mutation must change the code it claims to change.
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path


def apply(rules: list[dict], name: str, text: str) -> str:
    for r in rules:
        if r["file"] != name:
            continue
        new, n = re.subn(r["find"], r["replace"], text, count=r.get("count", 0))
        if n == 0:
            raise SystemExit(f"mutate: {r['find']!r} matches nothing in {name}")
        text = new
    return text


def main(argv: list[str]) -> int:
    rules = json.loads(Path(argv[0]).read_text())
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for src in map(Path, argv[2:]):
        text = apply(rules, src.name, src.read_text())
        dst = out / src.name
        if not dst.exists() or dst.read_text() != text:
            dst.write_text(text)
        paths.append(str(dst))
    print(" ".join(paths))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
