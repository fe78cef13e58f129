#!/usr/bin/env python3
"""Structural checks of the proof suite (run by make prove; exits 1 on a problem).

1. Every harness calls the function its Makefile names as FUNCTION.
2. Every FUNCTION has a contract (REQUIRES/ENSURES/ASSIGNS) in a firmware header.
3. Every contract used by replacement (USES) has its own enforcement proof: a positive proof
   folder whose FUNCTION is that function.
4. Every contracted function of the firmware headers (and the static helpers contracted in
   firmware/src) is either proven or listed in UNPROVEN below with the reason.
5. Every function with an ENSURES_BITS clause (a bit-precise fact that WP takes as a
   hypothesis, contracts.h) has its own CBMC enforcement proof.
6. Every function with an ENSURES_WP clause (a nonlinear fact CBMC does not see, contracts.h)
   is proved by one of the WP analyses of proofs/frama-c/run_framac.py.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

TOP = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(TOP / "tools"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import gen_acsl  # noqa: E402  (tools/gen_acsl.py: the contract parser)
from proofdirs import make_vars, proof_dirs, proof_name  # noqa: E402



def wp_proved() -> set[str]:
    """The functions the WP analyses of proofs/frama-c/run_framac.py prove."""
    sys.path.insert(0, str(TOP / "proofs" / "frama-c"))
    import run_framac  # noqa: E402  (proofs/frama-c is not on the path until here)
    return run_framac.wp_functions()


# Contracted functions with no proof of their own, and why.
UNPROVEN = {
    "iq_sin_q": "TI API (_IQNsin); the firmware calls iq_sincos_q",
    "iq_cos_q": "TI API (_IQNcos); the firmware calls iq_sincos_q",
    "iq_sin_pu": "TI API (_IQNsinPU); not called by the firmware",
    "iq_cos_pu": "TI API (_IQNcosPU); not called by the firmware",
    "iq_atan2_pu": "TI API (_IQNatan2PU); not called by the firmware",
    "mat3_mul": "dense product for the benchmarks; the EKF uses cov_propagate",
    "mat3_mul_abt": "dense product for the benchmarks; the EKF uses cov_propagate",
    "round_shift": "static helper of iqmath.c: contract proved by WP (frama-c/wp-iqmath-div); "
                   "every CBMC proof of its callers inlines it",
    "q63_to_iq": "static helper of iqmath.c: contract proved by WP (frama-c/wp-iqmath-q63); "
                 "every CBMC proof of its callers inlines it",
}


def contracted_functions(clause: str = "REQUIRES|ENSURES_BITS|ENSURES_WP|ENSURES|ASSIGNS") -> set[str]:
    """Functions with a contract in firmware/include/*.h or firmware/src/*.c (static helpers);
    with clause="ENSURES_BITS", those with a bit-precise clause.  The contracts are read by
    gen_acsl.contracts, the one parser of the contract syntax (clauses nest to any depth)."""
    names: set[str] = set()
    kinds = set(clause.split("|"))
    files = sorted((TOP / "firmware" / "include").glob("*.h")) + sorted((TOP / "firmware" / "src").glob("*.c"))
    for h in files:
        for c in gen_acsl.contracts(h.read_text(), h.name):
            if any(k in kinds for k, _ in c.clauses):
                names.add(c.function)
    return names


def main() -> int:
    problems: list[str] = []
    proofs = proof_dirs(TOP)
    enforced: dict[str, list[str]] = {}
    uses: dict[str, list[str]] = {}
    contracted = contracted_functions()
    for p in proofs:
        v = make_vars(p / "Makefile")
        name = proof_name(p)
        fn = v.get("FUNCTION", "")
        harness = (p / "harness.c").read_text()
        if fn:
            if not re.search(rf"\b{re.escape(fn)}\s*\(", harness):
                problems.append(f"{name}: harness does not call {fn}")
            if fn not in contracted:
                problems.append(f"{name}: {fn} has no contract in firmware/include")
            if v.get("EXPECT", "pass") == "pass":
                enforced.setdefault(fn, []).append(name)
        elif v.get("EXPECT", "pass") == "pass" and "__CPROVER_assert" not in harness and "ASSERT(" not in harness:
            problems.append(f"{name}: no FUNCTION and no assertion: the proof checks nothing")
        for u in v.get("USES", "").split():
            uses.setdefault(u, []).append(name)
    for u, users in sorted(uses.items()):
        if u not in enforced:
            problems.append(f"contract of {u} is used by {', '.join(users)} but has no enforcement proof")
    unproven = sorted(contracted - set(enforced) - set(UNPROVEN))
    for f in unproven:
        problems.append(f"{f} has a contract but no proof (prove it or list it in UNPROVEN)")
    for f in sorted(contracted_functions("ENSURES_BITS") - set(enforced)):
        problems.append(f"{f} has ENSURES_BITS clauses (WP's hypotheses) but no CBMC proof of them")
    for f in sorted(contracted_functions("ENSURES_WP") - wp_proved()):
        problems.append(f"{f} has ENSURES_WP clauses (CBMC does not see them) but no WP analysis proves them")
    print(f"check_proofs: {len(proofs)} proofs, {len(enforced)} contracts enforced, "
          f"{len(uses)} used by replacement, {len(UNPROVEN)} API contracts not used by the firmware")
    for p in problems:
        print(f"check_proofs: PROBLEM: {p}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
