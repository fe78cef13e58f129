"""Arithmetic backends of the reference twin.

The reference algorithms are written once, on numpy arrays whose first axis is a batch of
independent trajectories (length 1 for a single run).  The element type decides the
arithmetic:

* ``MP(dps)``: dtype=object arrays of mpmath ``mpf`` at ``dps`` decimal digits (default 50):
  the exact reference;
* ``F64``: float64 arrays: the fast, vectorised path of the fuzzer, itself checked against
  ``MP`` on sampled ticks.

Only the operations below are used by the reference, so every algorithm runs unchanged in
both.  Branches are written with ``where`` so that a batch can take different paths.
"""
from __future__ import annotations

from typing import Any, Callable

import mpmath
import numpy as np

Array = np.ndarray


class Backend:
    """Common interface; see MP and F64."""

    name = "?"
    dtype: Any = None

    def arr(self, v: Any) -> Array:
        raise NotImplementedError

    def const(self, v: Any) -> Any:
        raise NotImplementedError

    # elementwise functions
    sin: Callable[[Array], Array]
    cos: Callable[[Array], Array]
    sqrt: Callable[[Array], Array]
    atan2: Callable[[Array, Array], Array]
    floor: Callable[[Array], Array]

    @property
    def pi(self) -> Any:
        raise NotImplementedError

    def where(self, cond: Array, a: Any, b: Any) -> Array:
        return np.where(cond, a, b)

    def mod(self, x: Array, m: Any) -> Array:
        """x - m floor(x / m): the representative in [0, m)."""
        return x - m * self.floor(x / m)

    def wrap(self, x: Array, half: Any) -> Array:
        """The representative of x in [-half, half) modulo 2 half."""
        return self.mod(x + half, 2 * half) - half

    def clip(self, x: Array, lo: Any, hi: Any) -> Array:
        return self.where(x < lo, lo, self.where(x > hi, hi, x))

    def to_float(self, x: Array) -> np.ndarray:
        return np.asarray(x, dtype=np.float64)


class MP(Backend):
    """Exact reference: mpmath at `dps` decimal digits (object arrays)."""

    dtype = object

    def __init__(self, dps: int = 50) -> None:
        # mpf arithmetic (+, -, *, /) uses mpmath's global context, so the precision is set
        # there, for the whole process: the reference only ever raises it.
        self.dps = dps
        self.name = f"mpmath{dps}"
        mpmath.mp.dps = max(mpmath.mp.dps, dps)
        self.sin = np.vectorize(self._wrap1(mpmath.sin), otypes=[object])
        self.cos = np.vectorize(self._wrap1(mpmath.cos), otypes=[object])
        self.sqrt = np.vectorize(self._wrap1(mpmath.sqrt), otypes=[object])
        self.floor = np.vectorize(self._wrap1(mpmath.floor), otypes=[object])
        self.atan2 = np.vectorize(self._wrap2(mpmath.atan2), otypes=[object])

    def _wrap1(self, f: Callable[[Any], Any]) -> Callable[[Any], Any]:
        def g(x: Any) -> Any:
            with mpmath.workdps(self.dps):
                return f(mpmath.mpf(x))
        return g

    def _wrap2(self, f: Callable[[Any, Any], Any]) -> Callable[[Any, Any], Any]:
        def g(y: Any, x: Any) -> Any:
            with mpmath.workdps(self.dps):
                return f(mpmath.mpf(y), mpmath.mpf(x))
        return g

    def arr(self, v: Any) -> Array:
        with mpmath.workdps(self.dps):
            a = np.asarray(v, dtype=object)
            return np.vectorize(lambda t: mpmath.mpf(t), otypes=[object])(a) if a.size else a

    def const(self, v: Any) -> Any:
        with mpmath.workdps(self.dps):
            return mpmath.mpf(v)

    @property
    def pi(self) -> Any:
        with mpmath.workdps(self.dps):
            return +mpmath.pi


class F64(Backend):
    """Fast reference: IEEE double, vectorised over the batch."""

    name = "float64"
    dtype = np.float64
    sin = staticmethod(np.sin)
    cos = staticmethod(np.cos)
    sqrt = staticmethod(np.sqrt)
    atan2 = staticmethod(np.arctan2)
    floor = staticmethod(np.floor)

    def arr(self, v: Any) -> Array:
        return np.asarray(np.asarray(v, dtype=object).astype(np.float64) if
                          isinstance(v, np.ndarray) and v.dtype == object else v, dtype=np.float64)

    def const(self, v: Any) -> float:
        return float(v)

    @property
    def pi(self) -> float:
        return float(np.pi)
