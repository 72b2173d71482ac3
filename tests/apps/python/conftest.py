"""Shared fixtures of the Python module's tests (docs/python.md, docs/testing.md).

Run with Debian's interpreter against a build tree:
    PYTHONPATH=build/python /usr/bin/python3 -m pytest tests/apps/python
M2R_BINARY_DIR names the build tree (default: the `build` folder of this repository); the CLI is
M2R_BINARY_DIR/bin/m2r and the package M2R_BINARY_DIR/python.
"""
import json
import os
import pathlib
import subprocess
import sys

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[3]
BINARY_DIR = pathlib.Path(os.environ.get("M2R_BINARY_DIR", SOURCE_DIR / "build")).resolve()
PYTHON_DIR = BINARY_DIR / "python"
if str(PYTHON_DIR) not in sys.path:
    sys.path.insert(0, str(PYTHON_DIR))

import m2r  # noqa: E402


def examples(*parts):
    return str(SOURCE_DIR.joinpath("examples", *parts))


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR


@pytest.fixture(scope="session")
def m2r_cli():
    exe = BINARY_DIR / "bin" / "m2r"
    if not exe.exists():
        pytest.fail(f"{exe} is missing: build the m2r target (the CLI is the oracle of these tests)")

    def run(*args, check=True):
        r = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, timeout=120)
        if check and r.returncode != 0:
            pytest.fail(f"m2r {' '.join(map(str, args))} exited {r.returncode}: {r.stderr}")
        return r

    return run


@pytest.fixture(scope="session")
def cli_json(m2r_cli):
    def run(*args):
        r = m2r_cli(*args)
        return json.loads(r.stdout)

    return run


@pytest.fixture
def python_env():
    """The environment of a child interpreter that imports the same m2r."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(PYTHON_DIR) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env
