"""Shared fixtures: the repository root and the `obsblock` command-line program, whose
`--json` output the package must reproduce."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli() -> str:
    """The obsblock binary: $OBSBLOCK_BIN, else target/release/obsblock, built if missing."""
    path = os.environ.get("OBSBLOCK_BIN")
    if path:
        return path
    binary = ROOT / "target" / "release" / "obsblock"
    if not binary.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "obsblock", "--bin", "obsblock"],
                       cwd=ROOT, check=True)
    return str(binary)


def run_cli(cli: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([cli, *args], capture_output=True, text=True, cwd=ROOT)


def cli_json(cli: str, *args: str) -> dict:
    done = run_cli(cli, *args, "--json")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)
