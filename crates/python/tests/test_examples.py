"""Every file in examples/python runs to its outcome."""

import os
import subprocess
import sys

from softplan import study

from conftest import missing


def run(root, *args):
    out = subprocess.run([sys.executable, *args], cwd=root, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_every_example_is_tested(root):
    names = sorted(p for p in os.listdir(root / "examples" / "python") if p.endswith(".py"))
    assert names == ["line.py", "monte_carlo.py"]


def test_line_example(root, tmp_path):
    out = run(root, "examples/python/line.py", "--out", str(tmp_path))
    assert "Plan(outcome='reached'" in out and "checker, 200 Hz: feasible" in out
    for f in ("line_xy.png", "line_error.png"):
        assert os.path.getsize(tmp_path / f) > 5000


def test_monte_carlo_example_on_local_ray(root, tmp_path):
    if not study.ray_available():
        missing("Ray is not installed (pip install ray)")
    out = run(root, "examples/python/monte_carlo.py", "--seeds", "4", "--num-cpus", "2", "--out", str(tmp_path))
    assert "default    4 draws" in out and "paper-pid  4 draws" in out
    assert len(study.read_table(str(tmp_path / "study.csv"))) == 8
    assert os.path.getsize(tmp_path / "study.png") > 5000


def test_monte_carlo_example_serial(root, tmp_path):
    out = run(root, "examples/python/monte_carlo.py", "--seeds", "1", "--serial", "--out", str(tmp_path))
    assert len(study.read_table(str(tmp_path / "study.csv"))) == 2 and "figure:" in out
