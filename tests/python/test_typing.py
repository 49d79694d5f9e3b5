"""The package's stubs (python/rewardc/*.pyi) against the module: mypy's stubtest compares every
name, signature and default with the module's own (inspect.signature, which
python/src/signatures.cpp makes work on the bindings), and `mypy --strict` checks a script that
uses the API as a practitioner would (typed_usage.py), which then runs."""

import os
import pathlib
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

HERE = pathlib.Path(__file__).resolve().parent
# The build's package, as ctest's PYTHONPATH gives it.
PACKAGE_ROOT = pathlib.Path(os.environ.get("PYTHONPATH", str(SOURCE_DIR / "build" / "python"))
                            .split(os.pathsep)[0])


@pytest.fixture(scope="module")
def mypy_config(tmp_path_factory):
    """One cache for both runs: numpy's stubs are read once (about 2 s)."""
    where = tmp_path_factory.mktemp("mypy")
    config = where / "mypy.ini"
    config.write_text(f"[mypy]\ncache_dir = {where / 'cache'}\n")
    return config


def mypy(*args, config, cwd):
    env = dict(os.environ, PYTHONPATH=str(PACKAGE_ROOT), MYPYPATH=str(PACKAGE_ROOT))
    return subprocess.run([sys.executable, "-m", *args, "--config-file"
                           if args[0] == "mypy" else "--mypy-config-file", str(config)],
                          cwd=cwd, env=env, capture_output=True, text=True)


def test_the_stubs_are_in_the_built_package():
    for name in ("py.typed", "__init__.pyi", "_rewardc.pyi", "_training.pyi", "_errors.pyi"):
        assert (PACKAGE_ROOT / "rewardc" / name).is_file(), name


def test_stubtest(mypy_config, tmp_path):
    # The allowlist holds only what stubtest cannot check (each entry says why; none now);
    # stubtest fails on an entry that no longer matches anything, so none outlives its reason.
    result = mypy("mypy.stubtest", "rewardc", "--allowlist",
                  str(HERE / "stubtest_allowlist.txt"), config=mypy_config, cwd=tmp_path)
    assert result.returncode == 0, result.stdout + result.stderr


def test_mypy_strict(mypy_config, tmp_path):
    # typed_usage.py type-checks; a wrong use beside it does not, so the check is not vacuous
    # (one run for both: mypy reads numpy's stubs once).
    wrong = tmp_path / "wrong.py"
    wrong.write_text("import rewardc\n"
                     "agent = rewardc.Agent('x.rwd')\n"
                     "steps: str = agent.steps\n"
                     "rewardc.train(rewardc.Environment('fruit'), agent, 10, sed=1)\n")
    result = mypy("mypy", "--strict", str(HERE / "typed_usage.py"), str(wrong),
                  config=mypy_config, cwd=tmp_path)
    output = result.stdout + result.stderr
    assert "typed_usage.py" not in output, output
    assert result.returncode == 1, output
    assert 'wrong.py:3: error: Incompatible types in assignment (expression has type "int"' \
        in output, output
    assert 'wrong.py:4: error: Unexpected keyword argument "sed"' in output, output


def test_typed_usage_runs(tmp_path):
    result = subprocess.run([sys.executable, str(HERE / "typed_usage.py"), str(SOURCE_DIR)],
                            cwd=tmp_path, capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert result.stdout.strip().endswith("typed usage ok"), result.stdout
