"""Robustness (docs/robustness.md): the radio fuzzer's short derandomised run, its seeded-bug
twins, the regression replay, the seed corpus, a rejected packet at firmware level, and a
short soak.  Long runs are `make fuzz-radio` and `make soak`."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reference import radio as rr
from robust import fuzz_radio

TOP = Path(__file__).resolve().parents[1]
# About 15 s on one core: enough for the fuzzer to pass every seed, mutate each many times and
# reach the firmware mode, short for make test.  -seed=1 and a fresh work corpus: the same
# executions every time.
SHORT_RUNS = 60_000


def _binaries() -> dict[str, Path]:
    out = subprocess.run(["make", "-s", "-C", str(TOP), "fuzz-radio-build"], check=True,
                         capture_output=True, text=True).stdout.strip().splitlines()[-1]
    d = Path(out).parent
    return {"ok": d / "fuzz_radio", "reject_writes": d / "fuzz_radio_reject_writes",
            "buf_overrun": d / "fuzz_radio_buf_overrun",
            "violation_missed": d / "fuzz_radio_violation_missed"}


@pytest.fixture(scope="module")
def binaries() -> dict[str, Path]:
    return _binaries()


def test_seed_corpus_is_current():
    r = subprocess.run([sys.executable, "-m", "robust.gen_corpus", str(fuzz_radio.CORPUS), "--check"],
                       capture_output=True, text=True, cwd=TOP)
    assert r.returncode == 0, r.stdout + r.stderr


def test_seed_corpus_has_every_command_and_reason():
    """Each command accepted and each reason produced by the reference receiver."""
    seen: set[str] = set()
    cmds: set[int] = set()
    for f in fuzz_radio.CORPUS.glob("*.data*"):
        data = f.read_bytes()
        assert data[0] & 1, f.name  # data mode
        outs = rr.receive(rr.manchester_encode(data[1:]))
        assert len(outs) == 1, f.name
        seen.add(outs[0].reason)
        if outs[0].reason == "ok":
            cmds.add(outs[0].fields["cmd"])
    assert cmds == set(rr.COMMANDS)
    assert seen >= set(rr.REASONS) - {"noise", "manchester"}


@pytest.mark.slow
def test_short_fuzz_run_is_clean(binaries, tmp_path):
    s = fuzz_radio.run(binaries["ok"], tmp_path / "work", runs=SHORT_RUNS, seed=1,
                       artifact_dir=tmp_path / "artifacts")
    assert s["returncode"] == 0 and not s["new_artifacts"], s["failures"]
    assert s["executions"] >= SHORT_RUNS


def test_regressions_and_corpus_replay(binaries):
    """Every committed seed and every saved crash/hang input runs clean on the real build."""
    files = [f for f in fuzz_radio.CORPUS.glob("*") if f.is_file()] + fuzz_radio.artifacts(fuzz_radio.REGRESSIONS)
    r = fuzz_radio.replay(binaries["ok"], files)
    assert r.returncode == 0, r.stderr[-3000:]


@pytest.mark.parametrize("mutant, message", [
    ("reject_writes", "the command is unchanged"),
    ("buf_overrun", "RADIO_RX_OK"),
    ("violation_missed", "a violation is MANCHESTER"),
])
def test_fuzzer_finds_seeded_bug(binaries, tmp_path, mutant, message):
    """Negative tests of the oracle: radio.c with one line changed (mk/robust.mk) must crash
    the fuzzer, on the named check, within the short budget."""
    s = fuzz_radio.run(binaries[mutant], tmp_path / "work", runs=SHORT_RUNS, seed=1,
                       artifact_dir=tmp_path / "artifacts")
    assert s["returncode"] != 0 and s["new_artifacts"], s
    assert any(message in f for f in s["failures"]), s["failures"]


# --- a rejected packet at firmware level -----------------------------------------------------

def _fw_pair(fw, rng):
    """Two identical firmware states in the middle of a run (a goto in progress)."""
    from fuzz.sim import Sim, SimConfig, default_sensors
    from reference.params import params

    p = params()
    s = default_sensors(p)
    sim = Sim(fw, p, SimConfig(slip_sigma=0.01, gv=s["gv"], lv=s["lv"], compass=s["compass"]),
              np.array([[0.6, 0.5, 0.3]]), seed=int(rng.integers(1 << 30)))
    sim.send(4, x_mm=1700, y_mm=1300, theta_decideg=900, avoid=1)
    sim.run(int(rng.integers(300, 900)), trace=False)
    return sim


REJECTED = [rr.encode_packet(10), rr.encode_packet(0, extra_bits=[40]),
            rr.encode_packet(1, left_mm_s=2001, right_mm_s=0),
            rr.encode_packet(4, x_mm=2201, y_mm=0, theta_decideg=0),
            rr.encode_packet(5, x_mm=0, y_mm=0, theta_decideg=3600),
            rr.encode_packet(7, number=16, x_mm=0, y_mm=0)]


@pytest.mark.parametrize("packet", REJECTED, ids=[rr.parse(p)[0] for p in REJECTED])
def test_rejected_packet_leaves_firmware_state_unchanged(fw, packet):
    """A tick that completes a rejected packet and the same tick without the packet's last
    bytes leave the same firmware state, but for the decoder (idle, as after radio_rx_init)
    and the radio counters (bytes + 2, the reason's counter + 1)."""
    rng = np.random.default_rng(len(packet) + packet[0])
    sim = _fw_pair(fw, rng)
    frame = rr.frame(packet)
    ffi, lib = fw.ffi, fw.lib
    a = ffi.new("fw_t *")
    in_c = ffi.new("fw_inputs_t *")
    out = ffi.new("fw_outputs_t *")
    a[0] = sim.fw_state[0]
    in_c[0] = sim.in_c[0]
    in_c.compass_new = in_c.lv_new = in_c.accel_new = 0
    in_c.radio_n, in_c.radio[0] = 1, 0x00  # a break first: the sim's decoder may be mid-frame
    lib.fw_tick(a, in_c, out)
    # feed all but the last two bytes, 2 per tick, then one tick each way
    for i in range(0, len(frame) - 2, 2):
        in_c.radio_n = 2
        in_c.radio[0], in_c.radio[1] = frame[i], frame[i + 1]
        lib.fw_tick(a, in_c, out)
    b = ffi.new("fw_t *")
    b[0] = a[0]
    in_c.radio_n = 2
    in_c.radio[0], in_c.radio[1] = frame[-2], frame[-1]
    lib.fw_tick(a, in_c, out)
    in_c.radio_n = 0
    lib.fw_tick(b, in_c, out)
    reason = rr.REASONS.index(rr.parse(packet)[0])
    assert a.radio.bytes == b.radio.bytes + 2
    for i in range(len(rr.REASONS)):
        assert a.radio.count[i] == b.radio.count[i] + (i == reason)
    idle = ffi.new("radio_rx_t *")
    lib.radio_rx_init(idle)
    assert bytes(ffi.buffer(ffi.addressof(a[0], "rx"))) == bytes(ffi.buffer(idle))
    # everything else byte for byte: blank out the decoder and the radio counters of both
    for s in (a, b):
        ffi.memmove(ffi.addressof(s[0], "rx"), idle, ffi.sizeof("radio_rx_t"))
        ffi.memmove(ffi.addressof(s[0], "radio"), bytes(ffi.sizeof("radio_stats_t")), ffi.sizeof("radio_stats_t"))
    assert bytes(ffi.buffer(a)) == bytes(ffi.buffer(b))


def test_rejected_packet_check_sees_an_accepted_one(fw):
    """Negative test of the comparison above: an accepted stop command does change the state."""
    rng = np.random.default_rng(3)
    sim = _fw_pair(fw, rng)
    frame = rr.command_frame(0)
    ffi, lib = fw.ffi, fw.lib
    a, b = ffi.new("fw_t *"), ffi.new("fw_t *")
    in_c, out = ffi.new("fw_inputs_t *"), ffi.new("fw_outputs_t *")
    a[0] = sim.fw_state[0]
    in_c[0] = sim.in_c[0]
    in_c.compass_new = in_c.lv_new = in_c.accel_new = 0
    in_c.radio_n, in_c.radio[0] = 1, 0x00  # a break first: the sim's decoder may be mid-frame
    lib.fw_tick(a, in_c, out)
    for i in range(0, len(frame) - 2, 2):
        in_c.radio_n = 2
        in_c.radio[0], in_c.radio[1] = frame[i], frame[i + 1]
        lib.fw_tick(a, in_c, out)
    b[0] = a[0]
    in_c.radio_n = 2
    in_c.radio[0], in_c.radio[1] = frame[-2], frame[-1]
    lib.fw_tick(a, in_c, out)
    in_c.radio_n = 0
    lib.fw_tick(b, in_c, out)
    assert a.bhv.mode != b.bhv.mode


# --- a short soak ---------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.sanitizer
def test_short_soak_is_clean(tmp_path):
    """20,000 ticks x 2 worlds of make soak's scenario in the trapping build: no trap, no
    invariant violation, no lost command (the NEES figures need the long run)."""
    r = subprocess.run([sys.executable, "-m", "robust.soak", "--ticks", "20000", "--worlds", "2",
                        "--seed", "3", "--out", str(tmp_path)], cwd=TOP, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    import json
    s = json.loads((tmp_path / "soak.json").read_text())
    assert s["clean"] and s["events"]["lost_commands"] == 0 and s["events"]["frames_checked"] > 500
    assert s["events"]["garbage_bursts"] > 0 and s["events"]["truncated_frames"] > 0
