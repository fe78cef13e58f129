"""The no-FPU target build (make target-check): no floating point, RAM within 8 KiB."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

TOP = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def report(fw):
    r = subprocess.run(["make", "-s", "-C", str(TOP), "target-check"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    print(r.stdout)
    return json.loads((TOP / "reports" / "target" / f"{fw.cfg['name']}.json").read_text())


def test_no_floating_point_in_the_image(report):
    assert report["float_symbols"] == []


def test_ram_within_budget(report):
    assert report["ram_used"] <= report["ram_budget"] == 8192
    assert report["stack_worst_case"] > 0


def test_every_module_reported(report):
    for m in ("ekf", "odometry", "vfh", "radio", "control", "iqmath", "latency", "drive"):
        assert m in report["modules"]
        assert report["modules"][m]["text"] > 0


def test_float_check_detects_soft_float(tmp_path):
    """Negative test: an image that uses double arithmetic is rejected."""
    c = tmp_path / "f.c"
    c.write_text("double g(double a, double b) { return a * b + 1.0; }\n"
                 "int main(void) { volatile double x = 2.0; return (int)g(x, x); }\n")
    obj = tmp_path / "obj"
    obj.mkdir()
    elf = tmp_path / "f.elf"
    subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m0", "-mthumb", "-O1", "-fcallgraph-info=su",
                    "-c", str(c), "-o", str(obj / "f.o")], check=True, cwd=obj)
    subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m0", "-mthumb", "--specs=nosys.specs",
                    str(obj / "f.o"), "-o", str(elf)], check=True)
    r = subprocess.run([sys.executable, str(TOP / "tools" / "target_report.py"), str(elf), str(obj)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "__aeabi_d" in r.stdout
