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


# Report keys that hold 1-based node ids: plain lists of int, not arrays.
NODE_IDS = frozenset({"actuators", "sensors", "compromised", "blocking_set", "cut", "v1", "v2"})


def stray_lists(value, key=""):
    """Keys whose numeric lists were not converted to numpy (node ids excepted)."""
    found = []
    if isinstance(value, dict):
        for k, v in value.items():
            found += stray_lists(v, k)
    elif isinstance(value, list):
        numeric = value and all(
            isinstance(v, (int, float)) or (isinstance(v, list) and all(isinstance(x, (int, float)) for x in v))
            for v in value
        )
        if numeric and key not in NODE_IDS:
            found.append(key)
        for v in value:
            found += stray_lists(v, key)
    return found


def run_cli(cli: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([cli, *args], capture_output=True, text=True, cwd=ROOT)


def cli_json(cli: str, *args: str) -> dict:
    done = run_cli(cli, *args, "--json")
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)
