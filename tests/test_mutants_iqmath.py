"""The static Q63 helpers of iqmath.c, tested directly (a stronger check asked for by a
surviving mutant of `make mutants`, docs/mutants.md).

mul_q63(a, b) must be floor(a b / 2^63) exactly and round_shift(v, s) must be round(v / 2^s)
with halves up.  Through the public functions an error of one Q63 unit in mul_q63 is invisible:
the sine and cosine round the kernels' Q63 results to at most Q30, so a result changes only
when the exact value lies within a few 2^-63 of a rounding boundary.  Here the helpers are
compiled on their own (iqmath.c #included by a small driver, with the host build's flags) and
compared with exact integer arithmetic on edge values and seeded random ones.

Seeded fault this check must catch: mutants/catalogue.toml `mul_q63_dropped_bit` (bit 63 of the
128-bit product dropped: the result is one unit low whenever that bit is set).
"""
from __future__ import annotations

import random
import subprocess
from pathlib import Path

import pytest

from mutants.run import host_cc_command

TOP = Path(__file__).resolve().parents[1]
SRC = TOP / "firmware" / "src"
Q63_ONE = 1 << 63

DRIVER = r"""
#include "iqmath.c"
#include <stdio.h>

int main(void)
{
    char op;
    unsigned long long a, b;
    while (scanf(" %c %llu %llu", &op, &a, &b) == 3) {
        unsigned long long r = op == 'm' ? (unsigned long long)mul_q63(a, b)
                                         : (unsigned long long)round_shift(a, (int)b);
        printf("%llu\n", r);
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def helpers(fw, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("q63")
    (d / "driver.c").write_text(DRIVER)
    exe = d / "q63"
    # the build's flags; the driver itself is not firmware (stdio), so no -Werror for it
    cmd = [f for f in host_cc_command("iqmath.c") if f != "-Werror"]
    subprocess.run(cmd + [f"-I{SRC}", "-Wno-missing-prototypes", "-Wno-unused-function",
                          str(d / "driver.c"), "-o", str(exe)], check=True)
    return exe


def run(exe: Path, rows: list[tuple[str, int, int]]) -> list[int]:
    text = "".join(f"{op} {a} {b}\n" for op, a, b in rows)
    out = subprocess.run([str(exe)], input=text, capture_output=True, text=True, check=True).stdout
    return [int(x) for x in out.split()]


def q63_values(n: int, seed: int) -> list[int]:
    rng = random.Random(seed)
    edges = [0, 1, 2, (1 << 31) - 1, 1 << 31, (1 << 32) - 1, 1 << 32, (1 << 32) + 1, (1 << 62) - 1,
             1 << 62, Q63_ONE - 1, Q63_ONE]
    return edges + [rng.randrange(0, Q63_ONE + 1) for _ in range(n)]


def test_mul_q63_is_the_exact_floor(helpers):
    vals = q63_values(400, seed=63)
    rng = random.Random(64)
    pairs = [(a, b) for a in vals[:12] for b in vals[:12]] + [(a, rng.choice(vals)) for a in vals]
    got = run(helpers, [("m", a, b) for a, b in pairs])
    bad = [(a, b, g, (a * b) >> 63) for (a, b), g in zip(pairs, got) if g != (a * b) >> 63]
    assert not bad, bad[:5]


def test_round_shift_rounds_halves_up(helpers):
    rng = random.Random(65)
    rows = [("r", v, s) for s in (1, 2, 31, 32, 33, 62, 63)
            for v in [0, 1, (1 << s) - 1, 1 << (s - 1), (1 << 64) - 1, rng.randrange(1 << 64)]]
    got = run(helpers, rows)
    want = [(v + (1 << (s - 1))) >> s for _, v, s in rows]
    assert got == want
