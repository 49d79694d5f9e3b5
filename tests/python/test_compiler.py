"""rewardc.check, evaluate, analyze and compile against the command line on the examples, and
their errors with locations."""

import json
import warnings

import pytest

import rewardc
from conftest import EXAMPLES, run_cli

SPECS = sorted(EXAMPLES.glob("*.rwd"))


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_analyze_is_the_json_report(spec):
    cli = json.loads(run_cli("analyze", spec, "--format", "json").stdout)
    assert rewardc.analyze(spec) == cli
    # A str path and the spec's text give the same report, but for the file's name.
    assert rewardc.analyze(str(spec)) == cli


@pytest.mark.parametrize("name", ["gridworld_all", "sid_coupled"])
def test_analyze_approximate_is_the_json_report(name):
    spec = EXAMPLES / f"{name}.rwd"
    cli = json.loads(run_cli("analyze", spec, "--format", "json", "--approximate").stdout)
    report = rewardc.analyze(spec, approximate=True)
    assert report == cli
    assert report["approximation"] is not None


def test_analyze_options_reach_the_analysis():
    spec = EXAMPLES / "gridworld_latched.rwd"
    cli = json.loads(run_cli("analyze", spec, "--format", "json", "--arbiter", "greatest_mass",
                             "-D", "N=3").stdout)
    assert rewardc.analyze(spec, {"N": 3}, arbiter="greatest_mass") == cli
    assert rewardc.analyze(spec, {"N": 3}) != cli


def test_analyze_text_names_the_source_string():
    text = (EXAMPLES / "gridworld_latched.rwd").read_text()
    from_text = rewardc.analyze(text)
    from_file = rewardc.analyze(EXAMPLES / "gridworld_latched.rwd")
    assert from_text["modules"] == from_file["modules"]


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_compile_is_the_header(spec):
    header = rewardc.compile(spec)
    assert header == run_cli("compile", spec, "-o", "-").stdout
    assert header.startswith("//")


def test_compile_options():
    spec = EXAMPLES / "gridworld_latched.rwd"
    cli = run_cli("compile", spec, "-o", "-", "--namespace", "grid_agent", "--learner", "sarsa",
                  "--arbiter", "greatest_mass").stdout
    assert rewardc.compile(spec, namespace="grid_agent", learner="sarsa",
                           arbiter="greatest_mass") == cli
    with pytest.raises(ValueError, match="learner"):
        rewardc.compile(spec, learner="monte_carlo")
    with pytest.raises(ValueError,
                       match="^learner monte_carlo: expected q, sarsa, global_greedy or mean$"):
        rewardc.compile(spec, learner="monte_carlo")
    relabel = EXAMPLES / "fruit_relabel.rwd"
    cli = run_cli("compile", relabel, "-o", "-", "--relabel", "--learner", "mean").stdout
    assert rewardc.compile(relabel, learner="mean", relabel=True) == cli
    assert "config.relabel = true;" in cli
    with pytest.raises(ValueError, match="relabel needs learner q or mean, not sarsa"):
        rewardc.compile(relabel, learner="sarsa", relabel=True)
    replayed = run_cli("compile", relabel, "-o", "-", "--relabel", "--learner", "mean",
                       "--replay", "3").stdout
    assert rewardc.compile(relabel, learner="mean", relabel=True, replay=3) == replayed
    assert "config.replay = 3;" in replayed
    with pytest.raises(ValueError, match="^replay 101: expected an integer in 0 .. 100$"):
        rewardc.compile(relabel, replay=101)
    with pytest.raises(ValueError, match="^replay needs learner q or mean, not sarsa"):
        rewardc.compile(relabel, learner="sarsa", replay=1)
    with pytest.raises(ValueError, match="relabel: no module sees a static sensor"):
        rewardc.compile(spec, relabel=True)


def test_check_summarizes_the_spec():
    info = rewardc.check(EXAMPLES / "gridworld_latched.rwd")
    assert info["task"] == "gridworld"
    assert info["sensors"] == ["x", "y", "visited"]
    assert info["slots"][:3] == ["x", "y", "visited[0]"]
    assert len(info["slots"]) == 12
    assert info["actions"] == ["up", "down", "left", "right"]
    assert len(rewardc.check(EXAMPLES / "gridworld_latched.rwd", {"N": 3})["slots"]) == 5


def test_evaluate_is_eval():
    spec = EXAMPLES / "gridworld_latched.rwd"
    cli = json.loads(run_cli("eval", spec, "--set", "visited[2]=true", "--set", "x=3",
                             "--action", "left", "--format", "json").stdout)
    got = rewardc.evaluate(spec, {"visited[2]": True, "x": 3}, "left")
    assert got == cli["reward"]
    assert got == 0.1
    # A list sets an array's elements; a sequence in slot order is the whole observation.
    assert rewardc.evaluate(spec, {"visited": [True, True] + [False] * 8}) == 0.2
    assert rewardc.evaluate(spec, [0, 0] + [1] * 10, 0) == pytest.approx(1.0)
    assert rewardc.evaluate(spec) == 0.0


def test_evaluate_previous_is_eval_prev(tmp_path):
    spec = tmp_path / "moves.rwd"
    spec.write_text("task moves;\nsensor x : 0 .. 4;\nsensor b : bool latched;\naction go;\n"
                    "reward = 10 * became(b) + x - prev(x);\n")
    cli = json.loads(run_cli("eval", spec, "--set", "b=true", "--set", "x=3", "--prev", "b=false",
                             "--prev", "x=1", "--format", "json").stdout)
    got = rewardc.evaluate(spec, {"b": True, "x": 3}, previous={"b": False, "x": 1})
    assert got == cli["reward"] == 12
    # Without a predecessor prev reads the observation itself; a sequence gives it whole.
    assert rewardc.evaluate(spec, {"b": True, "x": 3}) == 0
    assert rewardc.evaluate(spec, [3, 1], previous=[0, 1]) == 3
    with pytest.raises(ValueError, match="unknown sensor 'y'"):
        rewardc.evaluate(spec, previous={"y": 1})


def test_evaluate_enumerations_by_name():
    spec = EXAMPLES / "sid.rwd"
    for light in ("red", "green"):
        cli = json.loads(run_cli("eval", spec, "--set", f"light={light}", "--set", "light_dist=0",
                                 "--format", "json").stdout)
        assert rewardc.evaluate(spec, {"light": light, "light_dist": 0}) == cli["reward"]


def test_evaluate_bad_observations():
    spec = EXAMPLES / "gridworld_latched.rwd"
    with pytest.raises(ValueError, match="unknown sensor 'visted'.*did you mean 'visited'"):
        rewardc.evaluate(spec, {"visted": True})
    with pytest.raises(ValueError, match="x=99"):
        rewardc.evaluate(spec, {"x": 99})
    with pytest.raises(TypeError, match="not a value"):
        rewardc.evaluate(spec, {"x": 1.5})
    with pytest.raises(ValueError, match="action 'lft': unknown action; did you mean 'left'"):
        rewardc.evaluate(spec, {}, "lft")
    with pytest.raises(ValueError, match="action 4: not in 0 .. 3"):
        rewardc.evaluate(spec, {}, 4)


BROKEN = "task t;\nsensor x : 0 .. 3;\naction go;\nreward = y + z;\n"


def test_spec_error_carries_every_diagnostic():
    with pytest.raises(rewardc.SpecError) as caught:
        rewardc.check(BROKEN)
    error = caught.value
    assert isinstance(error, ValueError)
    assert [(d.line, d.column, d.severity) for d in error.diagnostics] == [(4, 10, "error"),
                                                                            (4, 14, "error")]
    assert all(d.file == "<string>" for d in error.diagnostics)
    assert "'y'" in error.diagnostics[0].message and "'z'" in error.diagnostics[1].message
    # The text the command line prints for the same spec on stdin.
    import subprocess
    from conftest import REWARDC
    cli = subprocess.run([REWARDC, "check", "-"], input=BROKEN, capture_output=True, text=True)
    assert cli.returncode == 1
    assert error.text == cli.stderr.replace("<stdin>", "<string>")
    assert str(error) == error.text.rstrip("\n")
    assert error.text.endswith("2 errors\n")


def test_spec_error_from_a_file_names_it(tmp_path):
    path = tmp_path / "broken.rwd"
    path.write_text(BROKEN)
    with pytest.raises(rewardc.SpecError) as caught:
        rewardc.analyze(path)
    assert caught.value.diagnostics[0].file == str(path)
    assert str(caught.value.diagnostics[0]).startswith(f"{path}:4:10: error:")
    cli = run_cli("analyze", path, check=False)
    assert cli.returncode == 1 and caught.value.text == cli.stderr


def test_analysis_errors_raise_spec_error():
    # Over the state bound: an analysis error, not a parse error, its notes placed.
    with pytest.raises(rewardc.SpecError) as caught:
        rewardc.analyze(EXAMPLES / "fruit.rwd", max_states=16)
    cli = run_cli("analyze", EXAMPLES / "fruit.rwd", "--max-states", 16, check=False)
    assert cli.returncode == 1 and caught.value.text == cli.stderr
    first = caught.value.diagnostics[0]
    assert first.line is not None and first.notes
    assert all(n.line is not None and n.severity == "note" for n in first.notes)


def test_warnings_are_spec_warnings():
    spec = EXAMPLES / "key_door.rwd"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rewardc.analyze(spec)
    issued = [str(w.message) for w in caught if issubclass(w.category, rewardc.SpecWarning)]
    # The command prints the same warnings, one after another, on stderr.
    stderr = run_cli("analyze", spec).stderr
    assert len(issued) == stderr.count(": warning: ") >= 2
    assert "".join(issued) == stderr
    # Turned into errors by a filter, the first one raises.
    with warnings.catch_warnings():
        warnings.simplefilter("error", rewardc.SpecWarning)
        with pytest.raises(rewardc.SpecWarning, match="constant term"):
            rewardc.analyze(spec)


def test_missing_file_and_bad_arguments(tmp_path):
    with pytest.raises(FileNotFoundError, match="cannot read"):
        rewardc.check(tmp_path / "nope.rwd")
    with pytest.raises(FileNotFoundError):
        rewardc.check("nope.rwd")
    with pytest.raises(FileNotFoundError, match="cannot read 'examples/gridworld'"):
        rewardc.check("examples/gridworld")  # a str without ';' is a path
    with pytest.raises(OSError, match="cannot read"):
        rewardc.check(tmp_path)  # a directory
    with pytest.raises(OSError, match="cannot read"):
        rewardc.check(str(tmp_path))
    with pytest.raises(TypeError, match="spec"):
        rewardc.check(42)
    with pytest.raises(TypeError, match="defines"):
        rewardc.check(EXAMPLES / "gridworld_latched.rwd", [("N", 3)])
    with pytest.raises(TypeError, match="defines\\['N'\\]"):
        rewardc.check(EXAMPLES / "gridworld_latched.rwd", {"N": "three"})
    with pytest.raises(rewardc.SpecError, match="NOPE"):
        rewardc.check(EXAMPLES / "gridworld_latched.rwd", {"NOPE": 3})
    with pytest.raises(ValueError, match="arbiter nearest: expected nearest_neighbor, greatest_mass or min_worst_loss"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", arbiter="nearest")
    with pytest.raises(ValueError, match="seed -1: expected an int in 0 .. 2\\^64 - 1"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", seed=-1)
    with pytest.raises(ValueError, match="max_states -4: expected an int in 0 .. 2\\^64 - 1"):
        rewardc.compile(EXAMPLES / "gridworld_latched.rwd", max_states=-4)
    with pytest.raises(TypeError, match="max_states: '8' is not an int"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", max_states="8")
    with pytest.raises(ValueError, match="max_states 3: expected a power of two"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", max_states=3)
    with pytest.raises(ValueError, match="fit_weights needs approximate"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", fit_weights=["2:x=1"])
    with pytest.raises(ValueError, match="fit_weights 0:x=1: the weight '0' is not a positive"):
        rewardc.analyze(EXAMPLES / "gridworld_latched.rwd", approximate=True, fit_weights=["0:x=1"])
