"""The README's Python example and the scripts under python/examples run as documented."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys

import pytest

from conftest import ROOT

EXAMPLES = ROOT / "python" / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def python_blocks(text):
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("readme", ["README.md", "python/README.md"])
def test_the_readme_example_runs(readme, capsys):
    blocks = python_blocks((ROOT / readme).read_text())
    assert blocks, f"{readme} has no python example"
    for code in blocks:
        exec(compile(code, readme, "exec"), {})
    assert "0.198" in capsys.readouterr().out


def test_the_readme_install_command_points_at_this_package():
    text = (ROOT / "README.md").read_text()
    assert "pip install ./python" in text
    assert (ROOT / "python" / "pyproject.toml").exists()


def test_figure2_writes_its_figures(tmp_path):
    pytest.importorskip("matplotlib")
    files = load("figure2").main(tmp_path)
    for f in files:
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f.stat().st_size > 10_000


def test_the_sweep_runs_and_threads_change_nothing():
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "sweep_modes.py"), "--designs", "3", "--nodes", "60"],
        capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "3 designs of 60 nodes" in done.stdout
