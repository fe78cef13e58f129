#!/usr/bin/env python3
"""Size, stack and floating-point report of the no-FPU target build (make target-check).

    target_report.py ELF OBJDIR [--json OUT] [--stack-only]

* floating point: fails if the linked ELF holds any soft-float helper (__aeabi_f*, __aeabi_d*,
  __addsf3, ...) or libm function: the firmware proper must not use floating point;
* memory per module: text, data, bss of each object (arm-none-eabi-size);
* stack: worst case per function from GCC's -fcallgraph-info=su call graphs (.ci files):
  its own frame plus the deepest chain of callees; per module the worst of its functions;
  for the program, main's worst case plus the exception frame (32 bytes) plus the SysTick
  handler's worst case (the tick runs in the timer interrupt).  Calls into libgcc (64-bit
  division, memcpy) have no call-graph entry; LIBCALL_STACK bytes are added for them.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

LIBCALL_STACK = 64     # bytes: libgcc's __aeabi_ldivmod/__aeabi_uldivmod and memcpy frames
EXCEPTION_FRAME = 32   # bytes the Cortex-M0 pushes on an exception entry
RAM_BYTES = 8 * 1024

FLOAT_SYMBOLS = re.compile(
    r"^(__aeabi_[fd]\w*|__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|unord|fix|fixuns|float|"
    r"floatun|extend|trunc)[sdt]f\w*|__aeabi_[il]2[fd]|__aeabi_ui2[fd]|__aeabi_ul2[fd]|"
    r"sinf?|cosf?|tanf?|sqrtf?|atan2?f?|expf?|logf?|powf?|floorf?|ceilf?|fabsf?|fmodf?)$")


def nm_symbols(elf: Path) -> list[str]:
    out = subprocess.run(["arm-none-eabi-nm", str(elf)], check=True, capture_output=True, text=True).stdout
    return [line.split()[-1] for line in out.splitlines() if line.strip()]


def sizes(objdir: Path) -> dict[str, dict[str, int]]:
    objs = sorted(objdir.glob("*.o"))
    out = subprocess.run(["arm-none-eabi-size", *map(str, objs)], check=True, capture_output=True,
                         text=True).stdout.splitlines()[1:]
    res = {}
    for line in out:
        text, data, bss, *_rest, name = line.split()
        res[Path(name).stem] = {"text": int(text), "data": int(data), "bss": int(bss)}
    return res


def call_graph(objdir: Path) -> tuple[dict[str, int], dict[str, set[str]], dict[str, str]]:
    frame: dict[str, int] = {}
    calls: dict[str, set[str]] = {}
    module: dict[str, str] = {}
    for ci in sorted(objdir.glob("*.ci")):
        text = ci.read_text()
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
            name, label = m.group(1), m.group(2)
            sz = re.search(r"(\d+) bytes \((static|dynamic|bounded)", label)
            if sz:
                frame[name] = int(sz.group(1))
                module[name] = ci.stem
            calls.setdefault(name, set())
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', text):
            calls.setdefault(m.group(1), set()).add(m.group(2))
    return frame, calls, module


def worst_stack(fn: str, frame: dict[str, int], calls: dict[str, set[str]], memo: dict[str, int],
                path: tuple[str, ...] = ()) -> int:
    if fn in memo:
        return memo[fn]
    if fn in path:
        raise SystemExit(f"recursion through {' -> '.join(path + (fn,))}: no bounded stack")
    own = frame.get(fn)
    if own is None:  # a library function (libgcc, memcpy) or an external symbol
        memo[fn] = LIBCALL_STACK
        return LIBCALL_STACK
    deepest = max((worst_stack(c, frame, calls, memo, path + (fn,)) for c in calls.get(fn, ())),
                  default=0)
    memo[fn] = own + deepest
    return memo[fn]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("elf", type=Path, nargs="?")
    ap.add_argument("objdir", type=Path)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--stack-only", action="store_true", help="print the program's worst-case stack")
    ns = ap.parse_args(argv)
    frame, calls, module = call_graph(ns.objdir)
    memo: dict[str, int] = {}
    per_fn = {f: worst_stack(f, frame, calls, memo) for f in frame}
    program = per_fn.get("main", 0) + EXCEPTION_FRAME + per_fn.get("SysTick_Handler", 0)
    if ns.stack_only:
        print(program)
        return 0
    ok = True
    bad = [s for s in nm_symbols(ns.elf) if FLOAT_SYMBOLS.match(s)]
    if bad:
        print(f"target-check: FAIL: floating-point or libm symbols linked: {', '.join(sorted(bad))}")
        ok = False
    sz = sizes(ns.objdir)
    rows = []
    for mod in sorted(sz):
        fns = [f for f, m in module.items() if m == mod]
        stack = max((per_fn[f] for f in fns), default=0)
        rows.append((mod, sz[mod]["text"], sz[mod]["data"], sz[mod]["bss"], stack))
    tot = {k: sum(v[k] for v in sz.values()) for k in ("text", "data", "bss")}
    ram = tot["data"] + tot["bss"] + program
    print(f"{'module':<14}{'text':>8}{'data':>7}{'bss':>7}{'stack':>8}  (bytes; stack = worst case of the module's functions)")
    for r in rows:
        print(f"{r[0]:<14}{r[1]:>8}{r[2]:>7}{r[3]:>7}{r[4]:>8}")
    print(f"{'total':<14}{tot['text']:>8}{tot['data']:>7}{tot['bss']:>7}{program:>8}  (stack: main + exception frame + tick)")
    print(f"RAM: data + bss + stack = {ram} of {RAM_BYTES} bytes ({100 * ram / RAM_BYTES:.0f} %)")
    if ram > RAM_BYTES:
        print("target-check: FAIL: data, bss and stack exceed 8 KiB")
        ok = False
    if not bad:
        print("no floating-point or libm symbols in the image")
    if ns.json:
        ns.json.parent.mkdir(parents=True, exist_ok=True)
        ns.json.write_text(json.dumps({
            "modules": {r[0]: {"text": r[1], "data": r[2], "bss": r[3], "stack": r[4]} for r in rows},
            "total": tot, "stack_worst_case": program, "ram_used": ram, "ram_budget": RAM_BYTES,
            "float_symbols": bad, "functions_stack": per_fn}, indent=1) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
