#!/usr/bin/env python3
"""The module-versus-reference error table: docs/errors.md (and docs/img/errors_ratio.png).

    tools/errors.py                     the table of the default configuration (a few minutes)
    tools/errors.py Q_COV=28 Q_POS=26   another configuration (the doc says which)
    tools/errors.py --scale 0.1 --out /tmp/e.md     a quick smoke run, written elsewhere

For every firmware module and its exact twin in reference/, every output is compared over
many inputs inside the module's documented contract (REQUIRES of its header) and at its
edges, and the table gives the number of inputs, the max and mean |error| in LSB of the
output's Q format and in physical units, the tolerance the corresponding test derives (with
its formula) and the largest ratio error/tolerance seen.

Nothing here compares anything itself: the comparisons are the tests' own helpers
(tests/test_<module>.py, returning iqp.compare.Err records; the test asserts them, this tool
collects them), and the inputs come from the tests' own hypothesis strategies, run with
derandomize=True (deterministic: the same table on every run of the same code) and many more
examples than the test suite uses.  VFH+ is judged by reference.vfh.compare, the rules the
test and the fuzzer share; radio and angle by the tests' exact checks.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import re
import sys
import time
from pathlib import Path
from typing import Any, Callable, Iterable

TOP = Path(__file__).resolve().parents[1]
for _p in (TOP, TOP / "tools", TOP / "tests"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

import mpmath  # noqa: E402
from hypothesis import HealthCheck, Phase, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from iqp.binding import Firmware, load  # noqa: E402
from iqp.compare import Err, err, exact  # noqa: E402
from reference.params import params  # noqa: E402

DOC = TOP / "docs" / "errors.md"
PLOT = TOP / "docs" / "img" / "errors_ratio.png"
# A ratio error/tolerance at or above this is reported as a finding (close to the bound).
CLOSE = 0.9
# Below this, the tolerance may be looser than needed.
LOOSE = 0.5


# ---- the accumulation -----------------------------------------------------------------------

@dataclasses.dataclass
class Stat:
    """One row of the table: one output of one module over all its inputs."""

    module: str
    name: str
    bits: int = 0
    unit: str = ""
    formula: str = ""
    n: int = 0
    max_err: float = 0.0
    sum_err: float = 0.0
    max_ratio: float = 0.0  # over the inputs with a non-zero bound
    bound_lo: float = math.inf
    bound_hi: float = 0.0
    over: int = 0  # inputs beyond the bound
    worst_input: str = ""

    def add(self, e: Err, case: Any) -> None:
        self.n += 1
        self.bits, self.unit, self.formula = e.bits, e.unit, e.formula
        self.sum_err += e.err
        self.bound_lo, self.bound_hi = min(self.bound_lo, e.bound), max(self.bound_hi, e.bound)
        ratio = e.err / e.bound if e.bound > 0 else (math.inf if e.err > 0 else 0.0)
        if e.err > self.max_err or (ratio > self.max_ratio and e.bound > 0):
            self.worst_input = _short(case)
        self.max_err = max(self.max_err, e.err)
        self.max_ratio = max(self.max_ratio, ratio)
        if not e.ok:
            self.over += 1

    @property
    def exact(self) -> bool:
        return self.bound_hi == 0

    @property
    def mean_err(self) -> float:
        return self.sum_err / self.n if self.n else 0.0


def _short(case: Any) -> str:
    s = repr(case)
    return s if len(s) <= 160 else s[:157] + "..."


class Table:
    def __init__(self) -> None:
        self.rows: dict[tuple[str, str], Stat] = {}
        self.inputs: dict[str, int] = {}
        self.skipped: dict[str, int] = {}
        self.seconds: dict[str, float] = {}
        self.notes: dict[str, list[str]] = {}

    def record(self, module: str, errs: Iterable[Err], case: Any) -> None:
        self.inputs[module] = self.inputs.get(module, 0) + 1
        for e in errs:
            key = (module, e.name)
            if key not in self.rows:
                self.rows[key] = Stat(module, e.name)
            self.rows[key].add(e, case)

    def skip(self, module: str) -> None:
        self.skipped[module] = self.skipped.get(module, 0) + 1


def drive(strategy: Any, n: int, body: Callable[[Any], None]) -> None:
    """Run body on n inputs drawn from a hypothesis strategy, deterministically (derandomize),
    without shrinking or the example database."""
    @settings(derandomize=True, database=None, deadline=None, max_examples=max(1, n),
              phases=(Phase.explicit, Phase.generate),
              suppress_health_check=list(HealthCheck))
    @given(strategy)
    def run(case: Any) -> None:
        body(case)
    run()


# ---- the modules ----------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Module:
    name: str
    test: str        # the test module whose helpers and tolerances are used
    n: int           # inputs at --scale 1
    run: Callable[["Ctx", str, int], None]


@dataclasses.dataclass
class Ctx:
    fw: Firmware
    pp: Any  # physical parameters (ranges.toml)
    pq: Any  # the firmware's quantized constants, read exactly
    table: Table
    progress: Callable[[str, int], None]


def _odometry(arc: bool) -> Callable[[Ctx, str, int], None]:
    def run(c: Ctx, name: str, n: int) -> None:
        import test_odometry as T
        units = {"dtheta": ("ANGLE", "rad")}

        def one(case: tuple[int, int]) -> None:
            e = T.errors_lsb(c.fw, c.pp, case[0], case[1], arc)
            errs = []
            for k, v in e.items():
                q, u = units.get(k, ("POS", "m"))
                errs.append(err(k, v, T.BOUND[k], c.fw.bits(q), u, T.FORMULA[k]))
            c.table.record(name, errs, case)
            c.progress(name, c.table.inputs[name])
        for case in T.grid():  # the edges of the pulse range, and around 0
            one(case)
        drive(st.tuples(st.integers(-T.ENC, T.ENC), st.integers(-T.ENC, T.ENC)), n, one)
    return run


def _ekf_predict(c: Ctx, name: str, n: int) -> None:
    import test_ekf as T
    fw = c.fw
    jl, jh = fw.range("jacobian_sum")
    flush = fw.k("noise_flush_pulses")

    def state(case: Any) -> None:
        (x, y, th), dn = case
        c.table.record(name, [dataclasses.replace(e, name="state/Jacobian " + e.name)
                              for e in T.predict_state_errors(fw, c.pq, x, y, th, dn)], case)
        c.progress(name, c.table.inputs[name])

    def apat(case: Any) -> None:
        cov, a13, a23 = case
        c.table.record(name, [dataclasses.replace(e, name="A P Aᵀ " + e.name)
                              for e in T.cov_propagate_errors(fw, cov, a13, a23)], case)
        c.progress(name, c.table.inputs[name])

    def noise(case: Any) -> None:
        ds, th = case
        c.table.record(name, [dataclasses.replace(e, name="noise " + e.name)
                              for e in T.process_noise_errors(fw, c.pq, ds, th)], case)
        c.progress(name, c.table.inputs[name])

    @st.composite
    def full_case(draw: Any) -> Any:
        x, y, th = draw(T.pose_st(fw))
        cov = draw(T.cov_st(fw))
        pl = draw(st.integers(0, flush - 1))
        pr = draw(st.integers(0, flush - 1 - pl))
        return x, y, th, cov, pl, pr, draw(T.odo_st()), draw(st.booleans()), (draw(T.jacobian_sum_st(fw)), draw(T.jacobian_sum_st(fw)))

    def full(case: Any) -> None:
        c.table.record(name, [dataclasses.replace(e, name="A P Aᵀ + Q (ekf_predict) " + e.name)
                              for e in T.predict_full_errors(fw, c.pq, *case)], case)
        c.progress(name, c.table.inputs[name])

    drive(st.tuples(T.pose_st(fw), T.odo_st()), n, state)
    drive(st.tuples(st.one_of(T.cov_st(fw, True), T.cov_st(fw, False)),
                    st.integers(jl, jh), st.integers(jl, jh)), n, apat)
    drive(st.tuples(st.integers(*fw.range("noise_ds")), st.integers(0, 2 * fw.k("angle_half") - 1)),
          n, noise)
    drive(full_case(), n // 2, full)


def _ekf_correct(sensor: str) -> Callable[[Ctx, str, int], None]:
    """One scalar update per input (each component of a vision fix is one), with the
    sensor's variance plus a latency widening r_extra in LAT_R_EXTRA."""
    def run(c: Ctx, name: str, n: int) -> None:
        import test_ekf as T
        fw = c.fw
        axes = [2] if sensor == "compass" else [0, 1, 2]
        pre = {"local": "lv", "global": "gv"}.get(sensor)

        @st.composite
        def case_st(draw: Any) -> Any:
            axis = draw(st.sampled_from(axes))
            x, y, th = draw(T.pose_st(fw))
            cov = draw(st.one_of(T.cov_st(fw, True), T.cov_st(fw, False)))
            z = draw(T.meas_st(fw, axis))
            extra = draw(st.integers(*fw.range("lat_r_extra")))
            return axis, x, y, th, cov, z, extra

        def one(case: Any) -> None:
            axis, x, y, th, cov, z, extra = case
            if sensor == "compass":
                errs = T.correct_scalar_errors(fw, c.pq, x, y, th, cov, 2, z, extra, compass=True)
            else:
                r = fw.k(f"r_{pre}_{'xyt'[axis] if axis < 2 else 'theta'}") + extra
                errs = T.correct_scalar_errors(fw, c.pq, x, y, th, cov, axis, z, r)
            if errs is None:
                c.table.skip(name)
                return
            comp = "xyθ"[axis]
            c.table.record(name, [dataclasses.replace(e, name=f"{comp}-update {e.name}") for e in errs], case)
            c.progress(name, c.table.inputs[name])
        drive(case_st(), n, one)
    return run


def _ekf_correct_pose(sensor: str) -> Callable[[Ctx, str, int], None]:
    """One whole vision fix per input (x, y, theta composed, no latency window), with a
    latency widening r_extra in LAT_R_EXTRA per component."""
    def run(c: Ctx, name: str, n: int) -> None:
        import test_ekf as T
        fw = c.fw

        @st.composite
        def case_st(draw: Any) -> Any:
            x, y, th = draw(T.pose_st(fw))
            cov = draw(T.cov_st(fw, True))  # PSD: a box P makes the composition meaningless
            z = (draw(T.meas_st(fw, 0)), draw(T.meas_st(fw, 1)), draw(T.meas_st(fw, 2)))
            extra = tuple(draw(st.integers(*fw.range("lat_r_extra"))) for _ in range(3))
            return x, y, th, cov, z, extra

        def one(case: Any) -> None:
            errs = T.correct_pose_errors(fw, c.pq, *case, sensor)
            if errs is None:
                c.table.skip(name)
                return
            c.table.record(name, errs, case)
            c.progress(name, c.table.inputs[name])
        drive(case_st(), n, one)
    return run


def _latency(c: Ctx, name: str, n: int) -> None:
    import test_latency as T
    fw = c.fw
    tm, dt = fw.range("tick_motion"), fw.range("odo_dtheta")

    @st.composite
    def case_st(draw: Any) -> Any:
        k = draw(st.integers(0, 2 * fw.k("lat_buf_len")))
        motions = draw(st.lists(st.tuples(st.integers(*tm), st.integers(*tm), st.integers(*dt)),
                                min_size=k, max_size=k))
        jitter = draw(st.integers(0, fw.k("lat_jitter_max_ms")))
        lat = draw(st.integers(jitter, fw.k("lat_buf_len") - 1 - jitter))
        z = (draw(st.integers(0, fw.k("field_x"))), draw(st.integers(0, fw.k("field_y"))),
             draw(st.integers(0, 2 * fw.k("angle_half") - 1)))
        return motions, lat, jitter, z

    def one(case: Any) -> None:
        c.table.record(name, T.compensation_errors(fw, c.pp, *case), (len(case[0]),) + case[1:])
        c.progress(name, c.table.inputs[name])
    drive(case_st(), n, one)


def _drive(c: Ctx, name: str, n: int) -> None:
    import test_drive as T
    fw = c.fw

    def law(s: int) -> None:
        c.table.record(name, [dataclasses.replace(e, name="speed law " + e.name)
                              for e in T.speed_law_errors(fw, c.pq, s)], s)
        c.progress(name, c.table.inputs[name])

    def delta(case: tuple[int, int]) -> None:
        c.table.record(name, [dataclasses.replace(e, name="delta-angle " + e.name)
                              for e in T.delta_angle_errors(fw, c.pq, *case)], case)
        c.progress(name, c.table.inputs[name])

    def ramp(case: tuple[int, int]) -> None:
        c.table.record(name, [dataclasses.replace(e, name="ramp " + e.name)
                              for e in T.ramp_errors(fw, c.pq, *case)], case)
        c.progress(name, c.table.inputs[name])

    drive(st.integers(*fw.range("plan_dist")), n, law)
    drive(st.tuples(st.integers(*fw.range("robot_speed")), st.integers(*fw.range("innov_angle_rad"))), n, delta)
    ws = st.integers(*fw.range("wheel_speed"))
    drive(st.tuples(ws, ws), n, ramp)


def _vfh(c: Ctx, name: str, n: int) -> None:
    """reference.vfh.compare (the test's and the fuzzer's rules) on the test's scenes, and the
    numbers behind its verdicts: each sector distance against the interval dist_interval
    allows, the free distance likewise, the heading against tol.heading."""
    import test_vfh as T
    from reference import vfh as ref_vfh
    pl = T.Planner(c.fw)
    tol = ref_vfh.Tol.of(pl.prm)
    up = mpmath.mpf(2) ** -pl.P
    ua = mpmath.mpf(2) ** -pl.A

    def interval_err(label: str, got: int, want: Any, lo: Any, hi: Any) -> Err:
        """|got - want| in LSB_p, against the side of [lo, hi] it lies on."""
        g = got * up
        side = (hi - want) if g >= want else (want - lo)
        return err(label, (g - want) / up, max(side, 0) / up, pl.P, "m",
                   "dist_interval: 0.5 LSB_p + the ray-direction error (EPS_DIR = 2 LSB_t + 1.5 2^-30, +10 %)")

    def one(sc: Any) -> None:
        cres, r, bad = T.check(pl, sc)
        errs = [exact("compare() verdict", not bad, "reference.vfh.compare: no disagreement beyond Tol")]
        with mpmath.workdps(ref_vfh.DEFAULT_DPS):
            for k in range(pl.prm.sectors):
                # compare() does not judge a distance where the wedge decision is ambiguous
                if r.member[k] <= tol.member or r.wall_side[k] <= tol.eps_dir:
                    continue
                lo, hi = ref_vfh.dist_interval(r, k, tol, pl.prm.dist_max)
                errs.append(interval_err("sector distance", cres.dist[k], r.dist[k], lo, hi))
            options = ref_vfh.search_options(cres.blocked, r, tol, pl.prm.sectors)
            errs.append(exact("chosen sector", not any(b.startswith("chosen") for b in bad),
                              "the reference's, unless a visited sector is within Tol of a decision"))
            errs.append(exact("chosen sector in search(firmware mask)", cres.chosen in options))
            if cres.chosen >= 0 and cres.chosen == r.chosen:
                k = cres.chosen
                if not (r.member[k] <= tol.member or r.wall_side[k] <= tol.eps_dir):
                    lo, hi = ref_vfh.dist_interval(r, k, tol, pl.prm.dist_max)
                    errs.append(interval_err("free distance", cres.free, r.free, lo, hi))
                want = r.centre[k]
                errs.append(err("heading", ref_vfh.wrap(cres.heading * ua - want) / ua, tol.heading / ua, pl.A,
                                "rad", "(LSB_a + 0.52 2^-29) (+10 %)"))
        c.table.record(name, errs, sc)
        if r.chosen != cres.chosen:
            c.table.notes.setdefault(name, []).append(
                f"chosen {cres.chosen} vs reference {r.chosen} ({'allowed' if not bad else 'NOT allowed'})")
        c.progress(name, c.table.inputs[name])
    drive(T.scenes(pl), n, one)


def _radio(c: Ctx, name: str, n: int) -> None:
    import test_radio as T
    from reference import radio as R
    fw = c.fw

    def parse(packet: bytes) -> None:
        reason, fields, before, after = T.c_parse(fw, packet)
        ref_reason, ref_fields = R.parse(packet)
        errs = [exact("parse: reason", reason == ref_reason),
                exact("parse: fields" if reason == "ok" else "parse: rejected, command kept",
                      fields == ref_fields if reason == "ok" else after == before)]
        c.table.record(name, errs, packet.hex())
        c.progress(name, c.table.inputs[name])

    def frames(raw: bytes) -> None:
        c.table.record(name, [exact("framing: events", T.c_events(fw, raw) == R.decode_stream(raw))],
                       raw.hex())
        rcv = T.CReceiver(fw)
        got = rcv.feed(raw)
        want = R.receive(raw)
        c.table.record(name, [exact("receive: outcomes", got == want),
                              exact("receive: counters", rcv.counts() == R.tally(want))], raw.hex())
        c.progress(name, c.table.inputs[name])
    drive(T.packets(), n, parse)
    drive(T.streams, n // 4, frames)


def _angle(c: Ctx, name: str, n: int) -> None:
    import test_angle as T
    fw = c.fw
    turn = 2 * fw.k("angle_half")

    def holds(check: Callable[[], None]) -> bool:
        try:
            check()
            return True
        except AssertionError:
            return False

    def norm(theta: int) -> None:
        c.table.record(name, [exact("angle_normalize", holds(lambda: T.check_normalized(fw, theta)),
                                    "in [0, ANGLE_TURN), congruent mod ANGLE_TURN")], theta)
        c.progress(name, c.table.inputs[name])

    def diff(case: tuple[int, int]) -> None:
        c.table.record(name, [exact("angle_diff (innovation wrap)", holds(lambda: T.check_diff(fw, *case)),
                                    "in [-half, half), congruent, the shortest")], case)
        c.progress(name, c.table.inputs[name])
    cl = T.classes(turn)
    for v in cl:
        norm(v)
    for z in cl[::3]:
        for t in cl[::3]:
            diff((z, t))
    i32 = st.integers(T.INT32_MIN, T.INT32_MAX)
    drive(i32, n, norm)
    drive(st.tuples(i32, i32), n, diff)


MODULES: list[Module] = [
    Module("odometry step, segment model (3.2)", "test_odometry", 3000, _odometry(False)),
    Module("odometry step, arc model (3.1)", "test_odometry", 3000, _odometry(True)),
    Module("EKF prediction (10.8, 10.11, 4.8, 10.12-10.15)", "test_ekf", 1500, _ekf_predict),
    Module("EKF correction, compass", "test_ekf", 2500, _ekf_correct("compass")),
    Module("EKF correction, local vision", "test_ekf", 2500, _ekf_correct("local")),
    Module("EKF correction, global vision", "test_ekf", 2500, _ekf_correct("global")),
    Module("EKF correction, whole vision fix (x, y, θ composed)", "test_ekf", 1500,
           _ekf_correct_pose("global")),
    Module("latency compensation (10.6)", "test_latency", 600, _latency),
    Module("VFH+ (5.7, 11.2)", "test_vfh", 1000, _vfh),
    Module("drive (11.3, 7.2.8, 2.14)", "test_drive", 2000, _drive),
    Module("radio decoding (7.2.5.1)", "test_radio", 4000, _radio),
    Module("angle normalisation and wrap (10.4)", "test_angle", 10000, _angle),
]

# Outputs of the thesis's equations that the firmware does not expose, and where their error
# is accounted for instead.
NOT_OBSERVABLE = [
    ("EKF corrections", "gain K (4.10)",
     "computed inside ekf_correct_scalar (static, not in the binding); its rounding (0.5 LSB_g) "
     "is part of the state and covariance tolerances (|nu| 0.5 LSB_g, |P_axis,k| 0.5 LSB_g)"),
    ("EKF corrections", "innovation of x, y",
     "z - x in integers (ekf.c innovation()): exact by construction, not separately observable; "
     "the heading innovation is measured through angle_diff, which innovation() calls"),
]


def collect(fw: Firmware, pairs: tuple[str, ...] = (), scale: float = 1.0, only: list[str] | None = None,
            progress: Callable[[str, int], None] | None = None,
            announce: Callable[[int, int, Module, int], None] | None = None,
            done: Callable[[Table, Module], None] | None = None) -> Table:
    """Run the modules (all, or those whose name contains one of `only`) and return the table."""
    table = Table()
    ctx = Ctx(fw, params(pairs), params(pairs, quantized=True), table, progress or (lambda m, n: None))
    mods = [m for m in MODULES if not only or any(o in m.name for o in only)]
    for i, m in enumerate(mods, 1):
        n = max(1, int(m.n * scale))
        if announce:
            announce(i, len(mods), m, n)
        t1 = time.monotonic()
        m.run(ctx, m.name, n)
        table.seconds[m.name] = time.monotonic() - t1
        if done:
            done(table, m)
    return table


def parse_doc(text: str) -> dict[str, dict[str, list[str]]]:
    """The tables of docs/errors.md: module -> output -> the row's cells."""
    out: dict[str, dict[str, list[str]]] = {}
    module = None
    for line in text.splitlines():
        if line.startswith("## "):
            module = line[3:].strip()
            out[module] = {}
        elif module is not None and line.startswith("| ") and not line.startswith("| output") \
                and not line.startswith("|---"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
            out[module][cells[0]] = cells
    return out


# ---- output --------------------------------------------------------------------------------

def fmt(v: float) -> str:
    if v == 0:
        return "0"
    if math.isinf(v):
        return "inf"
    a = abs(v)
    return f"{v:.3g}" if 1e-3 <= a < 1e4 else f"{v:.2e}"


def esc(text: str) -> str:
    """A markdown table cell: | escaped."""
    return text.replace("|", "\\|")


def tol_cell(s: Stat) -> str:
    if s.exact:
        return "0 (exact)"
    if math.isinf(s.bound_lo):
        return "— (measured)"
    if math.isclose(s.bound_lo, s.bound_hi, rel_tol=1e-3):
        return fmt(s.bound_hi)
    return f"{fmt(s.bound_lo)} – {fmt(s.bound_hi)}"


def ratio_cell(s: Stat) -> str:
    if s.exact:
        return "exact" if s.over == 0 else f"**{s.over} mismatches**"
    if math.isinf(s.bound_lo):
        return "—"
    cell = f"{s.max_ratio:.4f}" if s.max_ratio >= 1e-3 else fmt(s.max_ratio)
    return f"**{cell}**" if s.max_ratio >= CLOSE else cell


def write_doc(path: Path, t: Table, fw: Firmware, pairs: list[str], scale: float, seconds: float,
              plot: Path | None) -> None:
    cfg = fw.cfg
    q = cfg["q"]
    lines = [
        "# Errors of the firmware against its reference",
        "",
        "Generated by `make errors` (`tools/errors.py`); do not edit.  Every firmware module against",
        "its exact twin in `reference/` (mpmath, 50 digits), one step at a time from the same inputs",
        "(the firmware's integers read as exact binary fractions), so an error is the rounding of",
        "that step alone.  The comparisons and tolerances are the tests' own",
        "(`tests/test_<module>.py`, helpers returning `iqp.compare.Err`), the inputs the tests'",
        "hypothesis strategies (inside each header's contract and at its edges), run",
        "deterministically (`derandomize=True`) with more examples than `make test` uses.",
        "",
        f"Configuration: `{cfg['name']}` — "
        + ", ".join(f"{k}={q[k]}" for k in sorted(q)) + f", angle unit {'deg' if cfg.get('angle_deg') else 'rad'}"
        + (f" (command line: `{' '.join(pairs)}`)" if pairs else " (the default)") + ".",
        f"Inputs scale {scale:g}; measured in {seconds:.0f} s.",
        "",
        "Columns: *max/mean err* |firmware − reference| in LSB of the output's format (Q*n*) and the",
        "max in physical units; *tolerance* the bound the test asserts, in LSB (a range where it",
        "depends on the input), with the test's formula; *max ratio* the largest err/tolerance over",
        f"the inputs (bold: ≥ {CLOSE}); exact outputs (tolerance 0) give the number of mismatches.",
        "",
    ]
    for m in MODULES:
        rows = [s for (mod, _), s in t.rows.items() if mod == m.name]
        n = t.inputs.get(m.name, 0)
        skipped = t.skipped.get(m.name, 0)
        lines += [f"## {m.name}", "",
                  f"{n} inputs" + (f" ({skipped} more within 1 LSB_c of the gate boundary, not compared)"
                                   if skipped else "")
                  + f"; comparison and tolerances: `tests/{m.test}.py`; {t.seconds.get(m.name, 0):.1f} s.", "",
                  "| output | format | n | max err [LSB] | mean err [LSB] | max err [unit] | tolerance [LSB] | formula | max ratio |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for s in rows:
            phys = "—" if s.exact else f"{fmt(s.max_err * 2.0 ** -s.bits)} {s.unit}"
            form = "—" if s.exact else f"Q{s.bits}"
            lines.append(f"| {esc(s.name)} | {form} | {s.n} | {'—' if s.exact else fmt(s.max_err)} | "
                         f"{'—' if s.exact else fmt(s.mean_err)} | {phys} | {tol_cell(s)} | {esc(s.formula)} | "
                         f"{ratio_cell(s)} |")
        notes = t.notes.get(m.name, [])
        if notes:
            lines += ["", f"Chosen sector differing from the reference: {len(notes)} scene(s), e.g. "
                      + "; ".join(notes[:3]) + "."]
        lines.append("")
    lines += ["## Not separately observable", "", "| module | quantity | why, and where its error is counted |",
              "|---|---|---|"]
    lines += [f"| {esc(a)} | {esc(b)} | {esc(c)} |" for a, b, c in NOT_OBSERVABLE]
    lines += ["", "## Findings", ""]
    measured = [s for s in t.rows.values() if not s.exact and not math.isinf(s.bound_lo)]
    beyond = [s for s in t.rows.values() if s.over]
    close = [s for s in measured if not s.over and s.max_ratio >= CLOSE]
    loose = [s for s in measured if s.max_err > 0 and s.max_ratio < LOOSE]
    if beyond:
        lines.append("**Beyond the tolerance** (a defect of the firmware, the reference or the bound):")
        lines.append("")
        lines += [f"* {s.module} — {esc(s.name)}: {s.over} of {s.n} inputs; worst input `{s.worst_input}`."
                  for s in beyond]
    else:
        lines.append("Beyond the tolerance: none (every error within its bound, every exact output matched).")
    lines += ["", f"Close to the tolerance (max ratio ≥ {CLOSE}): {len(close)} of {len(measured)} measured "
              "outputs.  Where a tolerance is the sum of a step's roundings (0.5 LSB each), the "
              "firmware attains it when the roundings fall the same way: a ratio near 1 says the bound "
              "is tight, not that it is exceeded.  Worst inputs:", ""]
    lines += [f"* {s.module} — {esc(s.name)}: {s.max_ratio:.4f} at `{s.worst_input}`" for s in close]
    lines += ["", f"Far below the tolerance (max ratio < {LOOSE}, error not 0): the bound may be looser than "
              "the arithmetic needs (or the inputs do not reach its worst case):", ""]
    lines += [f"* {s.module} — {esc(s.name)}: {s.max_ratio:.4f} (max {fmt(s.max_err)} LSB of "
              f"{tol_cell(s)})" for s in loose] or ["* none"]
    if plot is not None:
        lines += ["", f"![largest error / tolerance per output](img/{plot.name})"]
    lines.append("")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines))


def write_plot(path: Path, t: Table) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [s for s in t.rows.values() if not s.exact]
    labels = [f"{s.module.split(' (')[0]}: {s.name}" for s in rows]
    vals = [max(s.max_ratio, 1e-6) for s in rows]
    fig, ax = plt.subplots(figsize=(9, 0.22 * len(rows) + 1.2))
    ax.barh(range(len(rows)), vals, color=["tab:red" if v >= CLOSE else "tab:blue" for v in vals])
    ax.axvline(1.0, color="k", lw=1)
    ax.axvline(CLOSE, color="tab:red", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels(labels, fontsize=6)
    ax.invert_yaxis()
    ax.set_xlabel("max |error| / tolerance (log; 1 = the test's bound)")
    ax.set_title("firmware vs reference: largest error relative to the derived tolerance", fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pairs", nargs="*", help="configuration, e.g. Q_COV=28 ANGLE_UNIT=deg")
    ap.add_argument("--scale", type=float, default=1.0, help="multiply every module's input count")
    ap.add_argument("--only", default="", help="modules whose name contains this (comma-separated)")
    ap.add_argument("--out", type=Path, default=DOC)
    ap.add_argument("--no-plot", action="store_true")
    ns = ap.parse_args(argv)
    fw = load(ns.pairs)
    pairs = tuple(ns.pairs)
    last = [0.0]

    def progress(module: str, count: int) -> None:
        now = time.monotonic()
        if now - last[0] >= 5:
            last[0] = now
            print(f"    {module}: {count} inputs", flush=True)

    def announce(i: int, total: int, m: Module, n: int) -> None:
        print(f"[{i}/{total}] {m.name}: {n} drawn inputs per part", flush=True)

    def done(table: Table, m: Module) -> None:
        rows = [s for (mod, _), s in table.rows.items() if mod == m.name]
        bad = [s.name for s in rows if s.over]
        print(f"    {table.inputs.get(m.name, 0)} inputs in {table.seconds[m.name]:.1f} s; "
              f"max ratio {max((s.max_ratio for s in rows if not s.exact), default=0):.4f}"
              + (f"; BEYOND TOLERANCE: {', '.join(bad)}" if bad else ""), flush=True)

    q = fw.cfg["q"]
    print(f"errors: configuration {fw.cfg['name']} ("
          + ", ".join(f"{k}={v}" for k, v in sorted(q.items())) + ")", flush=True)
    t0 = time.monotonic()
    only = [o.strip() for o in ns.only.split(",") if o.strip()]
    table = collect(fw, pairs, ns.scale, only, progress, announce, done)
    seconds = time.monotonic() - t0
    plot = None
    if not ns.no_plot:
        plot = PLOT if ns.out == DOC else ns.out.with_suffix(".png")
        write_plot(plot, table)
    write_doc(ns.out, table, fw, list(pairs), ns.scale, seconds, plot)
    print(f"errors: wrote {ns.out}" + (f" and {plot}" if plot else "") + f" ({seconds:.0f} s)")
    over = [s for s in table.rows.values() if s.over]
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
