"""Shared fixtures of the Python module's tests: the repository, the `rewardc` command built
with the module (ctest passes both), and running it."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("REWARDC_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
REWARDC = os.environ.get("REWARDC_BINARY", str(SOURCE_DIR / "build" / "driver" / "rewardc"))
EXAMPLES = SOURCE_DIR / "examples"


def run_cli(*args, check=True):
    """Runs `rewardc ARGS`; the completed process (text)."""
    result = subprocess.run([REWARDC, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"rewardc {' '.join(map(str, args))} exited "
                             f"{result.returncode}: {result.stderr}")
    return result


@pytest.fixture
def examples():
    return EXAMPLES
