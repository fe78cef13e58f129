"""Fast structural tests of the benchmark tooling (bench/); the measurements themselves are
made by `make bench`, never in a timed test."""
from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))

import bench  # noqa: E402
import m0_count  # noqa: E402


def test_app_a_costs_are_the_thesis_figures():
    # 10,000 calls: sin 4.8 ms, division 6.4 ms, addition 0.4 ms at 150 MHz
    assert bench.COSTS["iq_sin_q"][0] == 4.8e-3 / 1e4 * 150e6
    assert bench.COSTS["iq_div"][0] == 6.4e-3 / 1e4 * 150e6
    assert abs(bench.APP_A["add"] - 0.4e-3 / 1e4 * 150e6) < 1e-9


def test_model_charges_calls_and_the_instructions_outside_them():
    w = {"insns": 1000, "calls": {"iq_div": 2, "__muldi3": 3},
         "inside": {"iq_div": 600, "__muldi3": 120}}
    m = bench.f2812_model(w, empty_insns=10)
    # 2 divisions at 96, 3 products at 6, and 1000 - 720 - 10 other instructions at 1
    assert m["cycles"] == 2 * 96 + 3 * 6 + 270
    assert m["other_insns"] == 270


def test_model_reports_calls_it_has_no_cost_for():
    w = {"insns": 50, "calls": {"__aeabi_fadd": 1}, "inside": {"__aeabi_fadd": 40}}
    assert bench.f2812_model(w, 0)["unmodelled_calls"] == ["__aeabi_fadd"]


def test_m0_cycle_table():
    assert m0_count.insn_cycles("ldr", "r0, [r1]") == 2
    assert m0_count.insn_cycles("push", "{r4, r5, r6, lr}") == 5
    assert m0_count.insn_cycles("pop", "{r4, pc}") == 5  # 3 + N with N = 2
    assert m0_count.insn_cycles("bl", "#0x100") == 4
    assert m0_count.insn_cycles("adds", "r0, r0, r1") == 1
    assert m0_count.is_cond_branch("bne") and not m0_count.is_cond_branch("bl")
