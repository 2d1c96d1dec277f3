"""Shared fixtures: the repository's data, and the built `herd` command line (HERD_BIN, set by CTest)."""
import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "data" / "scenarios"
HERD_BIN = os.environ.get("HERD_BIN", str(ROOT / "build" / "apps" / "herd"))


def cli(*args, check=True):
    """Runs `herd ARGS...`; returns its stdout (bytes)."""
    p = subprocess.run([HERD_BIN, *map(str, args)], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if check and p.returncode not in (0, 1):
        raise AssertionError(f"herd {args} exited {p.returncode}: {p.stderr.decode()}")
    return p.stdout


def cli_json(*args):
    return json.loads(cli(*args))


@pytest.fixture
def scenario_path():
    return lambda name: str(SCENARIOS / f"{name}.json")
