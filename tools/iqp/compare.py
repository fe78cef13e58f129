"""One firmware-versus-reference comparison, as a record.

The tests (tests/test_<module>.py) compare a firmware step with its exact twin in reference/
and derive a tolerance for every output; their comparison helpers return a list of `Err`
(what was compared, the error and the tolerance in LSB of the output's Q format, and the
tolerance's formula as the test writes it).  The test asserts `not over(errs)`; the error
table (tools/errors.py, docs/errors.md) collects the same records over many inputs.  One
comparison, two consumers: the table shows exactly what the tests check.
"""
from __future__ import annotations

import dataclasses
from typing import Any, Iterable

# Physical unit of one LSB, per Q class (covariance and Jacobian entries name their own).
UNITS = {"POS": "m", "ANGLE": "rad", "SPEED": "m/s", "TRIG": "1", "GAIN": "1", "COV": "m^2"}


@dataclasses.dataclass(frozen=True)
class Err:
    """|firmware - reference| of one output, in LSB of its format (Q`bits`), and its bound."""

    name: str      # the output, e.g. "x", "P.xy", "a13"
    err: float     # LSB
    bound: float   # LSB; 0: must be exact
    bits: int      # fractional bits of the output's format
    unit: str      # physical unit of the value (m, rad, m^2, m rad, ...)
    formula: str   # the bound as the test derives it

    @property
    def ok(self) -> bool:
        return self.err <= self.bound

    @property
    def err_phys(self) -> float:
        return self.err * 2.0 ** -self.bits


def err(name: str, e: Any, bound: Any, bits: int, unit: str, formula: str) -> Err:
    return Err(name, float(abs(e)), float(bound), bits, unit, formula)


def exact(name: str, equal: bool, formula: str = "exact") -> Err:
    """A discrete or exact output: error 1 (a mismatch) or 0, bound 0."""
    return Err(name, 0.0 if equal else 1.0, 0.0, 0, "", formula)


def over(errs: Iterable[Err]) -> list[Err]:
    """The records beyond their bound (empty: the comparison passes)."""
    return [e for e in errs if not e.ok]


def cov_unit(field: str) -> str:
    """Unit of a covariance entry: x, y in m, theta in rad."""
    u = {"x": "m", "y": "m", "t": "rad"}
    a, b = u[field[0]], u[field[1]]
    return f"{a}^2" if a == b else f"{a} {b}"
