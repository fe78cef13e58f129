"""Physical parameters for the reference twin, read from firmware/ranges.toml.

The reference computes in real numbers, so it takes the *physical* values of ranges.toml
(exact decimals evaluated at 60 digits), never the firmware's rounded integers.  Two kinds
of value are the firmware's own integers because they are exact by nature: encoder pulse
limits and the process-noise flush threshold (a pulse count that depends on Q_COV).
"""
from __future__ import annotations

import dataclasses
from functools import lru_cache
from typing import Any

import mpmath

from iqp import config


@dataclasses.dataclass(frozen=True)
class Params:
    """The parameters of one configuration, as exact mpf values (SI units, radians)."""

    cfg: config.QConfig
    entries: dict[str, config.Entry]
    nominal_odometry: bool = False
    quantized: bool = False

    def v(self, name: str) -> Any:
        """The value of constant `name` (mpf, SI units, radians).

        With quantized=False: the physical value of ranges.toml.  With quantized=True: the
        value the firmware's integer constant stands for (its integer / 2^q, exactly), so a
        comparison sees only the rounding of the arithmetic; tests/test_config.py checks
        that every such integer is its physical value rounded to nearest.
        """
        e = self.entries[name]
        if e.kind != "const":
            raise KeyError(f"{name} is a range")
        if not self.quantized or self.cfg.bits(e.q) is None:
            return e.value
        return config.from_int(e, config.to_int(e, e.value, self.cfg, "nearest"), self.cfg)

    def rng(self, name: str) -> tuple[Any, Any]:
        e = self.entries[name]
        return e.lo, e.hi

    def i(self, name: str) -> int:
        """An integer constant (pulse counts, sizes, thresholds)."""
        x = self.v(name)
        if x != mpmath.floor(x):
            raise ValueError(f"{name} is not an integer")
        return int(x)

    # --- odometry parameters in use (9.1) -------------------------------------------------
    # (3.2.1) d = pulses / (pulses per mm) = pulses * (metres per pulse); (3.2) dtheta =
    # (d_r - d_l) / a = pulses_r * (rad per pulse)_r - pulses_l * (rad per pulse)_l.
    @property
    def m_per_pulse_l(self) -> Any:
        return self.v("m_per_pulse_nom" if self.nominal_odometry else "m_per_pulse_left_cal")

    @property
    def m_per_pulse_r(self) -> Any:
        return self.v("m_per_pulse_nom" if self.nominal_odometry else "m_per_pulse_right_cal")

    @property
    def rad_per_pulse_l(self) -> Any:
        return self.v("rad_per_pulse_nom" if self.nominal_odometry else "rad_per_pulse_left_cal")

    @property
    def rad_per_pulse_r(self) -> Any:
        return self.v("rad_per_pulse_nom" if self.nominal_odometry else "rad_per_pulse_right_cal")

    @property
    def wheel_base(self) -> Any:
        return self.v("wheel_base_nom" if self.nominal_odometry else "wheel_base_cal")

    def lsb(self, q_class: str) -> Any:
        """One LSB of a Q class of this configuration (e.g. 'POS')."""
        return mpmath.mpf(2) ** -self.cfg.bits(q_class)


@dataclasses.dataclass(frozen=True)
class FloatParams(Params):
    """The same parameters with every value converted to float (int for i()) once, for the
    float64 paths that evaluate the reference on every simulated tick (fuzz/sim.py's model
    noise, robust/nees_diag.py's twins): there the mpf-to-float conversion of each constant
    at each use took about a tenth of the run.  Values are those of Params, rounded to
    double; not for the exact (MP) backend."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "_cache", {})

    @classmethod
    def of(cls, p: Params) -> "FloatParams":
        return cls(**{f.name: getattr(p, f.name) for f in dataclasses.fields(p)})

    def _cached(self, key: tuple[str, str], f: Any) -> Any:
        c = self._cache  # type: ignore[attr-defined]
        if key not in c:
            c[key] = f()
        return c[key]

    def v(self, name: str) -> Any:
        return self._cached(("v", name), lambda: float(super(FloatParams, self).v(name)))

    def i(self, name: str) -> int:
        return self._cached(("i", name), lambda: super(FloatParams, self).i(name))

    def rng(self, name: str) -> tuple[Any, Any]:
        return self._cached(("rng", name), lambda: tuple(float(v) for v in super(FloatParams, self).rng(name)))


@lru_cache(maxsize=None)
def params(cfg_pairs: tuple[str, ...] = (), nominal_odometry: bool | None = None,
           quantized: bool = False) -> Params:
    """Parameters of the configuration given as ('Q_POS=24', ...) pairs (default config)."""
    return from_cfg(config.parse_q_overrides(list(cfg_pairs)), nominal_odometry, quantized)


def from_cfg(cfg: config.QConfig, nominal_odometry: bool | None = None,
             quantized: bool = False) -> Params:
    """Parameters of a configuration; the odometry parameters follow its ODO_PARAMS option
    unless nominal_odometry says otherwise."""
    nominal = cfg.odo_nominal if nominal_odometry is None else nominal_odometry
    return Params(cfg=cfg, entries=config.load_entries(cfg), nominal_odometry=nominal,
                  quantized=quantized)
