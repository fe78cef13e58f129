"""The long closed-loop soak (issue 6, part 2; docs/robustness.md).

    python -m robust.soak --ticks 1000000 --worlds 4 --seed 1 --out reports/robust --img docs/img

B worlds of the closed-loop simulator (fuzz/sim.py) run TICKS ticks each against the firmware
built with ASan + UBSan, trapping on signed overflow and every other undefined behaviour, and
with IQP_CHECKED (every wrapping IQ narrowing aborts): the "san" variant of mk/build.mk.  The
process re-executes itself with libasan preloaded.  What the worlds see:

* random commands every 0.5-6 s: go to (with and without VFH+), wheel speeds (into walls and
  obstacles: collisions), square drive, odometry runs, stop, latency test, sensor use,
  obstacle updates;
* collisions with the walls and with 3 static obstacle robots per world (accelerometer spikes);
* sensor dropouts (10 % of the compass, local and global vision fixes) and latency jitter
  (the thesis's latencies and spreads, ch. 9);
* garbage: radio bursts of random bytes, frames cut short (a sender reset mid-command),
  out-of-range compass, local-vision and accelerometer words, single-tick encoder glitches;
* firmware resets mid-command (fw_init at the true pose with a start error drawn from the
  initial covariance), about every 200 s per world.

Every tick, every world (a violation is counted, the first ones are listed, the exit status
is 1): no trap (the process would abort), P's diagonal in [0, K_P_MAX] and its off-diagonal
in [-K_P_MAX, K_P_MAX] (P is stored as its 6 upper-triangle elements, so symmetric by
representation; its smallest eigenvalue is recorded), heading in [0, ANGLE_TURN), position
within POSE_X/POSE_Y, and no lost command: every intact frame that reaches an idle decoder is
accepted at the tick of its last byte, and nothing else is.

Filter consistency: every SAMPLE_TICKS ticks the NEES e' P^-1 e (e = estimate - true pose,
heading wrapped) of each world; over sliding windows of WINDOW samples pooled over the worlds,
the sum is chi-square with 3 * WINDOW * B degrees of freedom if the filter is consistent and
the samples independent; the fraction of windows inside the two-sided 95 % bounds is the
figure, plotted to docs/img/soak_nees.png with the table in reports/robust/soak.{json,md}.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np

TOP = Path(__file__).resolve().parents[1]
SAMPLE_TICKS = 500    # NEES sampled every 0.5 s (the lag-1 autocorrelation is measured and reported)
WINDOW = 20           # samples per sliding window: 10 s
QUIET_TICKS = 3000    # "clean" samples: no refused step, encoder glitch or reset in the last 3 s
CONFIDENCE = 0.95     # two-sided
IDLE = b"\x00\x00"    # a UART break: violations, the decoder is idle after them (radio.h)
FRAME_BYTES = 20
MAX_LISTED = 20


def asan_env() -> dict[str, str]:
    """The environment the san binding needs: libasan loaded first in the process."""
    lib = subprocess.run(["gcc", "-print-file-name=libasan.so"], capture_output=True, text=True,
                         check=True).stdout.strip()
    env = dict(os.environ, LD_PRELOAD=lib, ASAN_OPTIONS="detect_leaks=0:abort_on_error=1",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    env["PYTHONPATH"] = f"{TOP}:{TOP / 'tools'}"
    return env


class Soak:
    """The worlds, their traffic, and the per-tick checks."""

    def __init__(self, fw: Any, p: Any, worlds: int, seed: int, variant: str) -> None:
        from fuzz.sim import Sim, SimConfig, default_sensors
        from reference import radio as rr

        self.fw, self.p, self.B, self.rr = fw, p, worlds, rr
        self.rng = np.random.default_rng(seed)
        s = default_sensors(p)
        for k in ("gv", "lv", "compass"):
            s[k].dropout = 0.10
        cfg = SimConfig(slip_sigma=0.02, gv=s["gv"], compass=s["compass"], lv=s["lv"])
        rng = self.rng
        B = worlds
        starts = np.column_stack([rng.uniform(0.4, 1.8, B), rng.uniform(0.4, 1.4, B),
                                  rng.uniform(0, 2 * math.pi, B)])
        obst = np.full((B, 3, 2), np.nan)
        for k in range(B):  # obstacles away from the start
            i = 0
            while i < 3:
                o = rng.uniform([0.2, 0.2], [2.0, 1.6])
                if math.hypot(*(o - starts[k, :2])) > 0.3:
                    obst[k, i] = o
                    i += 1
        self.init_var = (1e-4, 3e-4)
        self.last_event = np.full(B, -10**9, dtype=np.int64)  # last refused step, glitch or reset
        soak = self

        class SoakSim(Sim):
            """Sim with garbage sensor words injected after the world filled the inputs."""

            def _sense(self) -> np.ndarray:  # noqa: D401 - extends fuzz.sim.Sim._sense
                tail = self.tail.copy()
                gvt = super()._sense()
                soak._after_sense(tail)
                return gvt

        self.sim = SoakSim(fw, p, cfg, starts, obstacles=obst, seed=seed, init_var=self.init_var)
        self.state = self.sim.fw_view
        # radio bookkeeping per world: the stream index (Sim.tail / Sim.head) at which each
        # tracked frame ends, and whether it reaches an idle decoder
        self.frames: list[deque[tuple[int, bool]]] = [deque() for _ in range(B)]  # (end, protected)
        self.accepted_base = np.zeros(B, dtype=np.int64)
        self.next_cmd = rng.integers(200, 2000, B)
        self.next_reset = rng.integers(50_000, 350_000, B)
        self.qp, self.qa, self.qc = fw.bits("POS"), fw.bits("ANGLE"), fw.bits("COV")
        self.turn = 2 * fw.k("angle_half")
        self.pmax = fw.k("p_max")
        self.pose_x, self.pose_y = fw.range("POSE_X"), fw.range("POSE_Y")
        self.counts: dict[str, int] = dict.fromkeys(
            ("commands", "garbage_bursts", "truncated_frames", "resets", "compass_garbage",
             "lv_garbage", "accel_garbage", "encoder_glitches", "frames_checked", "lost_commands",
             "phantom_commands", "collision_ticks"), 0)
        self.violations: dict[str, int] = {}
        self.listed: list[str] = []
        self.min_eig = math.inf
        self.sim.send_obstacles()  # frames back to back from stream index 0
        for k in range(B):
            assert self.sim.tail[k] % FRAME_BYTES == 0
            self.frames[k].extend(((j + 1) * FRAME_BYTES, True) for j in range(int(self.sim.tail[k]) // FRAME_BYTES))

    # --- traffic ----------------------------------------------------------------------------
    def _queue(self, k: int, data: bytes) -> None:
        """Append to world k's radio queue; the data ends with an intact frame, tracked."""
        self.sim.send_raw(data, [k])
        self.frames[k].append((int(self.sim.tail[k]), True))

    def _random_command(self, k: int) -> bytes:
        rng, rr = self.rng, self.rr
        c = int(rng.choice([4, 4, 4, 1, 1, 8, 0, 2, 3, 6, 9, 7]))
        if c == 4:
            f = dict(x_mm=int(rng.integers(150, 2050)), y_mm=int(rng.integers(150, 1650)),
                     theta_decideg=int(rng.integers(0, 3600)), avoid=int(rng.random() < 0.8))
        elif c == 1:  # short bursts of wheel speeds (they end against a wall otherwise)
            self.next_cmd[k] = min(int(self.next_cmd[k]), self.sim.tick + int(rng.integers(300, 2000)))
            f = dict(left_mm_s=int(rng.integers(-1200, 1201)), right_mm_s=int(rng.integers(-1200, 1201)))
        elif c == 8:
            f = dict(avoid=int(rng.integers(0, 2)))
        elif c == 9:  # mostly everything on; sometimes one sensor off until the next command 9
            on = rng.random(4) > 0.15
            f = dict(use_compass=int(on[0]), use_accel=int(on[1]), use_global_vision=int(on[2]),
                     use_local_vision=int(on[3]))
        elif c == 7:
            i = int(rng.integers(0, self.sim.obst.shape[1]))
            ox, oy = self.sim.obst[k, i]
            f = dict(number=i, x_mm=int(round(ox * 1000)), y_mm=int(round(oy * 1000)))
        else:
            f = {}
        self.counts["commands"] += 1
        return rr.command_frame(c, **f)

    def traffic(self, t: int) -> None:
        """Between ticks: commands, garbage bursts, cut frames, resets."""
        rng = self.rng
        for k in range(self.B):
            if t >= self.next_reset[k]:
                self.reset(k)
                self.next_reset[k] = t + int(rng.integers(100_000, 300_000))
            if t < self.next_cmd[k]:
                continue
            self.next_cmd[k] = t + int(rng.integers(500, 6000))
            prefix = b""
            u = rng.random()
            if u < 0.3:  # a burst of line noise (even length: frames stay tick-aligned)
                prefix = bytes(rng.integers(0, 256, 2 * int(rng.integers(1, 40)), dtype=np.uint8))
                self.counts["garbage_bursts"] += 1
            elif u < 0.45:  # a sender reset mid-command: the frame stops short
                cut = self._random_command(k)[: 2 * int(rng.integers(1, FRAME_BYTES // 2))]
                self.counts["commands"] -= 1
                prefix = cut
                self.counts["truncated_frames"] += 1
            self._queue(k, prefix + IDLE + self._random_command(k))

    def reset(self, k: int) -> None:
        """fw_init mid-command at the true pose plus a start error drawn from the initial P.
        What was still queued for the robot is lost with it (the UART restarts empty)."""
        fw, sim = self.fw, self.sim
        sd = np.sqrt([self.init_var[0], self.init_var[0], self.init_var[1]])
        e = self.rng.standard_normal(3) * sd
        x = float(np.clip(sim.x[k] + e[0], 0.0, sim.fx))
        y = float(np.clip(sim.y[k] + e[1], 0.0, sim.fy))
        t0 = fw.lib.angle_normalize(int(round((sim.th[k] + e[2]) * 2 ** self.qa)))
        pose = fw.ffi.new("pose_t *", {"x_m": int(round(x * 2 ** self.qp)),
                                        "y_m": int(round(y * 2 ** self.qp)), "theta": t0})
        fw.lib.fw_init(sim.fw_state + k, pose, int(self.init_var[0] * 2 ** self.qc),
                       int(self.init_var[1] * 2 ** self.qc))
        sim.head[k] = sim.tail[k]  # the queue is lost (global-vision truths in flight go stale, unused)
        self.frames[k].clear()
        self.accepted_base[k] = 0
        self.last_event[k] = sim.tick
        self.counts["resets"] += 1

    def _after_sense(self, tail: np.ndarray) -> None:
        """Track the global-vision frames the world queued, then corrupt sensor words."""
        sim, rng, inp = self.sim, self.rng, self.sim.inp
        for k in np.flatnonzero(sim.tail != tail):
            assert sim.tail[k] - tail[k] == FRAME_BYTES
            self.frames[k].append((int(sim.tail[k]), True))
        B = self.B
        # out-of-range words (each rejected and counted by the firmware)
        m = rng.random(B) < 2e-3
        if m.any():
            inp["compass_new"][m] = 1
            inp["compass_decideg"][m] = rng.integers(3600, 65536, int(m.sum()))
            self.counts["compass_garbage"] += int(m.sum())
        m = rng.random(B) < 2e-3
        if m.any():
            inp["lv_new"][m] = 1
            inp["lv_x_mm"][m] = rng.choice([-32768, -1, 2201, 32767], int(m.sum()))
            inp["lv_theta_decideg"][m] = rng.integers(0, 65536, int(m.sum()))
            self.counts["lv_garbage"] += int(m.sum())
        m = rng.random(B) < 2e-3
        if m.any():
            inp["accel_new"][m] = 1
            inp["accel"][m, 1] = rng.choice([-32768, -2049, 2049, 32767], int(m.sum()))
            self.counts["accel_garbage"] += int(m.sum())
        m = rng.random(B) < 1e-4
        if m.any():  # one reading of garbage; the next tick reads the true counter again
            inp["enc_l"][m] = rng.integers(0, 65536, int(m.sum()))
            self.last_event[m] = sim.tick
            self.counts["encoder_glitches"] += int(m.sum())

    # --- checks -----------------------------------------------------------------------------
    def _violation(self, what: str, t: int, k: int, detail: str = "") -> None:
        self.violations[what] = self.violations.get(what, 0) + 1
        if len(self.listed) < MAX_LISTED:
            self.listed.append(f"tick {t} world {k}: {what} {detail}")

    def check(self, t: int) -> None:
        st = self.state
        e = st["ekf"]
        p = e["p"]
        diag = np.stack([p["xx"], p["yy"], p["tt"]], axis=1)
        off = np.stack([p["xy"], p["xt"], p["yt"]], axis=1)
        x = e["x"]
        bad = {
            "P diagonal outside [0, P_MAX]": ((diag < 0) | (diag > self.pmax)).any(axis=1),
            "P off-diagonal outside [-P_MAX, P_MAX]": (np.abs(off) > self.pmax).any(axis=1),
            "heading outside [0, 2 pi)": (x["theta"] < 0) | (x["theta"] >= self.turn),
            "position outside POSE_X/POSE_Y": ((x["x_m"] < self.pose_x[0]) | (x["x_m"] > self.pose_x[1]) |
                                               (x["y_m"] < self.pose_y[0]) | (x["y_m"] > self.pose_y[1])),
        }
        for what, m in bad.items():
            for k in np.flatnonzero(m):
                self._violation(what, t, int(k))
        # radio: frames whose last byte was fed this tick
        acc = st["radio"]["count"][:, 0].astype(np.int64)
        fed = self.sim.head
        for k in range(self.B):
            done = 0
            fr = self.frames[k]
            while fr and fr[0][0] <= fed[k]:
                end, protected = fr.popleft()
                done += protected
                self.counts["frames_checked"] += 1
            got = int(acc[k] - self.accepted_base[k])
            self.accepted_base[k] = acc[k]
            if got < done:
                self.counts["lost_commands"] += done - got
                self._violation("lost command", t, k, f"(accepted {got} of {done} frames)")
            elif got > done:
                self.counts["phantom_commands"] += got - done
                self._violation("phantom command", t, k, f"(accepted {got}, {done} frames ended)")

    def nees(self) -> tuple[np.ndarray, np.ndarray]:
        """NEES of every world now and the smallest eigenvalue of each P (both float64)."""
        e = self.state["ekf"]
        x, p = e["x"], e["p"]
        s = self.sim
        ex = x["x_m"] / 2.0 ** self.qp - s.x
        ey = x["y_m"] / 2.0 ** self.qp - s.y
        et = (x["theta"] / 2.0 ** self.qa - s.th + math.pi) % (2 * math.pi) - math.pi
        err = np.stack([ex, ey, et], axis=1)
        c = 2.0 ** self.qc
        P = np.empty((self.B, 3, 3))
        P[:, 0, 0], P[:, 1, 1], P[:, 2, 2] = p["xx"] / c, p["yy"] / c, p["tt"] / c
        P[:, 0, 1] = P[:, 1, 0] = p["xy"] / c
        P[:, 0, 2] = P[:, 2, 0] = p["xt"] / c
        P[:, 1, 2] = P[:, 2, 1] = p["yt"] / c
        eig = np.linalg.eigvalsh(P)[:, 0]
        sol = np.linalg.solve(P, err[:, :, None])[:, :, 0]
        return np.einsum("bi,bi->b", err, sol), eig * c  # eigenvalue in LSB of Q_COV


def analyse(nees: np.ndarray, mask: np.ndarray | None = None) -> dict[str, Any]:
    """Sliding-window chi-square test of the NEES samples (S, B), pooled over the worlds;
    with a mask, only the masked samples count (a window needs WINDOW of them)."""
    from scipy import stats

    S, B = nees.shape
    m = np.ones_like(nees, dtype=bool) if mask is None else mask.astype(bool)
    ker = np.ones(WINDOW)
    cnt = np.convolve(m.sum(axis=1), ker, mode="valid") if S >= WINDOW else np.zeros(0)
    tot = np.convolve(np.where(m, nees, 0).sum(axis=1), ker, mode="valid") if S >= WINDOW else np.zeros(0)
    ok = cnt >= WINDOW
    cnt, tot = cnt[ok], tot[ok]
    mean = tot / np.maximum(cnt, 1)
    lo = stats.chi2.ppf((1 - CONFIDENCE) / 2, 3 * cnt) / np.maximum(cnt, 1)
    hi = stats.chi2.ppf(1 - (1 - CONFIDENCE) / 2, 3 * cnt) / np.maximum(cnt, 1)
    inside = (mean >= lo) & (mean <= hi)
    v = nees[m]
    ac = []
    for b in range(B):  # lag-1 autocorrelation over consecutive masked samples
        pair = m[:-1, b] & m[1:, b]
        if pair.sum() > 2:
            ac.append(float(np.corrcoef(nees[:-1, b][pair], nees[1:, b][pair])[0, 1]))
    full = 3 * WINDOW * B
    return {"samples": int(v.size), "sample_ticks": SAMPLE_TICKS, "window_samples": WINDOW,
            "confidence": CONFIDENCE, "dof_full_window": full,
            "bound_lo_full_window": float(stats.chi2.ppf((1 - CONFIDENCE) / 2, full) / (WINDOW * B)),
            "bound_hi_full_window": float(stats.chi2.ppf(1 - (1 - CONFIDENCE) / 2, full) / (WINDOW * B)),
            "windows": int(mean.size), "windows_inside": int(inside.sum()),
            "fraction_inside": float(inside.mean()) if mean.size else None,
            "windows_above": int((mean > hi).sum()), "windows_below": int((mean < lo).sum()),
            "mean_nees": float(v.mean()) if v.size else None,
            "median_nees": float(np.median(v)) if v.size else None,
            "fraction_single_below_chi2_95": float((v <= stats.chi2.ppf(CONFIDENCE, 3)).mean()) if v.size else None,
            "lag1_autocorrelation": ac, "window_means": mean, "window_lo": lo, "window_hi": hi,
            "window_index": np.flatnonzero(ok)}


def plot(runs: dict[str, dict[str, Any]], nees: np.ndarray, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy import stats

    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [2.2, 1]})
    for (name, a), col in zip(runs.items(), ("C0", "C2")):
        if not a.get("windows"):
            continue
        t = (a["window_index"] + a["window_samples"]) * a["sample_ticks"] / 1000.0
        ax[0].plot(t, a["window_means"], lw=0.6, color=col,
                   label=f"{name}: {a['fraction_inside']:.1%} of windows inside")
    a = runs["all samples"]
    ax[0].axhline(a["bound_lo_full_window"], color="C3", ls="--", lw=1,
                  label=f"{a['confidence']:.0%} chi-square bounds ({a['window_samples']} samples x {nees.shape[1]} worlds)")
    ax[0].axhline(a["bound_hi_full_window"], color="C3", ls="--", lw=1)
    ax[0].axhline(3, color="k", lw=0.5)
    ax[0].set_yscale("log")
    ax[0].set_xlabel("time, s")
    ax[0].set_ylabel("window mean of the NEES (3 states)")
    ax[0].set_title("soak: filter consistency over sliding windows")
    ax[0].legend(loc="upper right", fontsize=8)
    # histogram of log10(NEES) against the chi-square(3) density of log10 of a chi-square(3) variable
    u = np.log10(np.clip(nees.ravel(), 1e-6, None))
    ax[1].hist(u, bins=np.linspace(-4, max(3.0, u.max() + 0.1), 90), density=True, alpha=0.6,
               label="log10 NEES, all samples")
    us = np.linspace(-4, 3, 400)
    ax[1].plot(us, stats.chi2.pdf(10 ** us, 3) * 10 ** us * math.log(10), "k", lw=1,
               label="chi-square(3)")
    ax[1].set_xlabel("log10 NEES")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run(ticks: int, worlds: int, seed: int, variant: str = "san",
        progress: bool = True) -> dict[str, Any]:
    from iqp.binding import load
    from reference.params import params

    fw = load(variant=variant)
    soak = Soak(fw, params(), worlds, seed, variant)
    nees_rows: list[np.ndarray] = []
    quiet_rows: list[np.ndarray] = []
    min_eig = math.inf
    t0 = time.monotonic()
    step = max(ticks // 20, 1)
    for t in range(ticks):
        soak.traffic(t)
        refused, _ = soak.sim.step(trace=False)
        soak.counts["collision_ticks"] += int(refused.sum())
        soak.last_event[refused] = t
        soak.check(t)
        if (t + 1) % SAMPLE_TICKS == 0:
            n, eig = soak.nees()
            nees_rows.append(n)
            quiet_rows.append(t - soak.last_event > QUIET_TICKS)
            min_eig = min(min_eig, float(eig.min()))
        if progress and (t + 1) % step == 0:
            el = time.monotonic() - t0
            print(f"soak: {t + 1:>9}/{ticks} ticks x {worlds} worlds, {el:7.0f} s, "
                  f"ETA {el / (t + 1) * (ticks - t - 1):6.0f} s, violations {sum(soak.violations.values())}",
                  flush=True)
    wall = time.monotonic() - t0
    nees = np.array(nees_rows) if nees_rows else np.zeros((0, worlds))
    fw_counts = soak.state["counts"]["count"].sum(axis=0).tolist()
    radio = soak.state["radio"]["count"].sum(axis=0).tolist()
    ekf_stats = {k: int(soak.state["ekf"]["stats"][k].sum()) for k in soak.state["ekf"]["stats"].dtype.names}
    return {"ticks": ticks, "worlds": worlds, "seed": seed, "variant": variant,
            "wall_seconds": round(wall, 1), "us_per_tick": round(wall / max(ticks, 1) * 1e6, 1),
            "violations": soak.violations, "violations_listed": soak.listed,
            "clean": not soak.violations, "events": soak.counts,
            "min_P_eigenvalue_lsb": min_eig,
            "fw_counts_since_last_reset": fw_counts, "radio_counts_since_last_reset": radio,
            "ekf_stats_since_last_reset": ekf_stats, "nees": nees,
            "quiet": np.array(quiet_rows) if quiet_rows else np.zeros((0, worlds), dtype=bool)}


def write_report(r: dict[str, Any], out: Path, img: Path | None) -> dict[str, Any]:
    nees, quiet = r.pop("nees"), r.pop("quiet")
    runs = {"all samples": analyse(nees), "quiet samples": analyse(nees, quiet)} if nees.shape[0] else {}
    if img is not None and runs and runs["all samples"].get("windows"):
        plot(runs, nees, img / "soak_nees.png")
    drop = ("window_means", "window_lo", "window_hi", "window_index")
    summary = dict(r)
    summary["nees"] = {name: {k: v for k, v in a.items() if k not in drop} for name, a in runs.items()}
    out.mkdir(parents=True, exist_ok=True)
    (out / "soak.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    f3 = lambda v: "-" if v is None else f"{v:.3f}"  # noqa: E731
    lines = ["# Soak run", "", "| quantity | value |", "|---|---|",
             f"| ticks x worlds | {r['ticks']} x {r['worlds']} (seed {r['seed']}) |",
             f"| build | {r['variant']} (ASan + UBSan trapping, IQP_CHECKED) |" if r["variant"] == "san"
             else f"| build | {r['variant']} |",
             f"| wall time | {r['wall_seconds']} s ({r['us_per_tick']} us per tick of all worlds) |",
             f"| invariant violations | {sum(r['violations'].values())} |"]
    lines += [f"| {k.replace('_', ' ')} | {v} |" for k, v in r["events"].items()]
    lines.append(f"| smallest eigenvalue of P | {r['min_P_eigenvalue_lsb']:.1f} LSB of Q_COV |")
    if runs:
        a0 = runs["all samples"]
        lines += ["", f"NEES every {SAMPLE_TICKS} ticks; sliding windows of {WINDOW} samples pooled over the "
                  f"{r['worlds']} worlds, two-sided {CONFIDENCE:.0%} chi-square bounds on the window mean "
                  f"([{a0['bound_lo_full_window']:.3f}, {a0['bound_hi_full_window']:.3f}] for a full window of "
                  f"{a0['dof_full_window']} degrees of freedom).  Quiet: no refused step, encoder glitch or "
                  f"reset in the {QUIET_TICKS} ticks before the sample.", "",
                  "| samples | n | windows | inside | above | below | fraction inside | mean NEES | median | single <= chi2(3) 95 % | lag-1 autocorrelation |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for name, a in runs.items():
            lines.append(f"| {name} | {a['samples']} | {a['windows']} | {a['windows_inside']} | {a['windows_above']} | "
                         f"{a['windows_below']} | {f3(a['fraction_inside'])} | {f3(a['mean_nees'])} | "
                         f"{f3(a['median_nees'])} | {f3(a['fraction_single_below_chi2_95'])} | "
                         f"{', '.join(f'{c:.2f}' for c in a['lag1_autocorrelation'])} |")
    if r["violations_listed"]:
        lines += ["", "First violations:", ""] + [f"* {v}" for v in r["violations_listed"]]
    (out / "soak.md").write_text("\n".join(lines) + "\n")
    return summary


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ticks", type=int, default=1_000_000)
    ap.add_argument("--worlds", type=int, default=4)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--variant", choices=("san", "checked", "host"), default="san")
    ap.add_argument("--out", type=Path, default=TOP / "reports" / "robust")
    ap.add_argument("--img", type=Path, default=None)
    ap.add_argument("--raw", type=Path, default=None, help=argparse.SUPPRESS)  # the run itself
    ns = ap.parse_args(argv)
    if ns.raw is not None:
        # The run (under libasan for the san variant): raw results only; the analysis needs
        # scipy and matplotlib, which are not loaded under the sanitizer.
        r = run(ns.ticks, ns.worlds, ns.seed, ns.variant)
        np.save(ns.raw.with_suffix(".npy"), r.pop("nees"))
        np.save(ns.raw.with_suffix(".quiet.npy"), r.pop("quiet"))
        ns.raw.write_text(json.dumps(r, default=float))
        return 0
    ns.out.mkdir(parents=True, exist_ok=True)
    raw = ns.out / "soak_raw.json"
    raw.unlink(missing_ok=True)
    cmd = [sys.executable, "-m", "robust.soak", "--ticks", str(ns.ticks), "--worlds", str(ns.worlds),
           "--seed", str(ns.seed), "--variant", ns.variant, "--raw", str(raw)]
    env = asan_env() if ns.variant == "san" else dict(os.environ)
    p = subprocess.run(cmd, env=env, cwd=TOP)
    if p.returncode != 0 or not raw.exists():
        print(f"soak: the run aborted (exit {p.returncode}): a trap, a sanitizer report or an error above")
        return 1
    r = json.loads(raw.read_text())
    r["nees"] = np.load(raw.with_suffix(".npy"))
    r["quiet"] = np.load(raw.with_suffix(".quiet.npy"))
    s = write_report(r, ns.out, ns.img)
    print((ns.out / "soak.md").read_text())
    return 0 if s["clean"] else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
