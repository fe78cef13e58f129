"""IQmathLib.h as a drop-in for TI's library (issue 16).

(a) the whole API: every family of TI's C28x header for every N it defines, and the MSPM0
    names, exist with their arity (reference/iqapi.py lists them from TI's headers);
(b) the conversions and shifts are constant expressions (static initialisers), GLOBAL_IQ is
    honoured, contradicting or unsupported configurations are rejected;
(c) the semantics: C28x by default, the MSPM0 library's with IQP_SEMANTICS=IQP_MSPM0, on the
    edge cases of docs/accuracy.md;
(d) the new functions (exp, log, asin, acos, isqrt, imag) bit for bit against their exact
    truth (correctly rounded), the text conversions against exact references, their constants;
(e) the namespace: a client defining ASSERT, IN, MIN, MAX, Q_POS, IMPLIES before or after the
    include builds as C99 and C++ with -Wall -Wextra -Werror, and the header defines only TI's
    names and the reserved prefixes;
(f) the new sources build for the Cortex-M0 without floating point and for 16-bit int, and run
    clean under clang's sanitizers;
(g) negative tests: each checker above rejects a deliberately wrong variant.
"""
from __future__ import annotations

import random
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Callable, Iterable, Sequence

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from iqp.binding import load
from reference import iqapi
from reference.iqapi import C28X, INT32_MAX, INT32_MIN, MSPM0

TOP = Path(__file__).resolve().parents[1]
INC = TOP / "firmware" / "include"
SRC = TOP / "firmware" / "src"
IQ_SOURCES = [SRC / "iqmath.c", SRC / "iqmath_ext.c", SRC / "iqmath_text.c"]
FW = load()
LIB, FFI = FW.lib, FW.ffi
HYP = settings(derandomize=True, max_examples=400, deadline=None)
STRICT = ["-Wall", "-Wextra", "-Werror", "-Wpedantic"]


# ---- building small C programs against the header --------------------------------------------

@pytest.fixture(scope="module")
def iq_objects(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    """The IQ layer's sources compiled on their own (as `make iqmath` does): gcc, C99, strict."""
    out = tmp_path_factory.mktemp("iqobj")
    objs = []
    for src in IQ_SOURCES:
        obj = out / (src.stem + ".o")
        subprocess.run(["gcc", "-std=c99", "-O1", *STRICT, "-Wconversion", f"-I{INC}", "-c",
                        str(src), "-o", str(obj)], check=True)
        objs.append(obj)
    return objs


def build(tmp_path: Path, code: str, objs: Sequence[Path], flags: Iterable[str] = (),
          cxx: bool = False, name: str = "client") -> subprocess.CompletedProcess:
    src = tmp_path / (name + (".cpp" if cxx else ".c"))
    src.write_text(code)
    exe = tmp_path / name
    cmd = (["g++", "-std=c++11"] if cxx else ["gcc", "-std=c99"]) + [*STRICT, *flags, f"-I{INC}",
                                                                    str(src), *map(str, objs),
                                                                    "-o", str(exe)]
    return subprocess.run(cmd, capture_output=True, text=True)


def run(tmp_path: Path, code: str, objs: Sequence[Path], flags: Iterable[str] = (),
        cxx: bool = False, name: str = "client") -> str:
    r = build(tmp_path, code, objs, flags, cxx, name)
    assert r.returncode == 0, r.stderr[-3000:]
    return subprocess.run([str(tmp_path / name)], check=True, capture_output=True,
                          text=True).stdout


# ---- (a) the whole API ----------------------------------------------------------------------

def completeness_program(calls: dict[str, str], constants: Sequence[str], types: Sequence[str]) -> str:
    """A C program that calls every name with its arity, uses every constant and type, and
    prints a checksum (so that nothing is optimised away unchecked)."""
    lines = ['#include <stdio.h>', '#include "IQmathLib.h"', "int main(void)", "{",
             "    volatile _iq x = 3, y = 2;", "    volatile int32_t i = 3;",
             '    const char *s = "1.25";', "    char b[IQP_IQTOA_MAX];",
             "    double acc = 0;"]
    lines += [f"    acc += (double)({name}({args}));" for name, args in calls.items()]
    lines += [f"    acc += (double)({c});" for c in constants]
    lines += [f"    {{ {t} v = 0; acc += (double)v; }}" for t in types]
    lines += ['    printf("%g\\n", acc);', "    return 0;", "}"]
    return "\n".join(lines) + "\n"


def test_every_ti_family_exists_for_every_n(tmp_path: Path, iq_objects: list[Path]) -> None:
    """TI's C28x families for N = 1..30 (_IQtoQN/_QNtoIQ: 1..15) and the MSPM0 additions, each
    called with TI's arity; the program builds with -Werror and runs."""
    consts = iqapi.C28X_CONSTANTS + iqapi.MSPM0_CONSTANTS
    code = completeness_program(iqapi.api_calls(), consts, iqapi.C28X_TYPES)
    out = run(tmp_path, code, iq_objects, ["-Wno-unused-variable"])
    assert out.strip()
    print(f"{len(iqapi.families())} function families, {len(iqapi.api_calls())} names")


def test_completeness_check_detects_a_missing_family(tmp_path: Path, iq_objects: list[Path]) -> None:
    """Negative: a name the header does not define (TI's spelling with a typo) fails the build."""
    calls = dict(list(iqapi.api_calls().items())[:5])
    calls["_IQ24mpyI32fract"] = "x, i"
    r = build(tmp_path, completeness_program(calls, [], []), iq_objects)
    assert r.returncode != 0 and "_IQ24mpyI32fract" in r.stderr


# ---- (b) constant expressions and configuration ------------------------------------------------

CONST_PROGRAM = r"""
#include <stdio.h>
#include "IQmathLib.h"
static const _iq table[] = {
    _IQ24toIQ(_IQ24(0.5)), _IQtoIQ30(_IQ(-0.75)), _IQ30toIQ(_IQ30(-1.5)), _IQmpy2(_IQ(0.25)),
    _IQmpy64(_IQ(-0.125)), _IQdiv2(_IQ(-1.0)), _IQdiv64(_IQ(3.0)), _IQ15toIQ29(_IQ15(-0.5)),
    _IQ29toIQ15(_IQ29(1.25)), _Q15toIQ(16384), _IQtoQ15(_IQ(-0.5)), _IQ(-2.3456), _IQ1(0.75),
    MAX_IQ_POS, MAX_IQ_NEG, MIN_IQ_POS, MIN_IQ_NEG
};
int main(void)
{
    unsigned k;
    for (k = 0; k < sizeof table / sizeof table[0]; k++) {
        printf("%ld\n", (long)table[k]);
    }
    return 0;
}
"""


@pytest.mark.parametrize("cxx", [False, True], ids=["c99", "c++"])
def test_conversions_are_constant_expressions(tmp_path: Path, cxx: bool) -> None:
    """The issue's _IQ24toIQ(_IQ24(0.5)) and the other shift macros in a static initialiser
    (C99 requires constant expressions there), at GLOBAL_Q = 24; values as TI's macros give."""
    out = run(tmp_path, CONST_PROGRAM, [], cxx=cxx).split()
    q = 24
    expect = [1 << 23, -(3 << 28), -(3 << 23), 1 << 23, -(1 << 27), -(1 << 23), (3 << 24) >> 6,
              -(1 << 28), 5 << 13, (16384 << 24) >> 15, -(1 << 14), int(-2.3456 * 2 ** q), 1,
              INT32_MAX, INT32_MIN, 1, -1]
    assert [int(v) for v in out] == expect


GLOBAL_PROGRAM = r"""
#include <stdio.h>
#include "IQmathLib.h"
int main(void)
{
    printf("%d %d %ld %ld %ld\n", GLOBAL_Q, GLOBAL_IQ, (long)_IQ(1.0),
           (long)_IQmpy(_IQ(1.5), _IQ(2.0)), (long)_IQsqrt(_IQ(4.0)));
    return 0;
}
"""


def test_global_iq_is_honoured(tmp_path: Path, iq_objects: list[Path]) -> None:
    """MSPM0 code sets GLOBAL_IQ: the unsuffixed names then compute in that format."""
    out = run(tmp_path, GLOBAL_PROGRAM, iq_objects, ["-DGLOBAL_IQ=18"]).split()
    assert [int(v) for v in out] == [18, 18, 1 << 18, 3 << 18, 2 << 18]
    out = run(tmp_path, GLOBAL_PROGRAM, iq_objects, ["-DGLOBAL_Q=12", "-DGLOBAL_IQ=12"]).split()
    assert int(out[0]) == 12 and int(out[2]) == 1 << 12
    out = run(tmp_path, GLOBAL_PROGRAM, iq_objects).split()
    assert int(out[0]) == 24 and int(out[1]) == 24  # TI's default


@pytest.mark.parametrize("flags, message", [
    (["-DGLOBAL_Q=24", "-DGLOBAL_IQ=18"], "both set and differ"),
    (["-DGLOBAL_Q=31"], "1..30"),
    (["-DMATH_TYPE=FLOAT_MATH"], "IQ_MATH only"),
    (["-DIQP_SEMANTICS=3"], "IQP_SEMANTICS"),
])
def test_bad_configurations_are_rejected(tmp_path: Path, flags: list[str], message: str) -> None:
    r = build(tmp_path, GLOBAL_PROGRAM, [], flags)
    assert r.returncode != 0 and message in r.stderr


# ---- (c) the semantics switch -----------------------------------------------------------------

# reference/iqapi.py's EDGES: each row's value under IQP_C28X (TI's C28x documentation and
# library source, the row says which) and IQP_MSPM0 (TI's MSPM0 C code, measured where it is
# not a defect; docs/accuracy.md's table adds the MSPM0 code's own values).

def edge_values(tmp_path: Path, objs: list[Path], sem: str | None) -> list[object]:
    out = run(tmp_path, iqapi.edge_program(sem), objs)
    return iqapi.parse_edge_output(out)


@pytest.mark.parametrize("sem", ["IQP_C28X", "IQP_MSPM0"])
def test_edge_cases_follow_the_selected_semantics(tmp_path: Path, iq_objects: list[Path], sem: str) -> None:
    got = edge_values(tmp_path, iq_objects, sem)
    want = [e.c28x if sem == "IQP_C28X" else e.mspm0 for e in iqapi.EDGES]
    assert [(e.expr, g) for e, g in zip(iqapi.EDGES, got)] == \
        [(e.expr, w) for e, w in zip(iqapi.EDGES, want)]


def test_c28x_is_the_default(tmp_path: Path, iq_objects: list[Path]) -> None:
    assert edge_values(tmp_path, iq_objects, None) == [e.c28x for e in iqapi.EDGES]


def test_docs_edge_table_is_current(tmp_path: Path, iq_objects: list[Path]) -> None:
    """docs/accuracy.md's edge-case table (tools/iq_api_report.py) shows what the code gives
    now under both semantics."""
    doc = (TOP / "docs" / "accuracy.md").read_text()
    table = doc[doc.index("<!-- iq-api-edges:start"):doc.index("<!-- iq-api-edges:end")]
    from iq_api_report import fmt_edge

    for e, c, m in zip(iqapi.EDGES, edge_values(tmp_path, iq_objects, "IQP_C28X"),
                       edge_values(tmp_path, iq_objects, "IQP_MSPM0")):
        row = f"| `{e.expr}` | {fmt_edge(c)} | {fmt_edge(m)} |"
        assert row in table, row


def test_the_firmware_primitives_follow_the_default() -> None:
    """The firmware calls iq_div, iq_abs, iq_atan2 directly: C28x values."""
    assert LIB.iq_div(-(1 << 24), 0, 24) == INT32_MAX
    assert LIB.iq_abs(INT32_MIN) == INT32_MAX
    assert LIB.iq_atan2(0, 0, 24) == 0 and LIB.iq_atan2(0, -5, 29) > 0


# ---- (c2) the integer families, bit for bit --------------------------------------------------

INT_OPS = ("mpyIQX", "mpyI32", "mpyI32int", "mpyI32frac", "int", "frac", "abs", "convert")


def integer_driver() -> str:
    """A C program reading "op q a b c d" lines and printing the result of TI's per-N macro
    (_IQ{q}mpyIQX, _IQ{q}mpyI32, ..., _IQ{q}toIQ{b}) for each: the public names, not helpers."""
    calls = {
        "mpyIQX": "_IQ{q}mpyIQX(a, (int)b, (_iq)c, (int)d)", "mpyI32": "_IQ{q}mpyI32(a, (long)b)",
        "mpyI32int": "_IQ{q}mpyI32int(a, (long)b)", "mpyI32frac": "_IQ{q}mpyI32frac(a, (long)b)",
        "int": "_IQ{q}int(a)", "frac": "_IQ{q}frac(a)", "abs": "_IQ{q}abs(a)",
    }
    lines = ['#include <stdio.h>', '#include <stdlib.h>', '#include "IQmathLib.h"',
             "static long eval(int op, int q, _iq a, long long b, long long c, long long d)", "{",
             "    (void)b; (void)c; (void)d;", "    switch (op * 64 + q) {"]
    for k, op in enumerate(INT_OPS[:-1]):
        lines += [f"    case {k * 64 + q}: return (long)({calls[op].format(q=q)});" for q in iqapi.ALL_N]
    k = INT_OPS.index("convert")
    for m in iqapi.ALL_N:  # _IQ{m}toIQ{n}: n in b
        lines.append(f"    case {k * 64 + m}: switch ((int)b) {{")
        lines += [f"        case {n}: return (long)_IQ{m}toIQ{n}(a);" for n in iqapi.ALL_N if n != m]
        lines.append("        default: abort(); }")
    lines += ["    default: abort();", "    }", "}",
              "int main(void)", "{", "    int op, q; long long a, b, c, d;",
              '    while (scanf("%d %d %lld %lld %lld %lld", &op, &q, &a, &b, &c, &d) == 6) {',
              '        printf("%ld\\n", eval(op, q, (_iq)a, b, c, d));', "    }", "    return 0;", "}"]
    return "\n".join(lines) + "\n"


def integer_cases(seed: int, per_op: int) -> list[tuple[str, int, tuple[int, ...]]]:
    """Edges and random operands (log-uniform magnitudes, so small and large both occur) for
    every N, kept only where the result must fit (integer_truth is None otherwise)."""
    rng = random.Random(seed)

    def r32() -> int:
        return max(INT32_MIN, min(INT32_MAX, rng.choice((-1, 1)) * rng.randint(0, 1 << rng.randint(0, 31))))

    edges = [0, 1, -1, INT32_MAX, INT32_MIN, INT32_MIN + 1]
    out = []
    for op in INT_OPS:
        for k in range(per_op):
            q = rng.choice(list(iqapi.ALL_N))
            a = edges[k] if k < len(edges) else r32()
            if op == "mpyIQX":
                args = (a, rng.randint(1, 30), r32(), rng.randint(1, 30))
            elif op.startswith("mpyI32"):
                args = (a, r32() >> rng.randint(0, 31))
            elif op == "convert":
                args = (a, rng.choice([n for n in iqapi.ALL_N if n != q]))
            else:
                args = (a,)
            if all(iqapi.integer_truth(op, q, args, sem) is not None for sem in (C28X, MSPM0)):
                out.append((op, q, args))
    return out


def integer_results(tmp_path: Path, cases: list, sem: str, code: str | None = None) -> list[int]:
    r = build(tmp_path, code or integer_driver(), [], [f"-DIQP_SEMANTICS={sem}"], name="intops")
    assert r.returncode == 0, r.stderr[-3000:]
    text = "".join(f"{INT_OPS.index(op)} {q} {' '.join(map(str, (*args, 0, 0, 0)[:4]))}\n"
                   for op, q, args in cases)
    out = subprocess.run([str(tmp_path / "intops")], input=text, check=True, capture_output=True,
                         text=True).stdout.split()
    assert len(out) == len(cases)
    return [int(v) for v in out]


def check_integer_ops(tmp_path: Path, cases: list, sem: str, code: str | None = None) -> list:
    mode = C28X if sem == "IQP_C28X" else MSPM0
    got = integer_results(tmp_path, cases, sem, code)
    return [(op, q, args, g, iqapi.integer_truth(op, q, args, mode))
            for (op, q, args), g in zip(cases, got) if g != iqapi.integer_truth(op, q, args, mode)]


@pytest.mark.parametrize("sem", ["IQP_C28X", "IQP_MSPM0"])
def test_integer_families_exact(tmp_path: Path, sem: str) -> None:
    """_IQNmpyIQX, _IQNmpyI32, _IQNmpyI32int/frac, _IQNint/frac, _IQNabs and _IQMtoIQN are
    "exact" in IQmathLib.h: bit for bit against integer arithmetic (reference/iqapi.py's
    integer_truth), every N, 3,000 operand sets per family where the result must fit.  No
    tolerance: these are integer definitions."""
    cases = integer_cases(seed=16, per_op=3000)
    assert len(cases) > 6 * 3000  # the fit filter leaves most cases in
    bad = check_integer_ops(tmp_path, cases, sem)
    assert not bad, f"{len(bad)} results differ, e.g. {bad[:5]}"


def test_integer_check_detects_a_wrong_rounding(tmp_path: Path) -> None:
    """Negative: _IQNmpyI32int computed by floor where the C28x truncates toward zero (the
    MSPM0 rule, a plausible slip), and _IQNmpyIQX rounding (ties up) instead of flooring where
    it shifts right, are caught."""
    cases = integer_cases(seed=17, per_op=500)
    wrong = integer_driver().replace('#include "IQmathLib.h"', '#include "IQmathLib.h"\n'
                                     "#undef IQP_MPYI32INT\n"
                                     "#define IQP_MPYI32INT(a, b, q) iq_mpy_i32_int_floor((a), (b), (q))")
    bad = check_integer_ops(tmp_path, cases, "IQP_C28X", wrong)
    assert any(op == "mpyI32int" for op, *_ in bad)
    wrong = re.sub(r"_IQ(\d+)mpyIQX\(a, \(int\)b, \(_iq\)c, \(int\)d\)",
                   r"(_iq)(((long long)a * c + (((long long)b + d - \1) > 0 ? 1LL << (b + d - \1 - 1) : 0)) "
                   r">> ((b + d - \1) > 0 ? (b + d - \1) : 0))", integer_driver())
    bad = check_integer_ops(tmp_path, [c for c in cases if c[0] == "mpyIQX"], "IQP_C28X", wrong)
    assert bad


# ---- (d) the new functions, bit for bit -------------------------------------------------------

C_NEW = {"exp": LIB.iq_exp, "log": LIB.iq_log, "asin": LIB.iq_asin, "acos": LIB.iq_acos,
         "isqrt": LIB.iq_isqrt, "imag": LIB.iq_imag}


def unary_cases(name: str, q: int, n: int, seed: int) -> list[tuple[int, int]]:
    """Edges, the whole int32 range log-uniformly, the function's own domain uniformly, and
    the neighbourhoods of its exact points."""
    rng = random.Random(seed)
    one = 1 << q
    a = {0, 1, -1, 2, INT32_MAX, INT32_MIN, INT32_MIN + 1, one, -one, one - 1, one + 1, -one - 1,
         one // 2, one // 2 + 1, -(one // 2)}
    for _ in range(n // 3):
        b = rng.randint(0, 31)
        a.add(max(INT32_MIN, min(INT32_MAX, rng.choice((-1, 1)) * rng.randint(0, 1 << b))))
    if name in ("asin", "acos"):
        a |= {rng.randint(-one, one) for _ in range(n // 2)}
    elif name == "exp":  # the non-saturated, non-zero part: x in [-(q+1) ln 2, (31-q) ln 2]
        lo, hi = int(-(q + 2) * 0.7 * one), min(INT32_MAX, int((31 - q) * 0.7 * one))
        a |= {rng.randint(max(INT32_MIN, lo), hi) for _ in range(n // 2)}
    else:
        a |= {rng.randint(1, INT32_MAX) for _ in range(n // 2)}
    return [(x, q) for x in sorted(a)]


def check_bit_exact(name: str, fn: Callable[..., int], truth: Callable[..., int],
                    cases: Iterable[tuple[int, ...]]) -> None:
    bad = [(c, fn(*c), truth(*c)) for c in cases if fn(*c) != truth(*c)]
    assert not bad, f"{name}: {len(bad)} results not correctly rounded, e.g. {bad[:5]}"


@pytest.mark.parametrize("name", ["exp", "log", "asin", "acos", "isqrt"])
def test_new_unary_functions_correctly_rounded(name: str) -> None:
    """Bit for bit against the exact value rounded to nearest, at the formats of the
    firmware's classes and the extremes (the full sample is tools/iq_api_report.py's)."""
    for q in (1, 2, 15, 23, 24, 29, 30):
        check_bit_exact(name, C_NEW[name], iqapi.TRUTH[name], unary_cases(name, q, 1500, q))


@pytest.mark.parametrize("name", ["exp", "log", "asin", "acos", "isqrt"])
def test_new_unary_functions_every_n(name: str) -> None:
    for q in iqapi.ALL_N:
        check_bit_exact(name, C_NEW[name], iqapi.TRUTH[name], unary_cases(name, q, 150, 100 + q))


def test_imag_correctly_rounded() -> None:
    rng = random.Random(5)
    edges = [0, 1, -1, INT32_MAX, INT32_MIN, 1 << 20, 3 << 22]
    for q in (1, 15, 24, 30):
        cases = [(a, b, q) for a in edges for b in edges]
        cases += [(rng.randint(INT32_MIN, INT32_MAX) >> rng.randint(0, 31),
                   rng.randint(INT32_MIN, INT32_MAX) >> rng.randint(0, 31), q) for _ in range(4000)]
        check_bit_exact("imag", LIB.iq_imag, iqapi.imag_truth, cases)


@given(a=st.integers(INT32_MIN, INT32_MAX), q=st.integers(1, 30))
@HYP
def test_new_functions_hypothesis(a: int, q: int) -> None:
    for name in ("exp", "log", "asin", "acos", "isqrt"):
        assert C_NEW[name](a, q) == iqapi.TRUTH[name](a, q), (name, a, q)
    assert LIB.iq_imag(a, a >> 3, q) == iqapi.imag_truth(a, a >> 3, q)


def test_iq30_atan2_saturates_and_is_accurate_elsewhere() -> None:
    """_IQ30atan2 (TI: "would saturate for angles greater than +/- 2.0"): INT32_MAX / INT32_MIN
    beyond +-2 rad, within 0.5 + 2^-20 LSB of the truth (the header's bound) inside, and bit
    for bit the model's (reference/iqmodel.py)."""
    from reference import iqmodel

    rng = random.Random(30)
    axes = [0, 1, -1, INT32_MAX, INT32_MIN, 1 << 30, -(1 << 30)]
    pairs = [(y, x) for y in axes for x in axes]
    pairs += [(rng.randint(INT32_MIN, INT32_MAX) >> rng.randint(0, 30),
               rng.randint(INT32_MIN, INT32_MAX) >> rng.randint(0, 30)) for _ in range(20000)]
    mp = iqapi.MP
    bound = mp.mpf(1) / 2 + mp.mpf(2) ** -20
    for y, x in pairs:
        r = LIB.iq_atan2(y, x, 30)
        assert r == iqmodel.atan2(y, x, 30), (y, x)
        t = mp.atan2(y, x) * 2 ** 30
        if t > INT32_MAX:
            assert r == INT32_MAX, (y, x)
        elif t < INT32_MIN:
            assert r == INT32_MIN, (y, x)
        else:
            assert abs(r - t) <= bound, (y, x, r, t)


def test_exp_k_estimate_is_exact_for_every_q() -> None:
    """iq_exp's claim: x.hi / LN2_Q56 = floor(|x| / LN2) for every q <= 30, i.e. no multiple of
    2^-q lies in [m LN2_Q56 / 2^56, m LN2 / 2^120) for m <= 92 (its k needs no correction)."""
    src = (SRC / "iqmath_ext.c").read_text()
    l56 = int(re.search(r"#define LN2_Q56 UINT64_C\((\d+)\)", src).group(1))
    hi, lo = re.search(r"LN2 = \{UINT64_C\((0x[0-9a-f]+)\), UINT64_C\((0x[0-9a-f]+)\)\}", src).groups()
    ln2 = (int(hi, 16) << 64) | int(lo, 16)
    assert l56 << 64 <= ln2
    for q in iqapi.ALL_N:
        for m in range(1, 93):
            j = -(-m * l56 // 2 ** (56 - q))  # the first multiple of 2^-q at or above m L56/2^56
            assert not j * 2 ** (120 - q) < m * ln2, (q, m)


def test_constants_of_iqmath_ext_c() -> None:
    """The Q120 constants are round(c * 2^120) of the true constants; LN2 is odd (iq_exp's
    argument that r > 0 for x < 0)."""
    src = (SRC / "iqmath_ext.c").read_text()
    mp = iqapi.MP
    for name, value in (("LN2", mp.log(2)), ("PI_HALF", mp.pi / 2), ("SQRT2", mp.sqrt(2))):
        hi, lo = re.search(name + r" = \{UINT64_C\((0x[0-9a-f]+)\), UINT64_C\((0x[0-9a-f]+)\)\}", src).groups()
        assert (int(hi, 16) << 64) | int(lo, 16) == int(mp.nint(value * 2 ** 120)), name
    assert int(re.search(r"LN2 = \{[^}]*UINT64_C\((0x[0-9a-f]+)\)\}", src).group(1), 16) % 2 == 1
    assert int(re.search(r"#define LN2_Q56 UINT64_C\((\d+)\)", src).group(1)) == int(mp.floor(mp.log(2) * 2 ** 56))
    assert int(re.search(r"#define SQRT2_Q61 UINT64_C\((\d+)\)", src).group(1)) == int(mp.floor(mp.sqrt(2) * 2 ** 61))


def test_bit_exact_checker_rejects_a_faithful_but_not_correct_rounding() -> None:
    """Negative: exp truncated instead of rounded (faithful: within 1 LSB) and isqrt truncated
    fail the checker."""
    import math

    def exp_truncated(a: int, q: int) -> int:
        return max(0, min(INT32_MAX, int(iqapi.MP.floor(iqapi.MP.exp(iqapi.MP.mpf(a) / 2 ** q) * 2 ** q))))

    def isqrt_floor(a: int, q: int) -> int:
        return 0 if a <= 0 else min(INT32_MAX, math.isqrt((1 << (3 * q)) // a))

    with pytest.raises(AssertionError, match="not correctly rounded"):
        check_bit_exact("exp", exp_truncated, iqapi.exp_truth, unary_cases("exp", 24, 300, 1))
    with pytest.raises(AssertionError, match="not correctly rounded"):
        check_bit_exact("isqrt", isqrt_floor, iqapi.isqrt_truth, unary_cases("isqrt", 24, 300, 1))


# ---- (d) the text conversions ----------------------------------------------------------------

def c_atoiq(s: str, q: int, mode: int) -> tuple[int, int]:
    status = FFI.new("int *")
    v = LIB.iq_atoiq(s.encode(), q, mode, status)
    return int(v), int(status[0])


def c_iqtoa(fmt: str, x: int, q: int, mode: int) -> tuple[int, str]:
    buf = FFI.new("char[]", 113)
    buf[0] = b"X"
    r = LIB.iq_iqtoa(buf, fmt.encode(), x, q, mode)
    return int(r), FFI.string(buf).decode()


ATOIQ_STRINGS = ["1.5", "-1.5", "0.25", "-0.25", "0.75", "127.99999999", "999", "-128", "-128.1",
                 "0.99999999999", "-0.00000006", "", "-", ".", ".5", "5.", "-.5", "1-2", "1.2.3",
                 "+1", " 1", "1 ", "abc", "1e3", "--1", "2147483647", "2147483648", "-2147483648",
                 "0." + "9" * 60, "-0." + "0" * 40 + "1", "1." + "5" + "0" * 50 + "1",
                 "0.000000000465661287307739257812", "0.000000000465661287307739257813"]


@pytest.mark.parametrize("mode", [C28X, MSPM0])
def test_atoiq_exact_on_edges(mode: int) -> None:
    for s in ATOIQ_STRINGS:
        for q in (0, 1, 2, 15, 24, 30, 31):
            assert c_atoiq(s, q, mode) == iqapi.atoiq(s, q, mode), (s, q, mode)


decimals = st.builds(lambda neg, ip, fp, dot: ("-" if neg else "") + ip + ("." + fp if dot else ""),
                     st.booleans(), st.text("0123456789", max_size=12),
                     st.text("0123456789", max_size=40), st.booleans())


@given(s=decimals, q=st.integers(1, 30), mode=st.sampled_from([C28X, MSPM0]))
@HYP
def test_atoiq_exact_hypothesis(s: str, q: int, mode: int) -> None:
    assert c_atoiq(s, q, mode) == iqapi.atoiq(s, q, mode)


@given(s=st.text("0123456789.-+e x", max_size=14), q=st.integers(-2, 32),
       mode=st.sampled_from([C28X, MSPM0]))
@HYP
def test_atoiq_rejects_like_the_reference(s: str, q: int, mode: int) -> None:
    assert c_atoiq(s, q, mode) == iqapi.atoiq(s, q, mode)


TOA_FORMATS = ["%3.5f", "%1.5f", "%11.99f", "%0.3f", "%2.f", "%3.1f", "%10.12F", "%5.0f", "5.3f",
               "%5.3", "%5.3ff", "%123.4f", "%12.3f", "%.3f", "%5.333f", "%5x3f", "%5.3g", "%-5.3f"]
TOA_VALUES = [0, 1, -1, INT32_MAX, INT32_MIN, 1 << 24, -(1 << 24), -207119604, 62914560, 12345678]


@pytest.mark.parametrize("mode", [C28X, MSPM0])
def test_iqtoa_exact_on_edges(mode: int) -> None:
    for fmt in TOA_FORMATS:
        for x in TOA_VALUES:
            for q in (1, 15, 24, 30):
                assert c_iqtoa(fmt, x, q, mode) == iqapi.iqtoa(fmt, x, q, mode), (fmt, x, q, mode)


@given(x=st.integers(INT32_MIN, INT32_MAX), q=st.integers(1, 30), iw=st.integers(0, 11),
       fw=st.integers(0, 40), mode=st.sampled_from([C28X, MSPM0]))
@HYP
def test_iqtoa_exact_hypothesis(x: int, q: int, iw: int, fw: int, mode: int) -> None:
    fmt = f"%{iw}.{fw}f"
    assert c_iqtoa(fmt, x, q, mode) == iqapi.iqtoa(fmt, x, q, mode)


def test_iqtoa_then_atoiq_round_trips() -> None:
    """Enough digits (q of them) reproduce every value exactly through the C28x pair."""
    rng = random.Random(3)
    for _ in range(3000):
        q = rng.randint(1, 30)
        x = rng.randint(INT32_MIN + 1, INT32_MAX)
        code, text = c_iqtoa(f"%11.{q + 1}f", x, q, C28X)
        assert code == 0 and c_atoiq(text, q, C28X) == (x, 0), (x, q, text)


def test_text_checkers_reject_a_wrong_rounding_and_a_wrong_dialect() -> None:
    """Negative: the atoIQ reference rejects rounding in C28x mode, the IQtoa reference the
    MSPM0 dialect in C28x mode."""
    assert iqapi.atoiq("0.99999999999", 24, C28X) != c_atoiq("0.99999999999", 24, MSPM0)
    assert iqapi.iqtoa("%3.5f", -207119604, 24, C28X) != c_iqtoa("%3.5f", -207119604, 24, MSPM0)


# ---- (e) the namespace ------------------------------------------------------------------------

CLIENT_MACROS = """#define ASSERT(c) ((void)(c))
#define IN(lo, v, hi) ((lo) <= (v) && (v) <= (hi))
#define MIN(a, b) ((a) < (b) ? (a) : (b))
#define MAX(a, b) ((a) > (b) ? (a) : (b))
#define Q_POS 7
#define IMPLIES(a, b) (!(a) || (b))
"""
CLIENT_BODY = """
int client_main(void);
int client_main(void)
{
    _iq x = _IQ(1.5), y = _IQmpy(x, _IQ(2.0));
    char buf[IQP_IQTOA_MAX];
    ASSERT(IN(0, y, _IQ(4.0)));
    return MIN(MAX((int)_IQint(y), 0), 3) + Q_POS + IMPLIES(1, 1) + _IQtoa(buf, "%3.4f", x);
}
int main(void)
{
    return client_main() == 11 ? 0 : 1;
}
"""


@pytest.mark.parametrize("cxx", [False, True], ids=["c99", "c++"])
@pytest.mark.parametrize("where", ["before", "after"])
def test_client_macros_do_not_clash(tmp_path: Path, iq_objects: list[Path], cxx: bool, where: str) -> None:
    """A client with its own ASSERT, IN, MIN, MAX, Q_POS, IMPLIES, defined before or after the
    include, builds with -Wall -Wextra -Werror (-Wpedantic) and its macros mean what it says."""
    include = '#include "IQmathLib.h"\n'
    code = (CLIENT_MACROS + include if where == "before" else include + CLIENT_MACROS) + CLIENT_BODY
    r = build(tmp_path, code, iq_objects, cxx=cxx)
    assert r.returncode == 0, r.stderr[-2000:]
    assert subprocess.run([str(tmp_path / "client")]).returncode == 0


# TI's names (both libraries) and the reserved prefixes
ALLOWED_MACRO = re.compile(r"(IQP_\w+|QG|Q([1-9]|[12][0-9]|30)|MAX_IQ_POS|MAX_IQ_NEG|MIN_IQ_POS|"
                           r"MIN_IQ_NEG|GLOBAL_Q|GLOBAL_IQ|MATH_TYPE|IQ_MATH|FLOAT_MATH)")
ALLOWED_DECL = re.compile(r"(_iq([1-9]|[12][0-9]|30)?|iq_\w+|iqp_\w+)")


def defined_macros(tmp_path: Path, include: str, header_dir: Path = INC) -> set[str]:
    src = tmp_path / "m.c"
    src.write_text(include)
    out = subprocess.run(["gcc", "-std=c99", "-E", "-dM", f"-I{header_dir}", str(src)],
                         check=True, capture_output=True, text=True).stdout
    return {m.group(1) for m in re.finditer(r"^#define (\w+)", out, re.M)}


def namespace_violations(tmp_path: Path, header_dir: Path = INC) -> list[str]:
    """Names the header defines beyond the standard headers it includes, that are neither TI's
    nor in the reserved prefixes."""
    base = defined_macros(tmp_path, "#include <limits.h>\n#include <stdint.h>\n#include <stdlib.h>\n",
                          header_dir)
    ours = defined_macros(tmp_path, '#include "IQmathLib.h"\n', header_dir) - base
    ti = set(iqapi.api_calls())
    bad = sorted(n for n in ours if n not in ti and not ALLOWED_MACRO.fullmatch(n))
    # declarations: the preprocessed header parsed with the binding's fake libc
    import pycparser
    from pycparser import c_ast

    fake = TOP / "tools" / "iqp" / "fake_libc"
    text = subprocess.run(["gcc", "-E", "-P", "-nostdinc", f"-I{fake}", f"-I{header_dir}",
                           str(header_dir / "IQmathLib.h")], check=True, capture_output=True,
                          text=True).stdout
    typedefs = "".join(f"typedef int {t};\n" for t in ("int32_t", "int64_t", "uint32_t",
                                                        "uint64_t", "int8_t", "uint8_t",
                                                        "int16_t", "uint16_t", "size_t"))
    ast = pycparser.CParser().parse(typedefs + text)
    for node in ast.ext:
        decl = node.decl if isinstance(node, c_ast.FuncDef) else node
        name = getattr(decl, "name", None)
        if name and name not in ("int32_t", "int64_t", "uint32_t", "uint64_t", "int8_t",
                                 "uint8_t", "int16_t", "uint16_t", "size_t") \
                and not ALLOWED_DECL.fullmatch(name):
            bad.append(name)
    return bad


def test_header_defines_only_ti_names_and_reserved_prefixes(tmp_path: Path) -> None:
    assert namespace_violations(tmp_path) == []


def test_namespace_audit_detects_a_leaked_name(tmp_path: Path) -> None:
    """Negative: a copy of the header that defines MAX and declares a function clamp_q fails."""
    copy = tmp_path / "inc"
    shutil.copytree(INC, copy)
    h = copy / "IQmathLib.h"
    h.write_text(h.read_text().replace("#endif /* IQP_IQMATHLIB_H */",
                                       "#define MAX(a, b) a\nint clamp_q(int v);\n#endif"))
    assert namespace_violations(tmp_path, copy) == ["MAX", "clamp_q"]


# ---- (f) builds -------------------------------------------------------------------------------

NEW_SOURCES = [SRC / "iqmath_ext.c", SRC / "iqmath_text.c"]
STRICT_FW = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wshadow",
             "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wundef", "-Werror", "-ffreestanding",
             f"-I{INC}"]


def m0_float_symbols(tmp_path: Path, src: Path) -> list[str]:
    """The floating-point and libm symbols (target_report.py's list, which make target-check
    applies to the firmware image) an object built for the Cortex-M0 needs."""
    from target_report import FLOAT_SYMBOLS

    obj = tmp_path / (src.stem + ".o")
    subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m0", "-mthumb", *STRICT_FW, "-c", str(src),
                    "-o", str(obj)], check=True)
    syms = subprocess.run(["arm-none-eabi-nm", str(obj)], check=True, capture_output=True,
                          text=True).stdout
    return sorted(line.split()[-1] for line in syms.splitlines()
                  if " U " in line and FLOAT_SYMBOLS.match(line.split()[-1]))


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
@pytest.mark.parametrize("src", NEW_SOURCES, ids=lambda p: p.name)
def test_new_sources_build_for_cortex_m0_without_floating_point(tmp_path: Path, src: Path) -> None:
    """The firmware image does not link these modules (mk/target.mk), so they are checked here."""
    assert m0_float_symbols(tmp_path, src) == []


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
def test_float_check_detects_a_float(tmp_path: Path) -> None:
    """Negative: a division in float is caught."""
    src = tmp_path / "f.c"
    src.write_text("float f(float a, float b);\nfloat f(float a, float b) { return a / b; }\n")
    assert m0_float_symbols(tmp_path, src) == ["__aeabi_fdiv"]


@pytest.mark.skipif(shutil.which("clang") is None, reason="no clang")
@pytest.mark.parametrize("src", NEW_SOURCES, ids=lambda p: p.name)
def test_new_sources_build_with_16_bit_int(tmp_path: Path, src: Path) -> None:
    subprocess.run(["clang", "--target=msp430", *STRICT_FW, "-c", str(src), "-o",
                    str(tmp_path / "x.o")], check=True)


SAN_PROGRAM = r"""
#include <stdio.h>
#include "IQmathLib.h"
static uint64_t state = 99u;
static int32_t next32(void)
{
    state = (state * 6364136223846793005u + 1442695040888963407u);
    return (int32_t)((int64_t)(state >> 32) - INT64_C(2147483648));
}
static const char *const strings[] = {"1.5", "-0.25", "x", "", "-", "99999999999.9", "0.1234567890123456789"};
static const char *const formats[] = {"%3.5f", "%11.99f", "%0.0f", "5.3f", "%2.f"};
int main(void)
{
    int64_t acc = 0;
    char buf[IQP_IQTOA_MAX];
    int q, i, k;
    for (q = 1; q <= 30; q++) {
        for (i = 0; i < 3000; i++) {
            int32_t a = i < 4 ? (int32_t[]){0, INT32_MIN, INT32_MAX, 1 << q}[i] : next32() >> (i % 31);
            int32_t b = next32() >> (i % 29);
            acc += (int64_t)iq_exp(a, q) + iq_log(a, q) + iq_asin(a, q) + iq_acos(a, q);
            acc += (int64_t)iq_isqrt(a, q) + iq_imag(a, b, q);
            for (k = 0; k < 2; k++) {
                acc += iq_iqtoa(buf, formats[i % 5], a, q, k + 1);
                acc += iq_atoiq(strings[i % 7], q, k + 1, (int *)0);
            }
        }
    }
    printf("%lld\n", (long long)acc);
    return 0;
}
"""


@pytest.mark.skipif(shutil.which("clang") is None, reason="no clang")
def test_new_sources_clean_under_sanitizers(tmp_path: Path) -> None:
    """UBSan (signed overflow, shifts, implicit signed truncation) over edge and pseudo-random
    inputs of every new function and every q.  Unsigned wrap is not checked: the 128-bit
    helpers detect their carries by it."""
    src = tmp_path / "san.c"
    src.write_text(SAN_PROGRAM)
    exe = tmp_path / "san"
    san = "-fsanitize=undefined,signed-integer-overflow,shift,implicit-signed-integer-truncation"
    subprocess.run(["clang", "-std=c99", "-O1", "-g", san, "-fno-sanitize-recover=all", f"-I{INC}",
                    str(src), *map(str, IQ_SOURCES), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and "runtime error" not in out.stderr, out.stderr[-2000:]


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))


# ---- (h) the IQ layer alone: make iqmath and the README's one-line compile --------------------

README_PROGRAM = r"""
#include <stdio.h>
#include "IQmathLib.h"
int main(void)
{
    char text[IQP_IQTOA_MAX];
    _iq x = _IQ(0.5);
    _IQtoa(text, "%2.7f", _IQsinPU(_IQmpy(x, _IQ(0.25))));
    printf("%s %ld\n", text, (long)_IQmpy2(x));
    return 0;
}
"""


def fresh_tree(tmp_path: Path) -> Path:
    """The files `make iqmath` may read, copied without .tools and .venv; tools/setup.sh is
    replaced by one that fails, so that any call of the set-up fails the build."""
    root = tmp_path / "clone"
    for rel in ("Makefile", "mk", "firmware", "tools/cfgname.sh", "requirements.txt",
                "requirements.lock", "pyproject.toml"):
        src = TOP / rel
        if src.is_dir():
            shutil.copytree(src, root / rel, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            (root / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, root / rel)
    setup = root / "tools" / "setup.sh"
    setup.write_text("#!/bin/sh\necho 'setup.sh must not run for make iqmath' >&2\nexit 1\n")
    setup.chmod(0o755)
    return root


def test_make_iqmath_needs_no_tool_setup(tmp_path: Path) -> None:
    """make iqmath in a tree without .tools and .venv, with only /usr/bin:/bin on PATH, builds
    the library, the headers and the pkg-config file; a program then builds with the README's
    line and with pkg-config's flags."""
    root = fresh_tree(tmp_path)
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)}
    r = subprocess.run(["make", "-C", str(root), "iqmath"], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    inst = root / "build" / "iqmath" / "install"
    assert (root / "build" / "iqmath" / "libiqmath.a").exists()
    for f in ("include/IQmathLib.h", "include/IQmathLib_N.h", "lib/libiqmath.a",
              "lib/pkgconfig/iqmath.pc"):
        assert (inst / f).exists(), f
    assert not (root / ".tools").exists() and not (root / ".venv").exists()
    prog = tmp_path / "prog.c"
    prog.write_text(README_PROGRAM)
    # README.md: gcc -std=c99 -Ifirmware/include prog.c firmware/src/iqmath*.c -o prog
    subprocess.run(["gcc", "-std=c99", f"-I{root / 'firmware/include'}", str(prog),
                    *sorted(map(str, (root / "firmware" / "src").glob("iqmath*.c"))),
                    "-o", str(tmp_path / "prog")], check=True, env=env)
    assert subprocess.run([str(tmp_path / "prog")], capture_output=True, text=True,
                          check=True).stdout == "0.707106 16777216\n"
    flags = subprocess.run(["pkg-config", "--cflags", "--libs", "iqmath"], capture_output=True,
                           text=True, check=True,
                           env={**env, "PKG_CONFIG_PATH": str(inst / "lib" / "pkgconfig")}).stdout.split()
    subprocess.run(["gcc", "-std=c99", str(prog), *flags, "-o", str(tmp_path / "prog2")], check=True)
    assert subprocess.run([str(tmp_path / "prog2")], capture_output=True, text=True,
                          check=True).stdout == "0.707106 16777216\n"


def test_fresh_tree_check_detects_a_setup_call(tmp_path: Path) -> None:
    """Negative: a target that does call the set-up fails in the same tree (make build does)."""
    root = fresh_tree(tmp_path)
    r = subprocess.run(["make", "-C", str(root), "build"], capture_output=True, text=True,
                       env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert r.returncode != 0 and "setup.sh must not run" in r.stderr
