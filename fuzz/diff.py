"""The differential runner: the firmware against the reference, tick by tick, stage by stage.

The simulator records the firmware's raw inputs and, per tick, a trace of what it computed
(fw_trace_t: the odometry increments, the state after the prediction and after each
correction, the latency-compensated fixes, the gate decisions, the planner's input and
output, the wheel setpoints).  This module feeds the same raw inputs to the reference and
compares every stage with the exact function of the firmware's own previous stage, so each
comparison sees the rounding of one stage only and its budget is a short formula in the Q
formats (derived below and in docs/fuzz.md).  A free-running reference (its own state from
the start) is compared too, with a budget that grows with the trajectory length.

Stages and budgets (p, a, c, g, t, s = Q_POS, Q_ANGLE, Q_COV, Q_GAIN, Q_TRIG, Q_SPEED bits;
LSB_x = 2^-x; tests/test_odometry.py, test_ekf.py, test_latency.py, test_drive.py derive the
single-step figures):

* raw inputs (exact, integer): encoder changes and their validation, collision detection,
  sensor word validation, every radio byte's outcome and command;
* odometry: d_l, d_r, dtheta 0.5 LSB; dx 0.57 LSB_p; dy 1 + 2^-9 LSB_p;
* prediction from the firmware's increments: x, y 0.5 + 2^-14 LSB_p; theta exact, except
  that a heading crossing 0 / 2 pi is normalised with the integer turn 2 K_ANGLE_HALF, which
  differs from 2 pi by d_turn < 1 LSB_a (every stage); P: 1.003 + 0.5 + 1e-6 + 2 * 0.503 * 2^(c-t) * 4 (1 + |a|) LSB_c;
  pulse accumulator and flush: exact;
* latency compensation from the firmware's motions: x, y exact, theta 1 LSB_a, R 0.5 LSB_c;
* each correction: a scalar update i adds, to the errors e (state) and E (covariance)
  carried from the earlier updates of the same fix,
      dK_j   <= 0.5 LSB_g + (E_ji + |K_j| E_ii) / S
      e_j'   <= e_j + |K_j| e_i + |nu| dK_j + 0.5 LSB_j (+ |K_j| 1 LSB_a if nu wrapped)
      E_jk'  <= E_jk + |K_j| E_ik + |P_ik| dK_j + 0.5 LSB_c,
  the first-order propagation of the rounding through (4.9-4.11);
* the gate: nu^2 > gate^2 S is a discrete decision; it counts as a disagreement only where
  the reference lies farther than eps_gate = 2 LSB_c (in nu^2) from the boundary; within it
  the reference follows the firmware's decision.

float64 (the fast path) represents every compared quantity with a relative error below
2^-52, i.e. below 1e-6 LSB for the formats used; FLOAT_SLACK covers it, and the mpmath
path (50 digits) is run on sampled ticks and on every failure to confirm.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from reference import angles as ra
from reference import ekf as re
from reference import odometry as ro
from reference import radio as rr
from reference import sensors as rs
from reference.backend import F64, MP, Backend
from reference.latency import Motions
from reference.params import Params

FLOAT_SLACK = 1e-3  # LSB: float64 rounding of the reference, far above its real size
COV = ("xx", "xy", "xt", "yy", "yt", "tt")
IDX = {"xx": (0, 0), "xy": (0, 1), "xt": (0, 2), "yy": (1, 1), "yt": (1, 2), "tt": (2, 2)}


@dataclasses.dataclass
class Violation:
    tick: int
    world: int
    quantity: str
    error_lsb: float
    bound_lsb: float

    def __str__(self) -> str:
        return (f"tick {self.tick} world {self.world}: {self.quantity} off by "
                f"{self.error_lsb:.3f} LSB (budget {self.bound_lsb:.3f})")


@dataclasses.dataclass
class Result:
    ticks: int
    worlds: int
    max_err: dict[str, float]            # LSB
    max_err_phys: dict[str, float]       # physical unit
    lsb_phys: dict[str, float]
    violations: list[Violation]
    near_boundary: dict[str, int]        # discrete decisions within eps (followed)
    comparisons: int

    @property
    def ok(self) -> bool:
        return not self.violations

    def summary(self) -> str:
        worst = ", ".join(f"{k} {v:.3g}" for k, v in sorted(self.max_err.items()))
        return f"{self.ticks} ticks x {self.worlds} worlds, max error [LSB]: {worst}"


class Checker:
    def __init__(self, fw: Any, p: Params, b: Backend | None = None) -> None:
        self.fw, self.p = fw, p
        self.b = b or F64()
        self.q = {c: fw.bits(c) for c in ("POS", "ANGLE", "COV", "GAIN", "TRIG", "SPEED")}
        self.lsb = {c: 2.0 ** -v for c, v in self.q.items()}
        self.max_err: dict[str, float] = {}
        self.max_phys: dict[str, float] = {}
        self.units: dict[str, float] = {}
        self.violations: list[Violation] = []
        self.near: dict[str, int] = {}
        self.n = 0
        self.d_turn = abs(2 * fw.k("angle_half") - 2 * math.pi * 2 ** self.q["ANGLE"])

    # --- bookkeeping -------------------------------------------------------------------------
    def _cmp(self, name: str, got: np.ndarray, want: np.ndarray, bound: Any, cls: str,
             tick: int, mask: np.ndarray | None = None) -> None:
        """got: firmware integers; want: reference values in the same unit (real)."""
        lsb = self.lsb[cls]
        err = np.abs(np.asarray(got, dtype=float) - self.b.to_float(want) / lsb)
        bound = np.broadcast_to(np.asarray(bound, dtype=float) + FLOAT_SLACK, err.shape)
        if mask is not None:
            err = np.where(mask, err, 0.0)
        self._record(name, err, bound, lsb, tick)

    def _record(self, name: str, err: np.ndarray, bound: np.ndarray, lsb: float, tick: int) -> None:
        self.n += int(err.size)
        m = float(np.max(err)) if err.size else 0.0
        self.max_err[name] = max(self.max_err.get(name, 0.0), m)
        self.max_phys[name] = max(self.max_phys.get(name, 0.0), m * lsb)
        self.units[name] = lsb
        for w in np.nonzero(err > bound)[0]:
            if len(self.violations) < 50:
                self.violations.append(Violation(tick, int(w), name, float(err[w]), float(bound[w])))

    def _exact(self, name: str, got: np.ndarray, want: np.ndarray, tick: int) -> None:
        bad = np.asarray(got) != np.asarray(want)
        self._record(name, bad.astype(float), np.zeros(bad.shape), 1.0, tick)

    def result(self, ticks: int, worlds: int) -> Result:
        return Result(ticks, worlds, dict(self.max_err), dict(self.max_phys), dict(self.units),
                      list(self.violations), dict(self.near), self.n)

    # --- helpers -------------------------------------------------------------------------
    def real(self, v: np.ndarray, cls: str) -> np.ndarray:
        return self.b.arr(np.asarray(v, dtype=np.int64)) * self.b.const(self.lsb[cls]) \
            if isinstance(self.b, F64) else self.b.arr([int(x) for x in np.ravel(v)]).reshape(np.shape(v)) / (2 ** self.q[cls])

    def state_from(self, pose: np.ndarray, cov: np.ndarray, pl: np.ndarray, pr: np.ndarray,
                   run: np.ndarray) -> re.State:
        b = self.b
        B = pose.shape[0]
        P = np.zeros((B, 3, 3), dtype=b.dtype)
        for k, (i, j) in IDX.items():
            v = self.real(cov[k], "COV")
            P[:, i, j] = v
            P[:, j, i] = v
        return re.State(self.real(pose["x_m"], "POS"), self.real(pose["y_m"], "POS"),
                        self.real(pose["theta"], "ANGLE"), P, np.asarray(pl, dtype=np.int64),
                        np.asarray(pr, dtype=np.int64), np.asarray(run, dtype=np.int64))

    def cmp_state(self, stage: str, st: re.State, pose: np.ndarray, cov: np.ndarray,
                  e: np.ndarray, E: np.ndarray, tick: int, mask: np.ndarray,
                  th_in: np.ndarray | None = None) -> None:
        """Compare a firmware pose and covariance with the reference state, within the
        budgets e (B, 3) in LSB of each component and E (B, 3, 3) in LSB_c.  th_in: the
        stage's input heading; where the heading crossed 0 / 2 pi the firmware's
        normalisation used the integer turn, which adds d_turn LSB."""
        self._cmp(f"{stage}.x", pose["x_m"], st.x, e[:, 0], "POS", tick, mask)
        self._cmp(f"{stage}.y", pose["y_m"], st.y, e[:, 1], "POS", tick, mask)
        dth = ra.diff(self.real(pose["theta"], "ANGLE"), st.th, self.b)
        eth = e[:, 2]
        if th_in is not None:
            crossed = np.abs(self.b.to_float(st.th - th_in)) > math.pi
            eth = eth + np.where(crossed, self.d_turn, 0.0)
        self._cmp(f"{stage}.theta", np.zeros(len(dth)), dth, eth, "ANGLE", tick, mask)
        for k, (i, j) in IDX.items():
            self._cmp(f"{stage}.P{k}", cov[k], st.P[:, i, j], E[:, i, j], "COV", tick, mask)

    # --- corrections -------------------------------------------------------------------
    def scalar_bound(self, st: re.State, info: re.CorrectInfo, axis: int, e: np.ndarray,
                     E: np.ndarray, nu_wrapped: np.ndarray, use: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Propagate the error budgets through one scalar update (module docstring)."""
        L = self.lsb
        qj = ["POS", "POS", "ANGLE"]
        S = self.b.to_float(info.S)
        K = np.abs(self.b.to_float(info.K))
        nu = np.abs(self.b.to_float(info.nu))
        P = np.abs(np.asarray(self.b.to_float(st.P), dtype=float))
        # budgets in physical units
        ep = e * np.array([L[c] for c in qj])
        Ep = E * L["COV"]
        dK = 0.5 * L["GAIN"] + (Ep[:, :, axis] + K * Ep[:, axis, axis][:, None]) / S[:, None]
        wrap = np.where(nu_wrapped, self.d_turn * L["ANGLE"], 0.0)
        e_new = ep + K * ep[:, axis][:, None] + nu[:, None] * dK + np.array([0.5 * L[c] for c in qj]) \
            + K * wrap[:, None]
        E_new = Ep + K[:, :, None] * Ep[:, axis, :][:, None, :] + P[:, axis, :][:, None, :] * dK[:, :, None] \
            + 0.5 * L["COV"]
        e_out = np.where(use[:, None], e_new / np.array([L[c] for c in qj]), e)
        E_out = np.where(use[:, None, None], E_new / L["COV"], E)
        return e_out, E_out

    def correct_stage(self, name: str, st: re.State, axes_z: list[tuple[int, Any]], R: list[Any],
                      fw_gated: np.ndarray, active: np.ndarray, tick: int,
                      e: np.ndarray, E: np.ndarray) -> tuple[re.State, np.ndarray, np.ndarray]:
        """Sequential scalar updates of one fix; the gate follows the firmware within eps."""
        b, L = self.b, self.lsb
        g2 = float(self.p.v("gate_sigma")) ** 2
        for axis, z in axes_z:
            comp = [st.x, st.y, st.th][axis]
            nu = ra.diff(z, comp, b) if axis == 2 else z - comp
            S = st.P[:, axis, axis] + R[axis]
            dist = np.abs(b.to_float(nu * nu - g2 * S)) / L["COV"]
            near = active & (dist <= 2.0)
            self.near[f"{name}.gate"] = self.near.get(f"{name}.gate", 0) + int(np.sum(near))
            fg = ((fw_gated >> axis) & 1).astype(bool)
            st2, info = re.correct_scalar(st, axis, z, R[axis], active, self.p, b, follow=near,
                                          follow_gated=fg)
            self._exact(f"{name}.gate", info.gated & active & ~near, fg & active & ~near, tick)
            raw = b.to_float(z - comp) if axis == 2 else np.zeros(len(active))
            wrapped = (axis == 2) & ((raw < -math.pi) | (raw >= math.pi))
            use = active & ~info.gated
            e, E = self.scalar_bound(st, info, axis, e, E, wrapped, use)
            st = st2
        return st, e, E


def predict_budget(fw: Any, lsb: dict[str, float], a13: np.ndarray, a23: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    B = len(a13)
    e = np.zeros((B, 3))
    e[:, 0] = e[:, 1] = 0.5 + 2.0 ** -14
    e[:, 2] = 0.0  # exact integer addition; a crossing of 0 / 2 pi adds d_turn (cmp_state)
    amax = np.maximum(np.abs(a13), np.abs(a23))
    jac = 2 * 0.503 * 2.0 ** (fw.bits("COV") - fw.bits("TRIG")) * 4 * (1 + amax)
    E = np.zeros((B, 3, 3))
    E[:, :, :] = (1.003 + 0.5 + 1e-6 + jac)[:, None, None]
    return e, E


def world_streams(rec: Any) -> list[tuple[bytes, np.ndarray]]:
    """Per world: the raw radio byte stream and, per byte, the tick it arrived in."""
    T, B = rec.inputs.shape
    out = []
    for w in range(B):
        n = rec.inputs["radio_n"][:, w].astype(int)
        data = bytearray()
        ticks = []
        for t in range(T):
            data.extend(int(x) for x in rec.inputs["radio"][t, w, : n[t]])
            ticks.extend([t] * n[t])
        out.append((bytes(data), np.array(ticks, dtype=np.int64)))
    return out


def check(rec: Any, fw: Any, p: Params, b: Backend | None = None) -> Result:
    """Compare a whole recorded run (sim.Record with traces) with the reference."""
    T, B = rec.traces.shape
    C = Checker(fw, p, b)
    bk = C.b
    tr, inp = rec.traces, rec.inputs
    enc = rs.Encoders(B, p)
    coll = rs.Collisions(B, p)
    # radio: the reference receiver over each world's whole stream, outcomes per tick
    streams = world_streams(rec)
    outcomes: list[dict[int, list[rr.Outcome]]] = []
    for data, ticks in streams:
        per: dict[int, list[rr.Outcome]] = {}
        for o in rr.receive(data):
            per.setdefault(int(ticks[o.index]), []).append(o)
        outcomes.append(per)
    use = {k: np.ones(B, dtype=bool) for k in ("compass", "accel", "gv", "lv")}
    motions = Motions(B, p, bk)
    prev = (rec.start["x_m"], rec.start["y_m"], rec.start["theta"])
    prev_pose = np.zeros(B, dtype=tr["x"].dtype)
    prev_pose["x_m"], prev_pose["y_m"], prev_pose["theta"] = prev
    prev_cov = np.zeros(B, dtype=tr["p"].dtype)
    for k in COV:
        prev_cov[k] = rec.start[k]
    prev_pl, prev_pr = rec.start["noise_pulses_l"], rec.start["noise_pulses_r"]
    prev_run = rec.start["gv_gated_run"]
    code = {name: i for i, name in enumerate(rr.REASONS)}
    for t in range(T):
        row, x = tr[t], inp[t]
        # --- radio bytes: every outcome and command, exactly --------------------------
        gv = {"have": np.zeros(B, dtype=bool), "x": np.zeros(B, dtype=np.int64),
              "y": np.zeros(B, dtype=np.int64), "th": np.zeros(B, dtype=np.int64)}
        for w in range(B):
            want = [(code[o.reason], o.fields.get("cmd", 255) if o.reason == "ok" else 255)
                    for o in outcomes[w].get(t, [])]
            got = [(int(r), int(c)) for r, c in zip(row["radio_result"][w], row["radio_cmd"][w])
                   if r != -1]
            C._exact("radio.outcome", np.array([got != want]), np.array([False]), t)
            for o in outcomes[w].get(t, []):
                if o.reason != "ok":
                    continue
                f = o.fields
                if f["cmd"] == 5 and use["gv"][w] and rs.pose_ok(f["x_mm"], f["y_mm"], f["theta_decideg"], p):
                    gv["have"][w] = True
                    gv["x"][w], gv["y"][w], gv["th"][w] = f["x_mm"], f["y_mm"], f["theta_decideg"]
                if f["cmd"] == 9:
                    use["compass"][w], use["accel"][w] = bool(f["use_compass"]), bool(f["use_accel"])
                    use["gv"][w], use["lv"][w] = bool(f["use_global_vision"]), bool(f["use_local_vision"])
        # --- encoders and collisions, exactly -------------------------------------------
        dn, rc = enc.step(np.stack([x["enc_l"], x["enc_r"]], axis=1))
        C._exact("odo.pulses", np.stack([row["odo"]["dn_l"], row["odo"]["dn_r"]], 1), dn, t)
        C._exact("odo.rc", row["odo_rc"], rc, t)
        hit = coll.step(x["accel"][:, 0], x["accel"][:, 1], use["accel"] & (x["accel_new"] != 0))
        C._exact("collision", row["collision"].astype(bool), hit | (rc == rs.RESYNC), t)
        # --- odometry ---------------------------------------------------------------------
        inc = (ro.step_arc if p.cfg.odo_arc else ro.step_segment)(dn[:, 0], dn[:, 1], p, bk)
        o = row["odo"]
        C._cmp("odo.dl", o["dl_m"], inc.dl, 0.5 + 1e-7, "POS", t)
        C._cmp("odo.dr", o["dr_m"], inc.dr, 0.5 + 1e-7, "POS", t)
        C._cmp("odo.dtheta", o["dtheta"], inc.dtheta, 0.5 + 1e-7, "ANGLE", t)
        C._cmp("odo.dx", o["dx_m"], inc.dx, 0.57, "POS", t)
        C._cmp("odo.dy", o["dy_m"], inc.dy, 1 + 2 ** -9, "POS", t)
        # --- prediction, from the firmware's previous state and increments --------------
        st = C.state_from(prev_pose, prev_cov, prev_pl, prev_pr, prev_run)
        fw_inc = ro.Increment(C.real(o["dl_m"], "POS"), C.real(o["dr_m"], "POS"), C.real(o["dx_m"], "POS"),
                              C.real(o["dy_m"], "POS"), C.real(o["dtheta"], "ANGLE"), C.real(o["ds_m"], "POS"))
        collision = row["collision"].astype(bool)
        st_pred, info = re.predict(st, fw_inc, o["dn_l"].astype(np.int64), o["dn_r"].astype(np.int64),
                                   collision, p, bk)
        C._exact("predict.flush", row["flushed"].astype(bool), info.flushed, t)
        C._exact("predict.pulses", np.stack([row["noise_pulses_l"], row["noise_pulses_r"]], 1),
                 np.stack([st_pred.pulses_l, st_pred.pulses_r], 1), t)
        e, E = predict_budget(fw, C.lsb, bk.to_float(info.a13), bk.to_float(info.a23))
        all_w = np.ones(B, dtype=bool)
        C.cmp_state("predict", st_pred, row["x_pred"], row["p_pred"], e, E, t, all_w, st.th)
        C._cmp("predict.motion_x", row["motion"]["x_m"], info.motion_x, 0.5 + 2 ** -14, "POS", t)
        C._cmp("predict.motion_y", row["motion"]["y_m"], info.motion_y, 0.5 + 2 ** -14, "POS", t)
        motions.push(C.real(row["motion"]["x_m"], "POS"), C.real(row["motion"]["y_m"], "POS"),
                     C.real(row["motion"]["theta"], "ANGLE"))
        # --- corrections, each from the firmware's state before it ----------------------
        zero3 = np.zeros((B, 3)), np.zeros((B, 3, 3))
        have_c = use["compass"] & (x["compass_new"] != 0) & rs.compass_ok(x["compass_decideg"], p)
        C._exact("fix.compass", row["fix_compass"].astype(bool), have_c, t)
        st_c = C.state_from(row["x_pred"], row["p_pred"], row["noise_pulses_l"], row["noise_pulses_r"], prev_run)
        zc = bk.arr(x["compass_decideg"].astype(np.int64)) * bk.pi / 1800
        C._cmp("fix.compass.z", row["z_compass"], zc, 0.5 + 1e-6, "ANGLE", t, have_c)
        zc_fw = C.real(row["z_compass"], "ANGLE")
        st_c2, ec, Ec = C.correct_stage("compass", st_c, [(2, zc_fw)], [0, 0, bk.const(p.v("r_compass"))],
                                        row["gated_compass"].astype(np.int64), have_c, t, *zero3)
        C.cmp_state("compass", st_c2, row["x_compass"], row["p_compass"], ec, Ec, t, have_c, st_c.th)
        have_l = use["lv"] & (x["lv_new"] != 0) & rs.pose_ok(x["lv_x_mm"].astype(np.int64), x["lv_y_mm"].astype(np.int64),
                                                           x["lv_theta_decideg"].astype(np.int64), p)
        C._exact("fix.lv", row["fix_lv"].astype(bool), have_l, t)
        _pose_stage(C, "lv", row, x["lv_x_mm"], x["lv_y_mm"], x["lv_theta_decideg"], have_l, motions,
                    p.i("lat_lv_ms"), p.i("lat_lv_jitter_ms"), row["x_compass"], row["p_compass"],
                    row["x_lv"], row["p_lv"], row["z_lv"], row["r_lv"], row["gated_lv"], prev_run, t)
        C._exact("fix.gv", row["fix_gv"].astype(bool), gv["have"], t)
        _pose_stage(C, "gv", row, gv["x"], gv["y"], gv["th"], gv["have"], motions,
                    p.i("lat_gv_ms"), p.i("lat_gv_jitter_ms"), row["x_lv"], row["p_lv"],
                    row["x"], row["p"], row["z_gv"], row["r_gv"], row["gated_gv"], prev_run, t)
        prev_pose, prev_cov = row["x"], row["p"]
        prev_pl, prev_pr, prev_run = row["noise_pulses_l"], row["noise_pulses_r"], row["gv_gated_run"]
    return C.result(T, B)


def _pose_stage(C: Checker, name: str, row: Any, xmm: Any, ymm: Any, th: Any, have: np.ndarray,
                motions: Motions, lat: int, jit: int, pose_in: Any, cov_in: Any, pose_out: Any,
                cov_out: Any, z_fw: Any, r_fw: Any, gated: Any, run: Any, t: int) -> None:
    from reference import latency as rl

    b, p = C.b, C.p
    z = (b.arr(np.asarray(xmm, dtype=np.int64)) / 1000, b.arr(np.asarray(ymm, dtype=np.int64)) / 1000,
         b.arr(np.asarray(th, dtype=np.int64)) * b.pi / 1800)
    z_now, r_extra = rl.compensate(motions, lat, jit, z, b)
    # the fix (mm -> m rounded once: 0.5 LSB) moved by the firmware's own motions (exact)
    C._cmp(f"fix.{name}.x", z_fw["x_m"], z_now[0], 0.5 + 1e-6, "POS", t, have)
    C._cmp(f"fix.{name}.y", z_fw["y_m"], z_now[1], 0.5 + 1e-6, "POS", t, have)
    dz = ra.diff(C.real(z_fw["theta"], "ANGLE"), z_now[2], b)
    C._cmp(f"fix.{name}.theta", np.zeros(len(dz)), dz, 1.5, "ANGLE", t, have)
    for i in range(3):
        C._cmp(f"fix.{name}.r_extra", r_fw[:, i], r_extra[i], 0.5, "COV", t, have)
    st = C.state_from(pose_in, cov_in, row["noise_pulses_l"], row["noise_pulses_r"], run)
    pre = "gv" if name == "gv" else "lv"
    R = [b.const(p.v(f"r_{pre}_x")) + C.real(r_fw[:, 0], "COV"), b.const(p.v(f"r_{pre}_y")) + C.real(r_fw[:, 1], "COV"),
         b.const(p.v(f"r_{pre}_theta")) + C.real(r_fw[:, 2], "COV")]
    zf = (C.real(z_fw["x_m"], "POS"), C.real(z_fw["y_m"], "POS"), C.real(z_fw["theta"], "ANGLE"))
    B = len(have)
    st2, e, E = C.correct_stage(name, st, [(0, zf[0]), (1, zf[1]), (2, zf[2])], R,
                                np.asarray(gated, dtype=np.int64), have, t, np.zeros((B, 3)), np.zeros((B, 3, 3)))
    if name == "gv":
        # relocalisation after a run of fully gated fixes: P re-inflated (exact)
        full = have & (np.asarray(gated) == 7)
        newrun = np.where(have, np.where(full, np.asarray(run) + 1, 0), np.asarray(run))
        reloc = newrun >= p.i("gate_reset_count")
        C._exact("gv.relocalised", row["relocalised"].astype(bool), reloc, t)
        pmax = b.const(p.v("p_max"))
        for i in range(3):
            for j in range(3):
                st2.P[:, i, j] = b.where(reloc, pmax if i == j else b.const(0), st2.P[:, i, j])
        E = np.where(reloc[:, None, None], 0.0, E)
    C.cmp_state(name, st2, pose_out, cov_out, e, E, t, have, st.th)
