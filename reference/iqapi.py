"""TI's IQmath API as written down from TI's own headers, and the exact truth of the functions
this repository adds to it (firmware/src/iqmath_ext.c, iqmath_text.c).

Used by tests/test_iqmath_api.py (API completeness, bit-exact accuracy, the text conversions)
and tools/iq_api_report.py (the accuracy rows and the edge-case table of docs/accuracy.md).

* The API lists come from TI's headers, not from this repository's generator: the C28x one
  (C2000Ware, libraries/math/IQmath/c28/include/IQmathLib.h, IQ_MATH branch) and the MSPM0 one
  (the peer ../shared/peers/ti-mspm0-iqmath/include/IQmathLib.h), so that a family missing
  from IQmathLib.h fails the completeness test.
* The truths are exact: mpmath at 60 digits for exp, log, asin, acos (rounded to nearest;
  exact ties cannot occur for the dyadic arguments, see iqmath_ext.c), integer arithmetic for
  isqrt and imag, fractions for the text conversions, each following the rule TI documents
  (C28x) or TI's MSPM0 code follows (measured), as IQmathLib.h's header comment states them.
"""
from __future__ import annotations

import math
import re
from fractions import Fraction
from typing import Any

import mpmath

INT32_MIN = -(1 << 31)
INT32_MAX = (1 << 31) - 1
ALL_N = range(1, 31)
C28X, MSPM0 = 1, 2  # IQP_C28X, IQP_MSPM0 of IQmathLib.h

# ---- TI's API -------------------------------------------------------------------------------

# name -> argument list of a call (x, y: IQ values; i: an integer; s: a string; b: a buffer)
C28X_GLOBAL: dict[str, str] = {
    "_IQ": "0.5", "_IQtoF": "x", "_IQsat": "x, y, -y",
    **{f"_IQmpy{k}": "x" for k in (2, 4, 8, 16, 32, 64)},
    **{f"_IQdiv{k}": "x" for k in (2, 4, 8, 16, 32, 64)},
    "_IQmpy": "x, y", "_IQrmpy": "x, y", "_IQrsmpy": "x, y", "_IQdiv": "x, y",
    "_IQsin": "x", "_IQsinPU": "x", "_IQasin": "x", "_IQcos": "x", "_IQcosPU": "x",
    "_IQacos": "x", "_IQatan2": "x, y", "_IQatan2PU": "x, y", "_IQatan": "x",
    "_IQsqrt": "x", "_IQisqrt": "x", "_IQexp": "x", "_IQint": "x", "_IQfrac": "x",
    "_IQmpyIQX": "x, 20, y, 15", "_IQmpyI32": "x, i", "_IQmpyI32int": "x, i",
    "_IQmpyI32frac": "x, i", "_IQmag": "x, y", "_atoIQ": "s", "_IQtoa": "b, \"%5.3f\", x",
    "_IQabs": "x", "_IQlog": "x", "_atoIQN": "s, 20",
}
# name pattern with {n} -> argument list; defined for every N in 1..30 by TI's C28x header
C28X_PER_N: dict[str, str] = {
    "_IQ{n}": "0.25", "_IQ{n}toF": "x", "_IQtoIQ{n}": "x", "_IQ{n}toIQ": "x",
    "_IQ{n}mpy": "x, y", "_IQ{n}rmpy": "x, y", "_IQ{n}rsmpy": "x, y", "_IQ{n}div": "x, y",
    "_IQ{n}sin": "x", "_IQ{n}sinPU": "x", "_IQ{n}asin": "x", "_IQ{n}cos": "x",
    "_IQ{n}cosPU": "x", "_IQ{n}acos": "x", "_IQ{n}atan2": "x, y", "_IQ{n}atan2PU": "x, y",
    "_IQ{n}atan": "x", "_IQ{n}sqrt": "x", "_IQ{n}isqrt": "x", "_IQ{n}exp": "x",
    "_IQ{n}int": "x", "_IQ{n}frac": "x", "_IQ{n}mpyIQX": "x, 20, y, 15", "_IQ{n}mpyI32": "x, i",
    "_IQ{n}mpyI32int": "x, i", "_IQ{n}mpyI32frac": "x, i", "_IQ{n}mag": "x, y",
    "_atoIQ{n}": "s", "_IQ{n}toa": "b, \"%5.3f\", x", "_IQ{n}abs": "x", "_IQ{n}log": "x",
}
# TI's 16-bit Q conversions, N = 1..15
C28X_PER_Q16: dict[str, str] = {"_IQtoQ{n}": "x", "_Q{n}toIQ": "x"}
C28X_CONSTANTS = ["QG", *[f"Q{n}" for n in ALL_N], "MAX_IQ_POS", "MAX_IQ_NEG", "MIN_IQ_POS",
                  "MIN_IQ_NEG", "MATH_TYPE", "IQ_MATH", "FLOAT_MATH", "GLOBAL_Q"]
C28X_TYPES = ["_iq", *[f"_iq{n}" for n in ALL_N]]
# The MSPM0 library's names beyond the C28x ones
MSPM0_GLOBAL: dict[str, str] = {"_IQimag": "x, y"}
MSPM0_PER_N: dict[str, str] = {"_IQ{n}imag": "x, y"}
MSPM0_CONSTANTS = ["GLOBAL_IQ"]


def mspm0_cross() -> list[str]:
    """_IQMtoIQN: the MSPM0 header's conversions between two formats."""
    return [f"_IQ{m}toIQ{n}" for m in ALL_N for n in ALL_N if m != n]


def api_calls() -> dict[str, str]:
    """Every function-like name of both APIs (N expanded) -> its argument list."""
    out: dict[str, str] = dict(C28X_GLOBAL)
    out.update(MSPM0_GLOBAL)
    for pat, args in {**C28X_PER_N, **MSPM0_PER_N}.items():
        out.update({pat.format(n=n): args for n in ALL_N})
    for pat, args in C28X_PER_Q16.items():
        out.update({pat.format(n=n): args for n in range(1, 16)})
    out.update({name: "x" for name in mspm0_cross()})
    return out


def families() -> list[str]:
    """The function families (one entry per name pattern), for the completeness count."""
    return sorted(set(C28X_GLOBAL) | set(C28X_PER_N) | set(C28X_PER_Q16) | set(MSPM0_GLOBAL)
                  | set(MSPM0_PER_N) | {"_IQ{m}toIQ{n}"})


# ---- exact truths of the new functions ------------------------------------------------------

MP = mpmath.MPContext()
MP.dps = 60
HALF = MP.mpf(1) / 2


def round_sat(v: Any) -> int:
    """v (mpf or Fraction) to the nearest integer (halves up: no exact halves occur for the
    transcendental functions), saturated to int32."""
    r = int(MP.floor(v + HALF)) if not isinstance(v, Fraction) else math.floor(v + Fraction(1, 2))
    return max(INT32_MIN, min(INT32_MAX, r))


def round_sym(v: Any) -> int:
    """Rounded magnitude with the sign of v (the odd functions round |v|), saturated to
    [INT32_MIN, INT32_MAX]."""
    if v >= 0:
        return round_sat(v)
    r = int(MP.floor(-v + HALF)) if not isinstance(v, Fraction) else math.floor(-v + Fraction(1, 2))
    return max(INT32_MIN, -r)


def exp_truth(a: int, q: int) -> int:
    return round_sat(MP.exp(MP.mpf(a) / 2 ** q) * 2 ** q)


def log_truth(a: int, q: int) -> int:
    """TI C28x: x <= 0 gives INT32_MIN."""
    if a <= 0:
        return INT32_MIN
    return round_sym(MP.log(MP.mpf(a) / 2 ** q) * 2 ** q)


def clamp_unit(a: int, q: int) -> int:
    return max(-(1 << q), min(1 << q, a))


def asin_truth(a: int, q: int) -> int:
    """The argument clamped to [-1, 1] (TI C28x)."""
    return round_sym(MP.asin(MP.mpf(clamp_unit(a, q)) / 2 ** q) * 2 ** q)


def acos_truth(a: int, q: int) -> int:
    return round_sat(MP.acos(MP.mpf(clamp_unit(a, q)) / 2 ** q) * 2 ** q)


def _inv_sqrt_rounded(num_exp: int, v: int) -> int:
    """The integer nearest to 2^(num_exp/2) / sqrt(v), exactly: floor(sqrt(4 * 2^num_exp / v))
    is floor(2 * exact), and (that + 1) // 2 rounds it (halves up)."""
    s = math.isqrt((1 << (num_exp + 2)) // v)
    return min(INT32_MAX, (s + 1) // 2)


def isqrt_truth(a: int, q: int) -> int:
    return 0 if a <= 0 else _inv_sqrt_rounded(3 * q, a)


def imag_truth(a: int, b: int, q: int) -> int:
    s = a * a + b * b
    return 0 if s == 0 else _inv_sqrt_rounded(4 * q, s)


def exact_value(name: str, case: tuple[int, ...]) -> Any:
    """The exact (unrounded) result in LSB, for the error statistics."""
    if name == "exp":
        a, q = case
        return MP.exp(MP.mpf(a) / 2 ** q) * 2 ** q
    if name == "log":
        a, q = case
        return MP.mpf(INT32_MIN) if a <= 0 else MP.log(MP.mpf(a) / 2 ** q) * 2 ** q
    if name == "asin":
        a, q = case
        return MP.asin(MP.mpf(clamp_unit(a, q)) / 2 ** q) * 2 ** q
    if name == "acos":
        a, q = case
        return MP.acos(MP.mpf(clamp_unit(a, q)) / 2 ** q) * 2 ** q
    if name == "isqrt":
        a, q = case
        return MP.mpf(0) if a <= 0 else MP.mpf(2) ** q / MP.sqrt(MP.mpf(a) / 2 ** q)
    if name == "imag":
        a, b, q = case
        s = a * a + b * b
        return MP.mpf(0) if s == 0 else MP.mpf(2) ** (2 * q) / MP.sqrt(s)
    raise ValueError(name)


TRUTH = {"exp": exp_truth, "log": log_truth, "asin": asin_truth, "acos": acos_truth,
         "isqrt": isqrt_truth, "imag": imag_truth}


def saturated(v: Any) -> Any:
    """The exact value clamped to the int32 range (the saturated functions' target)."""
    return min(max(v, MP.mpf(INT32_MIN)), MP.mpf(INT32_MAX))


# ---- exact truths of the integer families (products, parts, conversions, shifts) -----------

def _fits(v: int) -> int | None:
    """v if it is an int32, else None: these families are defined only where the result fits
    (IQmathLib.h: "must fit"; TI's C28x code wraps or saturates there, undocumented)."""
    return v if INT32_MIN <= v <= INT32_MAX else None


def _trunc_div(p: int, q: int) -> int:
    """p / 2^q rounded toward zero (TI's C28x: |A| |B| >> q with the sign applied)."""
    return -((-p) >> q) if p < 0 else p >> q


def integer_truth(op: str, q: int, args: tuple[int, ...], sem: int) -> int | None:
    """The exact value of one integer family at N = q under the semantics sem (C28X or MSPM0),
    or None where IQmathLib.h says the result must fit and it does not.

    mpyIQX (a, ia, b, ib): floor(a*b / 2^(ia+ib-q)) (TI's __IQxmpy shifts the 64-bit product);
    mpyI32, mpyI32int, mpyI32frac (a, i): i an integer; int, frac, abs (a,); convert (a, n):
    _IQ{q}toIQ{n}, exact to a finer format, floor to a coarser one."""
    floor_mode = sem == MSPM0
    part = (lambda p: p >> q) if floor_mode else (lambda p: _trunc_div(p, q))
    a = args[0]
    if op == "mpyIQX":
        _, ia, b, ib = args
        s = ia + ib - q
        return _fits((a * b) >> s if s >= 0 else (a * b) << -s)
    if op == "mpyI32":
        return _fits(a * args[1])
    if op == "mpyI32int":
        return _fits(part(a * args[1]))
    if op == "mpyI32frac":
        p = a * args[1]  # the fraction always fits, whatever the integer part does
        return p - (part(p) << q)
    if op == "int":
        return part(a)
    if op == "frac":
        return a - (part(a) << q)
    if op == "abs":
        if a == INT32_MIN:
            return INT32_MIN if floor_mode else INT32_MAX  # MSPM0 wraps, C28x saturates
        return abs(a)
    if op == "convert":
        n = args[1]
        return _fits(a << (n - q)) if n >= q else a >> (q - n)
    raise ValueError(op)


# ---- the text conversions -------------------------------------------------------------------

ATOIQ_OK, ATOIQ_SATURATED, ATOIQ_SYNTAX, ATOIQ_BAD_Q = 0, 1, 2, 3
_DECIMAL = re.compile(r"-?[0-9]*(\.[0-9]*)?")


def atoiq(s: str, q: int, mode: int) -> tuple[int, int]:
    """(value, status) of _atoIQN: [-][digits][.[digits]] exactly; C28x truncates towards zero
    (TI's atoIQN.asm, as _IQ(A)), MSPM0 rounds to nearest with ties away from zero (TI's MSPM0
    code, measured); saturated; anything else gives 0."""
    if not 1 <= q <= 30:
        return 0, ATOIQ_BAD_Q
    if not _DECIMAL.fullmatch(s):
        return 0, ATOIQ_SYNTAX
    neg = s.startswith("-")
    body = s[1:] if neg else s
    ip, _, fp = body.partition(".")
    mag = Fraction(int(ip or "0")) + Fraction(int(fp or "0"), 10 ** len(fp))
    scaled = mag * 2 ** q
    r = math.floor(scaled) if mode == C28X else math.floor(scaled + Fraction(1, 2))
    limit = (1 << 31) if neg else INT32_MAX
    if r > limit:
        return (-limit if neg else limit), ATOIQ_SATURATED
    return (-r if neg else r), ATOIQ_OK


_FORMAT = re.compile(r"%([0-9]{1,2})\.([0-9]{0,2})[fF]")


def _fraction_digits(frac: int, q: int, k: int) -> str:
    """The first k decimal digits of frac / 2^q, truncated (exact)."""
    return str(frac * 10 ** k >> q).rjust(k, "0") if k else ""


def iqtoa(fmt: str, x: int, q: int, mode: int) -> tuple[int, str]:
    """(code, text) of _IQNtoa, as IQmathLib.h states TI's two dialects (the C28x IQNtoa.c and
    the MSPM0 _IQNtoa.c): 0 and the text, 1 or 2 and ""."""
    m = _FORMAT.fullmatch(fmt)
    if not m or int(m.group(1)) > 11:
        return 2, ""
    iw, fw = int(m.group(1)), int(m.group(2) or "0")
    if mode == C28X and x == INT32_MIN:
        return 2, ""
    neg = x < 0
    mag = abs(x)
    ip, frac = mag >> q, mag & ((1 << q) - 1)
    sign = "-" if neg else ""
    if mode == C28X:
        if len(sign) + len(str(ip)) > iw:
            return 1, ""
        text = sign + str(ip)
        if fw > 0:
            text += "." + _fraction_digits(frac, q, fw - 1)
        return 0, text
    digits = str(ip) if ip else ""
    if len(digits) > iw:
        return 1, ""
    text = sign + digits.rjust(iw, "0")
    if fw > 0:
        text += "." + _fraction_digits(frac, q, fw)
    return 0, text


# ---- the edge cases where TI's two libraries can differ ---------------------------------------

class Edge:
    """One row of docs/accuracy.md's edge-case table: a C expression with TI's N-suffixed
    names at N = 24 (valid against IQmathLib.h and the MSPM0 header alike), what TI's C28x
    documentation or library source says, and the value IQmathLib.h gives under each
    semantics (checked by tests/test_iqmath_api.py; the MSPM0 code's own value is measured by
    tools/iq_api_report.py).  A "toa" row is a format and a value for _IQ24toa."""

    def __init__(self, expr: str, doc: str, c28x: int | tuple[int, str],
                 mspm0: int | tuple[int, str], peer: bool = True, toa: tuple[str, int] | None = None):
        self.expr, self.doc, self.c28x, self.mspm0, self.peer, self.toa = expr, doc, c28x, mspm0, peer, toa


PI_24, PI_HALF_24, PI_QUARTER_24 = 52707179, 26353589, 13176795  # round(c 2^24)
EDGES: list[Edge] = [
    Edge("_IQ24int(_IQ24(-2.3456))", "-2 (user's guide: _IQint(-2.3456) = -2)", -2, -3),
    Edge("_IQ24frac(_IQ24(-2.3456))", "-0.3456 (user's guide)", -5798205, 10979011),
    Edge("_IQ24int(_IQ24(-5.0))", "-5 (V1.4c: negative values with a zero fraction fixed)", -5, -5),
    Edge("_IQ24mpyI32int(_IQ24(-2.5), 3)", "integer part of the 64-bit product, sign applied "
         "(IQNmpyI32int.asm: abs(A) abs(B) >> q)", -7, -8),
    Edge("_IQ24mpyI32frac(_IQ24(-2.5), 3)", "fraction with the product's sign (IQNmpyI32frac.asm)",
         -(1 << 23), 1 << 23),
    Edge("_IQ24mpyI32int(_IQ24(64.0), 1024)", "from the 64-bit product: \"avoids any overflow\" "
         "(ReadMeIQmathC.txt 6.10)", 65536, 65536),
    Edge("_IQ24div(_IQ24(-1.0), 0)", "0x7FFFFFFF \"if Den == 0\" (IQNdiv.asm)", INT32_MAX, INT32_MAX),
    Edge("_IQ24div(0, 0)", "0x7FFFFFFF (IQNdiv.asm)", INT32_MAX, INT32_MAX),
    Edge("_IQ24atan2(0, 0)", "0 \"if X == 0.0 and Y == 0.0\" (IQNatan2.asm)", 0, PI_QUARTER_24),
    Edge("_IQ24atan2(0, _IQ24(-1.0))", "pi (\"Y >= 0: 0 <= angle <= PI\", IQNatan2.asm)", PI_24, -PI_24),
    Edge("_IQ24atan2PU(0, 0)", "0 (IQNatan2PU.asm)", 0, 1 << 21),
    Edge("_IQ24atan2PU(_IQ24(-1.0), _IQ24(1.0))", "0.875 (\"Y < 0: 0.5 < PU < 1.0\", IQNatan2PU.asm)",
         7 << 21, -(1 << 21)),
    Edge("_IQ24atan2PU(0, _IQ24(-1.0))", "0.5 (\"Y >= 0: 0 <= PU <= 0.5\")", 1 << 23, 1 << 23),
    Edge("_IQ24atan2PU(-1, _IQ24(1.0))", "1 - PUangle (IQNatan2PU.asm; here it rounds to 1.0)",
         0, 0),
    Edge("_IQ24sqrt(_IQ24(-1.0))", "0 \"if input is -ve or 0\" (IQNsqrt.asm)", 0, 0),
    Edge("_IQ24isqrt(0)", "0 \"if input is -ve or 0\" (IQNisqrt.asm)", 0, 0),
    Edge("_IQ24isqrt(1)", "0x7FFFFFFF \"if result saturates\" (IQNisqrt.asm)", INT32_MAX, INT32_MAX),
    Edge("_IQ24abs((_iq24)INT32_MIN)", "labs(A) (undefined in C for LONG_MIN)", INT32_MAX, INT32_MIN),
    Edge("_IQ24log(0)", "\"X <= 0: most negative value\" (IQNlog.asm)", INT32_MIN, 0),
    Edge("_IQ24log(_IQ24(-1.0))", "most negative value (IQNlog.asm)", INT32_MIN, 0),
    Edge("_IQ24exp(_IQ24(100.0))", "saturated (IQNexp.asm: input saturated first)", INT32_MAX, INT32_MAX),
    Edge("_IQ24exp(_IQ24(-100.0))", "saturated input: 0", 0, 0),
    Edge("_IQ24asin(_IQ24(1.5))", "pi/2 (IQNasin.asm: past 1 the transform's sqrt is 0)",
         PI_HALF_24, 0),
    Edge("_IQ24acos(_IQ24(1.5))", "pi/2 - asin (IQNacos.asm): 0", 0, PI_HALF_24),
    Edge("_atoIQ24(\"0.99999999999\")", "truncated (atoIQN.asm)", 16777215, 16777216),
    Edge("_atoIQ24(\"127.99999999\")", "truncated; saturated beyond the range (atoIQN.asm)",
         INT32_MAX, INT32_MAX),
    Edge("_atoIQ24(\"999\")", "saturated (atoIQN.asm)", INT32_MAX, INT32_MAX),
    Edge("_atoIQ24(\"1-2\")", "-12 (atoIQN.asm takes a '-' anywhere before the '.')", 0, 0),
    Edge("_atoIQ24(\"1.2.3\")", "0: illegal character (atoIQN.asm)", 0, 0),
    Edge("_IQ24toa %3.5f -12.3452", "\"-12.3452\" (IQNtoa.c: the sign in the integer width, the "
         "point in the fraction width)", (0, "-12.3452"), (0, "-012.34529"), toa=("%3.5f", -207119604)),
    Edge("_IQ24toa %5.0f 3.75", "\"3\" (IQNtoa.c: no leading zeros, no point)", (0, "3"),
         (0, "00003"), toa=("%5.0f", 62914560)),
    Edge("_IQ24toa %1.5f -12.3452", "1: iwidth too small (IQNtoa.c)", (1, ""), (1, ""),
         toa=("%1.5f", -207119604)),
    Edge("_IQ24toa %5.3f INT32_MIN", "2: \"cannot handle 0x80000000\" (IQNtoa.c)", (2, ""),
         (0, "-00128.000"), toa=("%5.3f", INT32_MIN)),
    Edge("_IQ30atan2(0, _IQ30(-1.0))", "saturated: Q30 \"would saturate for angles greater "
         "than +/- 2.0\" (IQNatan2.asm)", INT32_MAX, -INT32_MAX, peer=False),
]


def edge_program(semantics: str | None, peer: bool = False) -> str:
    """A C program printing every edge case's value, one per line ("code|text" for _IQtoa),
    against IQmathLib.h (semantics "IQP_C28X" or "IQP_MSPM0") or the MSPM0 header (peer)."""
    lines = [f"#define IQP_SEMANTICS {semantics}" if semantics else "", "#include <stdio.h>",
             "#include <string.h>", "#include <stdint.h>", '#include "IQmathLib.h"',
             "int main(void)", "{", "    char b[128];", "    int r;"]
    for e in EDGES:
        if peer and not e.peer:
            lines.append('    printf("n/a\\n");')
        elif e.toa:
            fmt, v = e.toa
            lines += ["    memset(b, 0, sizeof b);",
                      f'    r = _IQ24toa(b, "{fmt}", (int32_t)({v}));',
                      '    printf("%d|%s\\n", r, r == 0 ? b : "");']
        else:
            lines.append(f'    printf("%ld\\n", (long)({e.expr}));')
    lines += ["    return 0;", "}", ""]
    return "\n".join(lines)


def parse_edge_output(text: str) -> list[int | tuple[int, str] | None]:
    out: list[int | tuple[int, str] | None] = []
    for e, line in zip(EDGES, text.splitlines()):
        if line == "n/a":
            out.append(None)
        elif e.toa:
            code, _, s = line.partition("|")
            out.append((int(code), s))
        else:
            out.append(int(line))
    return out
