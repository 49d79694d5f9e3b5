"""`pip install .` (pyproject.toml, setup.py) into a fresh virtual environment, with the README's
command, then the installed module imported from outside the source tree and trained.

The default run reuses this build's CMake tree (REWARDC_CMAKE_BUILD_DIR, ctest passes the
tree as REWARDC_BUILD_DIR), so that the module is not compiled a second time; the test named
from_scratch builds it as a user's `pip install .` does, in a copy of the source tree; it and the
plain virtual environment's refusal are ctest's `python: test_package slow` (label slow,
-DREWARDC_SLOW_TESTS=ON)."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

BUILD_DIR = os.environ.get("REWARDC_BUILD_DIR")
SLOW = os.environ.get("REWARDC_SLOW_TESTS") == "1"

# Run by the virtual environment's interpreter, from a directory outside the source tree.
CHECK_INSTALLED = r"""
import inspect, pathlib, sys
import rewardc

venv = pathlib.Path(sys.argv[1]).resolve()
spec = pathlib.Path(sys.argv[2]) / "examples" / "gridworld_latched.rwd"
where = pathlib.Path(rewardc.__file__).resolve().parent
assert sys.prefix != sys.base_prefix, "not running in the virtual environment"
assert where.is_relative_to(venv), f"imported {where}, not the copy in {venv}"
assert pathlib.Path(rewardc._rewardc.__file__).resolve().parent == where
for name in ("py.typed", "__init__.pyi", "_rewardc.pyi", "_training.pyi"):
    assert (where / name).is_file(), f"the install has no {name}"
assert str(inspect.signature(rewardc.check)) == "(spec, defines=None)"

agent = rewardc.Agent(spec, {"N": 3}, alpha=1, epsilon=0.3, seed=1)
env = rewardc.Environment("gridworld", spec, {"N": 3})
result = rewardc.train(env, agent, 4000)
assert result["steps"] == 4000 and result["episodes"] > 0, result
summary = agent.evaluate(env, 5)
assert summary["mean_environment_return"] > 0, summary
print("ok", where, result["episodes"], summary["mean_environment_return"])
"""


def plain_environment(**extra):
    """The environment of a user's shell: none of ctest's PYTHONPATH, which would import the
    build's copy instead of the installed one."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "REWARDC_CMAKE_BUILD_DIR", "PYTHONHOME")}
    env.update(extra)
    return env


def untracked(tree):
    """What `git status` would show as new in the tree (nothing ignored), or None outside git."""
    if not (tree / ".git").exists() or shutil.which("git") is None:
        return None
    result = subprocess.run(["git", "-C", str(tree), "status", "--porcelain",
                             "--untracked-files=all"], capture_output=True, text=True)
    if result.returncode != 0:
        return None
    return {line[3:] for line in result.stdout.splitlines() if line.startswith("??")}


def install_and_check(tmp_path, source, before_install=None, **extra):
    venv = tmp_path / "venv"
    # The README's command, the interpreter named as there (a python3 first on PATH may be
    # another one, without Debian's numpy).
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)],
                   check=True, env=plain_environment())
    if before_install is not None:
        before_install(venv)
    pip = subprocess.run(
        [str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index",
         "--no-cache-dir", "--disable-pip-version-check", "--verbose", "."],
        cwd=source, env=plain_environment(**extra), capture_output=True, text=True)
    assert pip.returncode == 0, f"pip install failed:\n{pip.stdout}\n{pip.stderr}"
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    run = subprocess.run([str(venv / "bin" / "python"), "-c", CHECK_INSTALLED, str(venv),
                          str(SOURCE_DIR)],
                         cwd=outside, env=plain_environment(), capture_output=True, text=True)
    assert run.returncode == 0, f"the installed module failed:\n{run.stdout}\n{run.stderr}"
    assert run.stdout.startswith("ok "), run.stdout
    return pip


@pytest.mark.skipif(BUILD_DIR is None, reason="ctest passes the build tree as REWARDC_BUILD_DIR")
def test_pip_install_reusing_the_build_tree(tmp_path):
    before = untracked(SOURCE_DIR)
    # First a tree configured from another checkout, which would pair this checkout's .py
    # files with another version's extension: refused, naming where it came from.
    fake = tmp_path / "other-build"
    fake.mkdir()
    (fake / "CMakeCache.txt").write_text("rewardc_SOURCE_DIR:STATIC=/somewhere/else\n")

    def refused(venv):
        pip = subprocess.run(
            [str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index",
             "--no-cache-dir", "--disable-pip-version-check", "."],
            cwd=SOURCE_DIR, env=plain_environment(REWARDC_CMAKE_BUILD_DIR=str(fake)),
            capture_output=True, text=True)
        assert pip.returncode != 0
        assert "was configured from /somewhere/else" in pip.stdout + pip.stderr, pip.stderr

    pip = install_and_check(tmp_path, SOURCE_DIR, before_install=refused,
                            REWARDC_CMAKE_BUILD_DIR=BUILD_DIR)
    # It reused the tree: built it (up to date), configured nothing of its own.
    log = pip.stdout + pip.stderr
    assert f"cmake --build {pathlib.Path(BUILD_DIR).resolve()} --target rewardc_python" in log
    assert "cmake -S" not in log, log
    after = untracked(SOURCE_DIR)
    if before is not None and after is not None:
        assert after - before == set(), f"pip install . left files git would see: {after - before}"


@pytest.mark.skipif(not SLOW, reason="5 s, slow label: ctest -L slow, with -DREWARDC_SLOW_TESTS=ON")
def test_a_plain_virtual_environment_is_told_what_it_lacks(tmp_path):
    # Without --system-site-packages there is no wheel (nor numpy) to build with offline.
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, env=plain_environment())
    pip = subprocess.run(
        [str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index",
         "--no-cache-dir", "--disable-pip-version-check", "."],
        cwd=SOURCE_DIR, env=plain_environment(), capture_output=True, text=True)
    assert pip.returncode != 0
    assert "has no 'wheel' package" in pip.stdout + pip.stderr, pip.stdout + pip.stderr
    assert "--system-site-packages" in pip.stdout + pip.stderr


@pytest.mark.skipif(not SLOW, reason="slow (minutes): ctest -L slow, with -DREWARDC_SLOW_TESTS=ON")
def test_pip_install_from_scratch(tmp_path):
    # A copy of the sources without any build tree: what a fresh clone gives pip.
    source = tmp_path / "source"
    shutil.copytree(SOURCE_DIR, source, symlinks=True,
                    ignore=shutil.ignore_patterns(".git", "build", "build-*", "__pycache__"))
    pip = install_and_check(tmp_path, source)
    log = pip.stdout + pip.stderr
    assert "cmake -S" in log and "-DREWARDC_BUILD_TESTS=OFF" in log, log
    # setuptools' files stay in build-pip/, which .gitignore covers.
    known = {q.name for q in SOURCE_DIR.iterdir()} | {"build-pip"}
    stray = sorted(p.name for p in source.iterdir() if p.name not in known)
    assert stray == [], f"pip install . left {stray} beside the sources"
