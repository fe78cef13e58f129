#!/usr/bin/env python3
"""Generate the EKF's matrix products as straight-line code (10.7).

    gen_matrix.py            write firmware/include/matrix_gen.h and firmware/src/matrix_gen.c
    gen_matrix.py --check    exit 1 if the checked-in files differ (run by make test)
    gen_matrix.py --check --root DIR   the same for the copies under DIR

The thesis generated one C function per matrix product because the C28x compiler did not
unroll loops (10.7), including products with a transposed operand computed without forming
the transpose.  This generator does the same from a small symbolic description:

* dense products  C = A B  and  C = A Bᵀ  (3x3, any shift): the general case, used by the
  benchmarks against a loop version;
* the covariance prediction  P⁻ = A P Aᵀ  (4.8/10.11) with A = I + a13 e1 e3ᵀ + a23 e2 e3ᵀ:
  zero and unit entries of A are folded away at generation time, only the upper triangle of
  the symmetric result is computed, and Aᵀ is never formed (8 multiplications instead of 54);
* the covariance part of a scalar correction  P ← P − K (e_iᵀ P)  (4.11) for i = x, y, θ,
  saturated into the invariant ranges.

Every output element is one 64-bit sum of exact terms, rounded once (fx_round_shift64) and
narrowed once (iq_narrow), so each element carries at most half an LSB of rounding error.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

TOP = Path(__file__).resolve().parents[1]
OUT_H = TOP / "firmware" / "include" / "matrix_gen.h"
OUT_C = TOP / "firmware" / "src" / "matrix_gen.c"

COV_FIELD = {(0, 0): "xx", (0, 1): "xy", (0, 2): "xt", (1, 1): "yy", (1, 2): "yt", (2, 2): "tt"}


def cov(i: int, j: int) -> str:
    """The packed field of the symmetric covariance that holds entry (i, j)."""
    return "p->" + COV_FIELD[(min(i, j), max(i, j))]


@dataclass(frozen=True)
class Entry:
    """A matrix entry: the constant 0, the constant 1 (in the operand's format), or a C
    expression."""

    kind: str  # "zero", "one", "var"
    expr: str = ""


ZERO, ONE = Entry("zero"), Entry("one")


def var(e: str) -> Entry:
    return Entry("var", e)


@dataclass
class Term:
    """unit * x or a * b: an exact 64-bit contribution, before the final shift."""

    a: str
    b: str | None  # None: a unit term a * 2^shift

    def c(self, shift: str) -> str:
        if self.b is None:
            return f"iq_scale_up64({self.a}, {shift})"
        return f"(int64_t){self.a} * {self.b}"


def product_terms(a_row: list[Entry], b_col: list[Entry]) -> list[Term]:
    """The non-zero terms of one inner product, units folded."""
    terms: list[Term] = []
    for x, y in zip(a_row, b_col):
        if x.kind == "zero" or y.kind == "zero":
            continue
        if x.kind == "one" and y.kind == "one":
            raise ValueError("1*1 needs a format; not used here")
        if x.kind == "one":
            terms.append(Term(y.expr, None))
        elif y.kind == "one":
            terms.append(Term(x.expr, None))
        else:
            terms.append(Term(x.expr, y.expr))
    return terms


def sum_expr(terms: list[Term], shift: str) -> str:
    """One rounded, narrowed output element from exact terms."""
    if not terms:
        return "0"
    if len(terms) == 1 and terms[0].b is None:
        return terms[0].a  # a copy: exact, nothing to round
    body = " + ".join(t.c(shift) for t in terms)
    return f"iq_narrow(fx_round_shift64({body}, {shift}))"


# --------------------------------------------------------------------------------------
def gen_dense(transpose_b: bool) -> tuple[str, str]:
    name = "mat3_mul_abt" if transpose_b else "mat3_mul"
    what = "c = round(a bᵀ / 2^shift)" if transpose_b else "c = round(a b / 2^shift)"
    decl = f"""/* {what}, straight-line (10.7){'; bᵀ is never formed' if transpose_b else ''}.
 * Entries of a and b at most 2^30 in magnitude keep every 64-bit sum below 2^62; the
 * results must fit int32. */
void {name}(const int32_t a[3][3], const int32_t b[3][3], int32_t c[3][3], int shift)
    REQUIRES(1 <= shift && shift <= 30 && VALID_ARRAY(a, 3) && VALID_ARRAY(b, 3) && VALID_ARRAY(c, 3))
    REQUIRES(MAT3_BOUNDED(a, INT32_C(1) << 30) && MAT3_BOUNDED(b, INT32_C(1) << 30))
    ASSIGNS(c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]);
"""
    body = [f"void {name}(const int32_t a[3][3], const int32_t b[3][3], int32_t c[3][3], int shift)", "{"]
    for i in range(3):
        for j in range(3):
            a_row = [var(f"a[{i}][{k}]") for k in range(3)]
            b_col = [var(f"b[{j}][{k}]" if transpose_b else f"b[{k}][{j}]") for k in range(3)]
            body.append(f"    c[{i}][{j}] = {sum_expr(product_terms(a_row, b_col), 'shift')};")
    body.append("}")
    return decl, "\n".join(body) + "\n"


def gen_propagate() -> tuple[str, str]:
    """P⁻ = A P Aᵀ for the Jacobian (10.11)."""
    a = [[ONE, ZERO, var("a13")], [ZERO, ONE, var("a23")], [ZERO, ZERO, ONE]]
    pm = [[var(cov(i, j)) for j in range(3)] for i in range(3)]
    lines = ["void cov_propagate(cov_t *p, int32_t a13, int32_t a23)", "{",
             "    /* T = A P: only the entries that the upper triangle of T Aᵀ reads. */"]
    needed = {(i, k) for i in range(3) for j in range(i, 3) for k in range(3)
              if a[j][k].kind != "zero"}
    t: list[list[Entry]] = [[ZERO] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            if (i, j) not in needed:
                continue
            terms = product_terms(a[i], [pm[k][j] for k in range(3)])
            if len(terms) == 1 and terms[0].b is None:
                t[i][j] = var(terms[0].a)  # an alias of P: no temporary
            else:
                lines.append(f"    const int32_t t{i}{j} = {sum_expr(terms, 'Q_TRIG')};")
                t[i][j] = var(f"t{i}{j}")
    lines.append("    /* P = T Aᵀ, upper triangle only (the result is symmetric); Aᵀ is not formed. */")
    outs = []
    for i in range(3):
        for j in range(i, 3):
            terms = product_terms(t[i], a[j])  # row j of A is column j of Aᵀ
            outs.append((cov(i, j), sum_expr(terms, "Q_TRIG")))
    # New values first, then the stores: an output may read an old entry through an alias.
    for n, (dst, src) in enumerate(outs):
        if dst != src:
            lines.append(f"    const int32_t n{n} = {src};")
    # probes of the observe build (observe.h: nothing in any other build)
    temps = [f"t{i}{j}" for i in range(3) for j in range(3) if t[i][j].expr == f"t{i}{j}"]
    temps += [f"n{n}" for n, (dst, src) in enumerate(outs) if dst != src]
    lines += [f'    OBSERVE("cov_propagate", "{v}", {v});' for v in temps]
    for n, (dst, src) in enumerate(outs):
        if dst != src:
            lines.append(f"    {dst} = n{n};")
    lines.append("}")
    decl = """/* P⁻ = A P Aᵀ (4.8) with the Jacobian A of (10.11): A = I except A13 = a13, A23 = a23,
 * the entries summed over the predictions since P was last propagated (ekf.h).
 * a13, a23 in Q_TRIG; P in Q_COV. */
void cov_propagate(cov_t *p, int32_t a13, int32_t a23)
    REQUIRES(VALID(p) && COV_OK(p) && IN_RANGE(JACOBIAN_SUM, a13) && IN_RANGE(JACOBIAN_SUM, a23))
    ASSIGNS(*p)
    ENSURES(COV_PRED_OK(p));
"""
    return decl, "\n".join(lines) + "\n"


def gen_update(axis: int, name: str) -> tuple[str, str]:
    """P ← P − K (e_axisᵀ P), with the row e_axisᵀ P read before any entry changes."""
    lines = [f"int cov_update_{name}(cov_t *p, const int32_t k[3])", "{",
             f"    /* The prior row {axis} of P: the update reads it after writing entries of it. */"]
    for j in range(3):
        lines.append(f"    const int32_t r{j} = {cov(axis, j)};")
    lines += ["    int clipped = 0;", "    int64_t v;"]
    for i in range(3):
        for j in range(i, 3):
            # entry (i, j) -= K_i * r_j  (K in Q_GAIN); symmetric because K_i r_j = K_j r_i
            # in exact arithmetic (K = P e / S); computing the upper triangle keeps P exactly
            # symmetric in fixed point.
            kind = "DIAG" if i == j else "OFF"
            lines.append(f"    v = (int64_t){cov(i, j)} - fx_round_shift64((int64_t)k[{i}] * r{j}, Q_GAIN);")
            lines.append(f'    OBSERVE("cov_update_{name}", "v", v);')
            lines.append(f"    clipped += COV_{kind}_CLIPS(v);")
            lines.append(f"    {cov(i, j)} = cov_sat_{kind.lower()}(v);")
    lines += ["    return clipped;", "}"]
    decl = f"""/* Covariance part of a scalar correction of the {name} component (4.11): P ← P − K Pᵢ.,
 * K in Q_GAIN (|K| <= K_MAX), results saturated into the invariant ranges; returns how many
 * entries the saturation changed. */
int cov_update_{name}(cov_t *p, const int32_t k[3])
    REQUIRES(VALID(p) && COV_OK(p) && VALID_ARRAY(k, 3))
    REQUIRES(IN_RANGE(GAIN, k[0]) && IN_RANGE(GAIN, k[1]) && IN_RANGE(GAIN, k[2]))
    ASSIGNS(*p)
    ENSURES(COV_OK(p) && 0 <= RESULT && RESULT <= 6);
"""
    return decl, "\n".join(lines) + "\n"


HEADER_TOP = """/* GENERATED by tools/gen_matrix.py - do not edit (make test fails when it is stale).
 * The EKF's matrix products as straight-line code (10.7). */
#ifndef IQP_MATRIX_GEN_H
#define IQP_MATRIX_GEN_H

#include <stdint.h>

#include "contracts.h"
#include "cov.h"

#define MAT3_BOUNDED(m, b)                                                                  \\
    (ABS_LE((m)[0][0], b) && ABS_LE((m)[0][1], b) && ABS_LE((m)[0][2], b) &&                \\
     ABS_LE((m)[1][0], b) && ABS_LE((m)[1][1], b) && ABS_LE((m)[1][2], b) &&                \\
     ABS_LE((m)[2][0], b) && ABS_LE((m)[2][1], b) && ABS_LE((m)[2][2], b))

"""

SOURCE_TOP = """/* GENERATED by tools/gen_matrix.py - do not edit (make test fails when it is stale). */
#include "matrix_gen.h"

#include "IQmathLib.h"
#include "fxp.h"
#include "observe.h"

"""


def render() -> tuple[str, str]:
    parts = [gen_dense(False), gen_dense(True), gen_propagate(),
             gen_update(0, "x"), gen_update(1, "y"), gen_update(2, "theta")]
    h = HEADER_TOP + "\n".join(d for d, _ in parts) + "\n#endif /* IQP_MATRIX_GEN_H */\n"
    c = SOURCE_TOP + "\n".join(b for _, b in parts)
    return h, c


def main(argv: list[str]) -> int:
    h, c = render()
    # --root DIR: check (or write) the files under DIR instead of this tree (the negative
    # test checks a stale copy without touching the sources the proofs depend on)
    root = TOP
    if "--root" in argv:
        i = argv.index("--root")
        root, argv = Path(argv[i + 1]), argv[:i] + argv[i + 2:]
    outs = ((root / OUT_H.relative_to(TOP), h), (root / OUT_C.relative_to(TOP), c))
    if argv == ["--check"]:
        stale = [p for p, t in outs if not p.exists() or p.read_text() != t]
        for p in stale:
            print(f"{p} is stale: run tools/gen_matrix.py", file=sys.stderr)
        return 1 if stale else 0
    for p, t in outs:  # unchanged files keep their time stamp (make prove reruns nothing)
        if not p.exists() or p.read_text() != t:
            p.write_text(t)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
