"""A closed-loop simulator of the robot's world at 1 ms steps (8.2), vectorised over a batch.

A batch of B independent worlds advances together: numpy arrays of shape (B,) hold each
world's true state, and one call into the firmware (hal_host_tick_many) runs the B firmware
instances for the tick.  The firmware's wheel-speed setpoints move the simulated robots
(closed loop), as in the thesis's simulator: the dynamic model (2.11) driven by the speeds set
in the previous control step (8.2).

What is simulated, and what the firmware reads (exactly its raw inputs, fw_inputs_t):

* wheels and encoders: the true geometry (default: the calibrated parameters of 9.1, or any
  other), wheel slip as a relative per-tick error of the ground travel against the wheel's
  rotation, 16-bit quadrature counters (7.2.4.1);
* walls moved inwards by the robot's radius and static obstacle robots (circles), as in 8.2: a
  step that would cross is refused (the robot stays, its wheels spin: the encoders keep
  counting), and an impact faster than 0.1 m/s gives the accelerometer a braking spike;
* accelerometer (9.2): the longitudinal acceleration plus noise, 1024 counts per g, +-2 g;
* global vision (9.3): a pose fix every `gv.period_ms`, taken `latency +- jitter` ms before the
  packet's last byte reaches the robot, with the noise of 9.3.2, sent as a radio command 5
  (Manchester-coded, 2 raw bytes per ms: 19,200 bit/s) behind any queued command;
* local vision (9.4) and compass (7.2.4.2, 20 Hz) words with their noise and latency;
* radio commands sent by the test or fuzzer (any command of 7.2.5.1, or raw bytes).

Deterministic from the seed.  Everything physical comes from the reference parameters
(ranges.toml), except what describes the world rather than the robot (the slip level, the
sensor periods), which are arguments.
"""
from __future__ import annotations

import dataclasses
import math
from collections import deque
from typing import Any, Iterable

import numpy as np

from iqp.binding import Firmware
from reference import radio as rr
from reference.params import Params

DT = 1e-3
RADIO_BYTES_PER_TICK = 2  # 19,200 bit/s with start and stop bits: 1.92 bytes per ms
HISTORY = 256             # ticks of true poses kept for the sensor latencies


@dataclasses.dataclass
class Sensor:
    """A periodic pose sensor: period, latency (mean and uniform spread) and noise."""

    enabled: bool
    period_ms: int
    latency_ms: int = 0
    jitter_ms: int = 0
    sigma: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x m, y m, theta rad
    dropout: float = 0.0  # probability that a fix is lost


@dataclasses.dataclass
class SimConfig:
    ppm_left: float | None = None   # true pulses per metre (None: the calibrated value)
    ppm_right: float | None = None
    wheel_base: float | None = None  # true wheel base, m
    slip_sigma: float = 0.0          # relative error of each wheel's ground travel per tick
    accel_sigma: float = 0.05        # m/s^2
    gv: Sensor = dataclasses.field(default_factory=lambda: Sensor(False, 33))
    lv: Sensor = dataclasses.field(default_factory=lambda: Sensor(False, 40))
    compass: Sensor = dataclasses.field(default_factory=lambda: Sensor(False, 50))
    accel: bool = True


def default_sensors(p: Params) -> dict[str, Sensor]:
    """The sensors with the thesis's noise and latencies (ch. 9)."""
    f = lambda n: float(p.v(n))  # noqa: E731
    return {
        "gv": Sensor(True, 33, p.i("lat_gv_ms"), p.i("lat_gv_jitter_ms"),
                     (f("sigma_gv_x"), f("sigma_gv_y"), f("sigma_gv_theta"))),
        "lv": Sensor(True, 40, p.i("lat_lv_ms"), p.i("lat_lv_jitter_ms"),
                     (f("sigma_lv_x"), f("sigma_lv_y"), f("sigma_lv_theta"))),
        "compass": Sensor(True, 50, 0, 0, (0.0, 0.0, f("sigma_compass"))),
    }


@dataclasses.dataclass
class Record:
    """What a run produced, tick by tick: (T, B) arrays."""

    true_pose: np.ndarray      # (T, B, 3): x, y, theta after the tick's motion
    inputs: np.ndarray         # (T, B) fw_inputs_t
    outputs: np.ndarray        # (T, B) fw_outputs_t
    traces: np.ndarray | None  # (T, B) fw_trace_t
    collided: np.ndarray       # (T, B) bool: a step was refused
    gv_truth: np.ndarray       # (T, B, 3): the true pose a global-vision fix completing this tick was taken at (nan if none)
    start: dict[str, np.ndarray]  # the firmware's EKF state before the first tick (integers, (B,))


class Sim:
    """B worlds and their firmware instances."""

    def __init__(self, fw: Firmware, p: Params, cfg: SimConfig, start: np.ndarray,
                 obstacles: np.ndarray | None = None, seed: int = 0,
                 init_var: tuple[float, float] = (1e-4, 3e-4)) -> None:
        self.fw, self.p, self.cfg = fw, p, cfg
        start = np.atleast_2d(np.asarray(start, dtype=float))
        self.B = B = start.shape[0]
        self.rng = np.random.default_rng(seed)
        f = lambda n: float(p.v(n))  # noqa: E731
        self.ppm = np.array([cfg.ppm_left or 1000 * f("ppmm_left_cal"),
                             cfg.ppm_right or 1000 * f("ppmm_right_cal")])
        self.a = cfg.wheel_base or f("wheel_base_cal")
        self.r = f("robot_radius")
        self.fx, self.fy = f("field_x"), f("field_y")
        self.obst = np.zeros((B, 0, 2)) if obstacles is None else np.asarray(obstacles, dtype=float)
        self.x, self.y, self.th = start[:, 0].copy(), start[:, 1].copy(), start[:, 2] % (2 * math.pi)
        self.vl = np.zeros(B)
        self.vr = np.zeros(B)
        self.v_prev = np.zeros(B)
        self.pulses = np.zeros((B, 2))  # cumulative wheel rotation in pulses (float)
        self.spike = np.zeros(B, dtype=int)  # ticks of collision braking left
        self.spike_a = np.zeros(B)
        self.hist = np.zeros((HISTORY, B, 3))
        self.hist[:] = np.stack([self.x, self.y, self.th], axis=1)
        self.tick = 0
        self.radio: list[deque[int]] = [deque() for _ in range(B)]
        self.gv_pending: list[deque[tuple[int, np.ndarray]]] = [deque() for _ in range(B)]
        self.qs, self.qp = fw.bits("SPEED"), fw.bits("POS")
        # firmware instances
        self.fw_state = fw.ffi.new(f"fw_t[{B}]")
        qa, qc = fw.bits("ANGLE"), fw.bits("COV")
        for k in range(B):
            x0, y0 = int(round(self.x[k] * 2 ** self.qp)), int(round(self.y[k] * 2 ** self.qp))
            t0 = fw.lib.angle_normalize(int(round(self.th[k] * 2 ** qa)))
            vp, vt = int(init_var[0] * 2 ** qc), int(init_var[1] * 2 ** qc)
            pose = fw.ffi.new("pose_t *", {"x_m": x0, "y_m": y0, "theta": t0})
            fw.lib.fw_init(self.fw_state + k, pose, vp, vt)
        self.in_c, self.inp = fw.array("fw_inputs_t", B)
        self.out_c, self.out = fw.array("fw_outputs_t", B)
        self.tr_c, self.tr = fw.array("fw_trace_t", B)
        self._update_encoders()

    # --- commands -----------------------------------------------------------------------
    def send_raw(self, data: bytes, worlds: Iterable[int] | None = None) -> None:
        for k in (range(self.B) if worlds is None else worlds):
            self.radio[k].extend(data)

    def send(self, cmd: int, worlds: Iterable[int] | None = None, **fields: int) -> None:
        """Queue a radio command (7.2.5.1) for the given worlds (all by default)."""
        self.send_raw(rr.command_frame(cmd, **fields), worlds)

    def send_obstacles(self) -> None:
        for k in range(self.B):
            for i, (ox, oy) in enumerate(self.obst[k]):
                if np.isfinite(ox):
                    self.send(7, [k], number=i, x_mm=int(round(ox * 1000)), y_mm=int(round(oy * 1000)))

    # --- one tick ---------------------------------------------------------------------------
    def _update_encoders(self) -> None:
        counts = np.floor(self.pulses).astype(np.int64) & 0xFFFF
        self.inp["enc_l"] = counts[:, 0]
        self.inp["enc_r"] = counts[:, 1]

    def _move(self) -> np.ndarray:
        """(2.11) with the previous tick's setpoints; returns the refused-step mask."""
        wheel = np.stack([self.vl, self.vr], axis=1) * DT        # wheel rotation, m
        self.pulses += wheel * self.ppm                           # what the encoders count
        ground = wheel * (1 + self.cfg.slip_sigma * self.rng.standard_normal((self.B, 2)))
        d = ground.mean(axis=1)
        dth = (ground[:, 1] - ground[:, 0]) / self.a
        # exact arc of the centre over the step
        small = np.abs(dth) < 1e-12
        safe = np.where(small, 1.0, dth)
        fwd = np.where(small, d, d * np.sin(safe) / safe)
        left = np.where(small, 0.0, d * (1 - np.cos(safe)) / safe)
        nx = self.x + fwd * np.cos(self.th) - left * np.sin(self.th)
        ny = self.y + fwd * np.sin(self.th) + left * np.cos(self.th)
        refused = (nx < self.r) | (nx > self.fx - self.r) | (ny < self.r) | (ny > self.fy - self.r)
        if self.obst.shape[1]:
            dist = np.hypot(nx[:, None] - self.obst[:, :, 0], ny[:, None] - self.obst[:, :, 1])
            refused |= np.any(dist < 2 * self.r, axis=1)
        v = np.abs(d) / DT
        impact = refused & (v > 0.1) & (self.spike == 0)
        self.spike = np.where(impact, 5, np.maximum(self.spike - 1, 0))
        self.spike_a = np.where(impact, np.minimum(v / 0.005, 19.0), self.spike_a)
        self.x = np.where(refused, self.x, nx)
        self.y = np.where(refused, self.y, ny)
        self.th = np.where(refused, self.th, (self.th + dth) % (2 * math.pi))
        v_now = np.where(refused, 0.0, d / DT)
        self.acc = (v_now - self.v_prev) / DT
        self.v_prev = v_now
        return refused

    def _sense(self) -> np.ndarray:
        """Fill this tick's fw_inputs_t; returns the true poses behind global-vision fixes
        completing now (nan elsewhere)."""
        B, t = self.B, self.tick
        self.hist[t % HISTORY] = np.stack([self.x, self.y, self.th], axis=1)
        self._update_encoders()
        inp = self.inp
        inp["accel_new"] = 1 if self.cfg.accel else 0
        a = self.acc + self.cfg.accel_sigma * self.rng.standard_normal(B)
        a = np.where(self.spike > 0, -self.spike_a, a)
        counts = np.clip(np.round(a / 9.81 * 1024), -2047, 2047).astype(np.int16)
        inp["accel"][:, 1] = counts       # driving axis
        inp["accel"][:, 0] = np.clip(np.round(self.cfg.accel_sigma * self.rng.standard_normal(B) / 9.81 * 1024), -2047, 2047)
        inp["accel"][:, 2] = 1024
        inp["compass_new"] = 0
        inp["lv_new"] = 0
        c = self.cfg
        if c.compass.enabled and t % c.compass.period_ms == 0:
            keep = self.rng.random(B) >= c.compass.dropout
            th = self.th + c.compass.sigma[2] * self.rng.standard_normal(B)
            inp["compass_decideg"] = np.round(np.degrees(th % (2 * math.pi)) * 10).astype(int) % 3600
            inp["compass_new"] = keep
        if c.lv.enabled and t % c.lv.period_ms == 0:
            lat = c.lv.latency_ms + self.rng.integers(-c.lv.jitter_ms, c.lv.jitter_ms + 1, B)
            past = self.hist[(t - lat) % HISTORY, np.arange(B)]
            noisy = past + np.array(c.lv.sigma) * self.rng.standard_normal((B, 3))
            inp["lv_x_mm"] = np.clip(np.round(noisy[:, 0] * 1000), -32768, 32767)
            inp["lv_y_mm"] = np.clip(np.round(noisy[:, 1] * 1000), -32768, 32767)
            inp["lv_theta_decideg"] = np.round(np.degrees(noisy[:, 2] % (2 * math.pi)) * 10).astype(int) % 3600
            inp["lv_new"] = self.rng.random(B) >= c.lv.dropout
        gv_truth = np.full((B, 3), np.nan)
        if c.gv.enabled and t % c.gv.period_ms == 0 and t > 0:
            self._queue_gv()
        # radio: up to 2 bytes per tick from each world's queue
        inp["radio_n"] = 0
        for k in range(B):
            q = self.radio[k]
            n = min(len(q), RADIO_BYTES_PER_TICK)
            for i in range(n):
                inp["radio"][k, i] = q.popleft()
            inp["radio_n"][k] = n
            pend = self.gv_pending[k]
            if pend and pend[0][0] == t:
                gv_truth[k] = pend.popleft()[1]
        return gv_truth

    def _queue_gv(self) -> None:
        """A global-vision fix whose last byte arrives `latency` ms after it was taken."""
        c, t = self.cfg.gv, self.tick
        frame_len = 2 * (1 + 9)
        for k in range(self.B):
            if self.rng.random() < c.dropout:
                continue
            done = t + math.ceil((len(self.radio[k]) + frame_len) / RADIO_BYTES_PER_TICK) - 1
            lat = c.latency_ms + int(self.rng.integers(-c.jitter_ms, c.jitter_ms + 1))
            taken = done - lat
            if taken > t or t - taken >= HISTORY:
                continue
            pose = self.hist[taken % HISTORY, k]
            noisy = pose + np.array(c.sigma) * self.rng.standard_normal(3)
            xm, ym = int(round(noisy[0] * 1000)), int(round(noisy[1] * 1000))
            if not (0 <= xm <= int(self.fx * 1000) and 0 <= ym <= int(self.fy * 1000)):
                continue
            dd = int(round(math.degrees(noisy[2] % (2 * math.pi)) * 10)) % 3600
            self.radio[k].extend(rr.command_frame(5, x_mm=xm, y_mm=ym, theta_decideg=dd))
            self.gv_pending[k].append((done, pose.copy()))

    def step(self, trace: bool = True) -> tuple[np.ndarray, np.ndarray]:
        refused = self._move()
        gv_truth = self._sense()
        self.fw.lib.hal_host_tick_many(self.fw_state, self.in_c, self.out_c,
                                       self.tr_c if trace else self.fw.ffi.NULL, self.B)
        self.vl = self.out["vl_mps"] / 2.0 ** self.qs
        self.vr = self.out["vr_mps"] / 2.0 ** self.qs
        self.tick += 1
        return refused, gv_truth

    def run(self, ticks: int, trace: bool = True) -> Record:
        T, B = ticks, self.B
        pose = np.zeros((T, B, 3))
        inputs = np.zeros(T * B, dtype=self.inp.dtype).reshape(T, B)
        outputs = np.zeros(T * B, dtype=self.out.dtype).reshape(T, B)
        traces = np.zeros(T * B, dtype=self.tr.dtype).reshape(T, B) if trace else None
        collided = np.zeros((T, B), dtype=bool)
        gvt = np.zeros((T, B, 3))
        start = self.ekf_state()
        for k in range(T):
            refused, gvt[k] = self.step(trace)
            pose[k] = np.stack([self.x, self.y, self.th], axis=1)
            inputs[k] = self.inp
            outputs[k] = self.out
            if traces is not None:
                traces[k] = self.tr
            collided[k] = refused
        return Record(pose, inputs, outputs, traces, collided, gvt, start)

    def firmware_state(self, k: int) -> Any:
        return self.fw_state[k]

    EKF_FIELDS = ("x_m", "y_m", "theta", "xx", "xy", "xt", "yy", "yt", "tt",
                  "noise_pulses_l", "noise_pulses_r", "gv_gated_run")

    def ekf_state(self) -> dict[str, np.ndarray]:
        """The firmware's EKF state now, per world (integers)."""
        out = {k: np.zeros(self.B, dtype=np.int64) for k in self.EKF_FIELDS}
        for w in range(self.B):
            e = self.fw_state[w].ekf
            for k in ("x_m", "y_m", "theta"):
                out[k][w] = getattr(e.x, k)
            for k in ("xx", "xy", "xt", "yy", "yt", "tt"):
                out[k][w] = getattr(e.p, k)
            for k in ("noise_pulses_l", "noise_pulses_r", "gv_gated_run"):
                out[k][w] = getattr(e, k)
        return out
