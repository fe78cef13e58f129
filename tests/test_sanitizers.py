"""The firmware under AddressSanitizer and UndefinedBehaviorSanitizer (trapping, no
recovery) plus IQP_CHECKED (every wrapping IQ narrowing aborts), in closed loop with hostile
inputs (fuzz/san_run.py)."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[1]


def san_env() -> dict[str, str]:
    lib = subprocess.run(["gcc", "-print-file-name=libasan.so"], capture_output=True, text=True,
                         check=True).stdout.strip()
    env = dict(os.environ, LD_PRELOAD=lib, ASAN_OPTIONS="detect_leaks=0:abort_on_error=1",
               UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1")
    env["PYTHONPATH"] = f"{TOP}:{TOP / 'tools'}"
    return env


@pytest.mark.sanitizer
def test_closed_loop_under_sanitizers():
    subprocess.run(["make", "-s", "-C", str(TOP), "binding", "VARIANT=san"], check=True)
    r = subprocess.run([sys.executable, "-m", "fuzz.san_run", "--ticks", "3000", "--worlds", "3"],
                       cwd=TOP, env=san_env(), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-4000:]
    assert "clean" in r.stdout


@pytest.mark.sanitizer
def test_sanitizer_build_traps_on_a_wrapping_multiply():
    """Negative test: the checked build aborts on an IQ product that does not fit."""
    code = ("from iqp.binding import load\nfw = load(variant='san')\n"
            "print(fw.lib.iq_mpy(1 << 30, 1 << 30, 24))\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=TOP, env=san_env(), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode != 0 and "iqp_trap" in r.stderr
