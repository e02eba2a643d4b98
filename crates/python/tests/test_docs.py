"""Every Python code block of README.md and docs/python.md runs (in a scratch directory, with
matplotlib's Agg backend), and the shell commands of docs/python.md that run a Python example do
too."""

import os
import re
import subprocess
import sys

import pytest

from softplan import study

from conftest import ROOT, missing

BLOCK = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


def blocks(name, lang):
    text = (ROOT / name).read_text()
    return [body for info, body in BLOCK.findall(text) if info == lang]


PY_BLOCKS = [(name, i, b) for name in ("README.md", "docs/python.md") for i, b in enumerate(blocks(name, "python"))]


def test_docs_have_python_blocks():
    assert len([b for b in PY_BLOCKS if b[0] == "README.md"]) == 1
    assert len([b for b in PY_BLOCKS if b[0] == "docs/python.md"]) >= 4


@pytest.mark.parametrize("name,index,code", PY_BLOCKS, ids=[f"{n}#{i}" for n, i, _ in PY_BLOCKS])
def test_python_block_runs(name, index, code, tmp_path):
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert out.returncode == 0, f"{name} block {index}:\n{code}\n{out.stderr}"


def example_commands():
    cmds = []
    for body in blocks("docs/python.md", "sh"):
        for line in body.splitlines():
            line = line.split(" #")[0].strip()
            if line.startswith("python examples/") and "--address" not in line:
                cmds.append(line.split()[1:])
    return cmds


def test_documented_example_commands_run(tmp_path):
    cmds = example_commands()
    assert len(cmds) == 2
    for args in cmds:
        if "--serial" not in args and not study.ray_available():
            missing("Ray is not installed (pip install ray)")
        out = subprocess.run([sys.executable, *args, "--out", str(tmp_path / "mc")], cwd=ROOT, capture_output=True, text=True)
        assert out.returncode == 0, f"{' '.join(args)}:\n{out.stderr}"
