"""Replaying a saved failure (fuzz/failures/<id>/trajectory.json): the firmware's raw inputs,
tick by tick, fed open loop to a fresh firmware instance in one fw_batch_run call (K ticks),
then the whole run checked against the reference exactly as in the campaign (fuzz/diff.py,
every world through the byte-by-byte reference receiver)."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from fuzz.diff import Checker, Result, check, prepare, stages
from fuzz.sim import Record
from iqp.binding import Firmware, load
from reference.params import params


def replay_record(doc: dict[str, Any], fw: Firmware) -> Record:
    T = int(doc["ticks"])
    inputs = np.zeros(T, dtype=fw.dtype("fw_inputs_t"))
    for k, row in enumerate(doc["inputs"]):
        for n, v in row.items():
            inputs[k][n] = v
    st = doc["start"]
    fw_state = fw.ffi.new("fw_t[1]")
    pose = fw.ffi.new("pose_t *", {"x_m": st["x_m"], "y_m": st["y_m"], "theta": st["theta"]})
    fw.lib.fw_init(fw_state, pose, st["xx"], st["tt"])
    # the start covariance of fw_init is diagonal (var_pos, var_pos, var_theta)
    outputs = np.zeros(T, dtype=fw.dtype("fw_outputs_t"))
    traces = np.zeros(T, dtype=fw.dtype("fw_trace_t"))
    ptr = lambda t, a: fw.ffi.cast(t + " *", fw.ffi.from_buffer(a))  # noqa: E731
    fw.lib.fw_batch_run(fw_state, ptr("fw_inputs_t", inputs), ptr("fw_outputs_t", outputs),
                        ptr("fw_trace_t", traces), 1, T)
    start = {k: np.array([v], dtype=np.int64) for k, v in st.items()}
    tp = np.array(doc.get("true_pose", np.zeros((T, 3))), dtype=float).reshape(T, 1, 3)
    return Record(tp, inputs.reshape(T, 1), outputs.reshape(T, 1), traces.reshape(T, 1),
                  np.zeros((T, 1), dtype=bool), np.full((T, 1, 3), np.nan), start)


def replay_check(path: Path, fw: Firmware | None = None) -> Result:
    doc = json.loads(Path(path).read_text())
    fw = fw or load([])
    p = params((), quantized=True)
    return check(replay_record(doc, fw), fw, p)


def error_series(rec: Record, w: int, t_end: int, fw: Firmware, top: int = 6) -> dict[str, np.ndarray]:
    """Per tick, the error of the quantities with the largest errors, for world w (LSB)."""
    p = params((), quantized=True)
    C = Checker(fw, p)
    C.keep = {}
    prep = prepare(Checker(fw, p), rec, fw, p)
    B = rec.traces.shape[1]
    idx = np.arange(t_end) * B + w
    stages(C, rec, prep, idx, fw, p)
    out = {}
    for name, parts in C.keep.items():
        if parts and parts[0].shape[0] == len(idx):
            out[name] = np.max(np.stack([a.reshape(len(idx), -1).max(axis=1) for a in parts]), axis=0)
    worst = sorted(out, key=lambda k: -float(np.max(out[k])))[:top]
    return {k: out[k] for k in worst}
