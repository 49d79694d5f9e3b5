"""rewardc.Agent and rewardc.Environment: trained from Python they equal `rewardc run` bit for
bit, their checkpoints are the command's, and bad inputs raise clear exceptions."""

import json
import warnings

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES, run_cli

GRID = EXAMPLES / "gridworld_latched.rwd"
FRUIT = EXAMPLES / "fruit.rwd"
FRUIT_RELABEL = EXAMPLES / "fruit_relabel.rwd"


def cli_checkpoint(tmp_path, spec, env, steps, seed, *extra):
    path = tmp_path / f"cli-{env}.ckpt"
    summary = run_cli("run", spec, "--env", env, "--steps", steps, "--seed", seed, "--save", path,
                      "--format", "json", *extra).stdout
    return path.read_bytes(), json.loads(summary)


class PlainEnv:
    """A built-in environment seen only through Gymnasium's methods, so that train() takes
    its Python path."""

    def __init__(self, env):
        self.env = env

    def reset(self, seed=None, options=None):
        return self.env.reset(seed=seed)

    def step(self, action):
        return self.env.step(action)


@pytest.mark.parametrize("path", ["batch", "python", "by_hand"])
@pytest.mark.parametrize("case", [
    ("gridworld", GRID, 30000, 3, ["--alpha", "1", "--epsilon", "0.3"], dict(alpha=1, epsilon=0.3)),
    ("fruit", FRUIT, 20000, 5, ["--learner", "sarsa", "--arbiter", "greatest_mass"],
     dict(learner="sarsa", arbiter="greatest_mass")),
    ("fruit", FRUIT_RELABEL, 20000, 5,
     ["--learner", "mean", "--relabel", "--epsilon", "1", "--gamma", "0.99"],
     dict(learner="mean", relabel=True, epsilon=1, gamma=0.99)),
    ("gridworld", GRID, 5000, 3, ["--replay", "2", "--epsilon", "0.3"], dict(replay=2, epsilon=0.3)),
], ids=["gridworld", "fruit", "fruit_relabel", "gridworld_replay"])
def test_training_equals_rewardc_run_bit_for_bit(tmp_path, case, path):
    env_name, spec, steps, seed, flags, kwargs = case
    expected, summary = cli_checkpoint(tmp_path, spec, env_name, steps, seed, *flags)
    agent = rewardc.Agent(spec, seed=seed, **kwargs)
    env = rewardc.Environment(env_name, spec)
    if path == "batch":
        result = rewardc.train(env, agent, steps)
    elif path == "python":
        result = rewardc.train(PlainEnv(env), agent, steps,
                               world="fixed" if env_name == "gridworld" else "random")
    else:
        # The loop a Gymnasium user writes, with the seeds `rewardc run` resets with.
        fixed = env_name == "gridworld"
        obs = None
        for _ in range(steps):
            if not agent.in_episode:
                obs, _ = env.reset(seed=rewardc._rewardc._training_seed(seed, agent.steps, fixed))
            action = agent.act(obs)
            next_obs, _, terminated, truncated, _ = env.step(action)
            agent.observe(obs, action, next_obs, terminated, truncated)
            obs = next_obs
        # As train() and `rewardc run` end the last episode: a replaying agent learns it again.
        agent.end_episode()
        result = None
    assert agent.steps == steps
    if result is not None:
        assert result["steps"] == steps
        assert result["episodes"] == summary["training"]["episodes"]
        assert result["unfinished_steps"] == summary["training"]["unfinished_steps"]
        mean = sum(result["spec_returns"]) / result["episodes"]
        assert mean == pytest.approx(summary["training"]["all"]["mean_spec_return"], rel=1e-12)
    mine = tmp_path / "python.ckpt"
    agent.save(mine)
    assert mine.read_bytes() == expected


def test_checkpoints_round_trip_with_rewardc_run(tmp_path):
    cli_path = tmp_path / "cli.ckpt"
    run_cli("run", GRID, "--env", "gridworld", "--steps", 5000, "--save", cli_path)
    agent = rewardc.Agent(GRID)
    agent.load(cli_path)
    assert agent.steps == 5000
    again = tmp_path / "again.ckpt"
    agent.save(again)
    assert again.read_bytes() == cli_path.read_bytes()
    # Continued in Python and in the command from the same checkpoint: the same agent.
    rewardc.train(rewardc.Environment("gridworld", GRID), agent, 4000)
    agent.save(tmp_path / "python-continued.ckpt")
    run_cli("run", GRID, "--env", "gridworld", "--steps", 4000, "--load", cli_path, "--save",
            tmp_path / "cli-continued.ckpt")
    assert ((tmp_path / "python-continued.ckpt").read_bytes() ==
            (tmp_path / "cli-continued.ckpt").read_bytes())
    # And the command explains what Python saved.
    explained = run_cli("explain", GRID, "--load", tmp_path / "python-continued.ckpt",
                        "--set", "x=1", "--set", "y=1", "--set", "visited=false", "--format",
                        "json").stdout
    assert json.loads(explained)


def test_checkpoint_errors(tmp_path):
    agent = rewardc.Agent(GRID)
    other = tmp_path / "fruit.ckpt"
    rewardc.Agent(FRUIT).save(other)
    with pytest.raises(rewardc.CheckpointError, match="another spec|fingerprint"):
        agent.load(other)
    good = tmp_path / "grid.ckpt"
    agent.save(good)
    cut = tmp_path / "cut.ckpt"
    cut.write_bytes(good.read_bytes()[:40])
    with pytest.raises(rewardc.CheckpointError):
        agent.load(cut)
    with pytest.raises(rewardc.CheckpointError, match="cannot"):
        agent.load(tmp_path / "missing.ckpt")
    with pytest.raises(rewardc.CheckpointError):
        agent.save(tmp_path / "no" / "such" / "dir.ckpt")
    with pytest.raises(TypeError, match="path"):
        agent.save(3)


def test_load_warns_of_each_setting_trained_otherwise(tmp_path):
    path = tmp_path / "grid.ckpt"
    trained = rewardc.Agent(GRID, arbiter="greatest_mass")
    rewardc.train(rewardc.Environment("gridworld", GRID), trained, 300)
    trained.save(path)
    # The same settings: no warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rewardc.Agent(GRID, arbiter="greatest_mass").load(path)
    agent = rewardc.Agent(GRID, arbiter="greatest_mass", gamma=0.95, learner="sarsa")
    with pytest.warns(rewardc.CheckpointWarning) as caught:
        agent.load(path)
    assert [str(w.message) for w in caught] == [
        f"checkpoint '{path}' was trained with learner q, this agent uses sarsa",
        f"checkpoint '{path}' was trained with gamma 0.9, this agent uses 0.95",
    ]
    assert agent.steps == 300
    replaying = rewardc.Agent(GRID, arbiter="greatest_mass", replay=4)
    with pytest.warns(rewardc.CheckpointWarning) as caught:
        replaying.load(path)
    assert [str(w.message) for w in caught] == [
        f"checkpoint '{path}' was trained with replay 0, this agent uses 4"]
    # Warnings turned into errors refuse the checkpoint before anything is loaded.
    strict = rewardc.Agent(GRID, gamma=0.5, arbiter="greatest_mass")
    with warnings.catch_warnings():
        warnings.simplefilter("error", rewardc.CheckpointWarning)
        with pytest.raises(rewardc.CheckpointWarning, match="gamma 0.9, this agent uses 0.5"):
            strict.load(path)
    assert strict.steps == 0


def as_version_3(data):
    """A version 5 checkpoint's bytes as a build before the training record wrote them: the
    record (its last 96 bytes) cut, the header's version, size and checksum made anew."""
    body = data[32:-96]
    fnv = 0xcbf29ce484222325
    for b in body:
        fnv = ((fnv ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return (data[:8] + (3).to_bytes(4, "little") + data[12:16] +
            len(body).to_bytes(8, "little") + fnv.to_bytes(8, "little") + body)


def test_load_of_a_version_3_checkpoint_warns_that_nothing_was_recorded(tmp_path):
    trained = rewardc.Agent(GRID)
    rewardc.train(rewardc.Environment("gridworld", GRID), trained, 200)
    path = tmp_path / "grid.ckpt"
    trained.save(path)
    old = tmp_path / "v3.ckpt"
    old.write_bytes(as_version_3(path.read_bytes()))
    agent = rewardc.Agent(GRID, gamma=0.5)
    with pytest.warns(rewardc.CheckpointWarning) as caught:
        agent.load(old)
    assert [str(w.message) for w in caught] == [
        f"checkpoint '{old}' is format version 3, which does not record how it was trained: "
        "its settings and reward are not compared with this agent's"]
    assert agent.steps == 200


def test_load_of_an_approximate_checkpoint_names_approximate(tmp_path):
    spec = EXAMPLES / "gridworld_all.rwd"
    path = tmp_path / "approximate.ckpt"
    rewardc.Agent(spec, {"N": 3}, approximate=True).save(path)
    with pytest.raises(rewardc.CheckpointError,
                       match=r"trained on the approximate decomposition: load it with "
                             r"approximate=True$"):
        rewardc.Agent(spec, {"N": 3}).load(path)
    rewardc.Agent(spec, {"N": 3}, approximate=True).load(path)


def test_save_never_destroys_the_spec_or_a_protected_file(tmp_path):
    spec = tmp_path / "victim.rwd"
    spec.write_text(GRID.read_text())
    link = tmp_path / "link.rwd"
    link.symlink_to(spec)
    agent = rewardc.Agent(spec)
    for target in (spec, str(spec), link):
        with pytest.raises(ValueError, match="is the input"):
            agent.save(target)
    assert spec.read_text() == GRID.read_text()
    # An existing checkpoint keeps its mode; a write-protected one is refused, whole.
    ckpt = tmp_path / "grid.ckpt"
    agent.save(ckpt)
    ckpt.chmod(0o600)
    agent.save(ckpt)
    assert ckpt.stat().st_mode & 0o7777 == 0o600
    ckpt.chmod(0o444)
    kept = ckpt.read_bytes()
    with pytest.raises(rewardc.CheckpointError, match="write-protected"):
        agent.save(ckpt)
    assert ckpt.read_bytes() == kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.ckpt", "link.rwd", "victim.rwd"]


def test_step_api_and_inspection():
    agent = rewardc.Agent(GRID, seed=1)
    env = rewardc.Environment("gridworld", GRID)
    assert agent.modules == [f"visited[{i}]" for i in range(10)]
    assert agent.slots == env.slot_names and agent.actions == env.action_names
    obs, info = env.reset(seed=0)
    assert obs.dtype == np.int32 and obs.shape == (12,) and info == {}
    action = agent.act(obs)
    assert agent.in_episode and agent.act() == action and agent.act(obs) == action
    q = agent.q_values(obs)
    assert q.shape == (10, 4) and q.dtype == np.float32
    steps_before = agent.steps
    greedy = agent.greedy(obs)
    assert 0 <= greedy < 4 and agent.steps == steps_before
    next_obs, reward, terminated, truncated, _ = env.step(action)
    assert isinstance(reward, float) and not terminated and not truncated
    nxt = agent.observe(next_obs, terminated, truncated)
    assert isinstance(nxt, int) and agent.steps == steps_before + 1
    # A terminal observation ends the episode: no next action.
    done = next_obs.copy()
    done[2:] = 1
    assert agent.observe(done, True) is None and not agent.in_episode
    assert agent.spec_reward(done, 0) == pytest.approx(
        rewardc.evaluate(GRID, list(done), 0))
    assert agent.report()["task"] == "gridworld"
    summary = json.loads(run_cli("run", GRID, "--env", "gridworld", "--steps", 1, "--format",
                                 "json").stdout)
    assert agent.table_entries == summary["agent"]["table_entries"] == 32000


def test_evaluate_matches_rewardc_run(tmp_path):
    agent = rewardc.Agent(GRID, alpha=1, epsilon=0.3, seed=2)
    env = rewardc.Environment("gridworld", GRID)
    before = agent.evaluate(env, 10)
    rewardc.train(env, agent, 30000)
    after = agent.evaluate(env, 10)
    summary = json.loads(run_cli("run", GRID, "--env", "gridworld", "--steps", 30000, "--seed", 2,
                                 "--alpha", 1, "--epsilon", 0.3, "--format", "json").stdout)
    assert before == summary["evaluation"]["before"]
    assert after == summary["evaluation"]["after"]


def test_observations_in_any_integer_form():
    agent = rewardc.Agent(GRID)
    obs = [3, 4] + [0] * 10
    forms = [obs, tuple(obs), np.array(obs, dtype=np.int64), np.array(obs, dtype=np.uint8),
             np.array(obs, dtype=np.int16), np.array(obs, dtype=np.int32)[::1],
             np.array([obs, obs], dtype=np.int32)[:, 0:12][0], [np.int64(v) for v in obs]]
    rows = [agent.q_values(f) for f in forms]
    for r in rows[1:]:
        assert np.array_equal(r, rows[0])
    strided = np.zeros(24, dtype=np.int32)
    strided[::2] = obs
    assert np.array_equal(agent.check_observation(strided[::2]), np.array(obs))
    bools = np.zeros(12, dtype=bool)
    assert agent.check_observation(bools).tolist() == [0] * 12


def test_bad_observations_raise_clear_errors():
    agent = rewardc.Agent(GRID)
    with pytest.raises(ValueError, match="obs: 3 values; the spec has 12 slots"):
        agent.act([0, 0, 0])
    # (2, 12) is a batch of two (test_batch.py); three dimensions are neither.
    with pytest.raises(ValueError, match="2-D"):
        agent.act(np.zeros((2, 2, 12), dtype=np.int32))
    with pytest.raises(TypeError, match="dtype float64"):
        agent.act(np.zeros(12))
    with pytest.raises(TypeError, match="1.0 is a float"):
        agent.act([1.0] + [0] * 11)
    with pytest.raises(TypeError, match="sequence"):
        agent.act("x=1")
    with pytest.raises(TypeError):
        agent.act(None if False else 5)
    with pytest.raises(ValueError, match=r"obs\[0\] \(x\): 20 is outside the slot's domain 0 .. 19"):
        agent.act([20] + [0] * 11)
    with pytest.raises(ValueError, match=r"obs\[2\] \(visited\[0\]\): -1 is outside"):
        agent.act(np.array([0, 0, -1] + [0] * 9, dtype=np.int8))
    with pytest.raises(ValueError, match="outside"):
        agent.act([2 ** 40] + [0] * 11)
    with pytest.raises(ValueError, match="outside"):
        agent.act(np.array([2 ** 63] + [0] * 11, dtype=np.uint64))
    assert not agent.in_episode  # nothing half-done


def test_bad_calls_raise_clear_errors():
    agent = rewardc.Agent(GRID)
    obs = [0] * 12
    with pytest.raises(RuntimeError, match="no episode in progress"):
        agent.act()
    with pytest.raises(RuntimeError, match="no episode in progress"):
        agent.observe(obs, False)
    agent.act(obs)
    other = [1] + [0] * 11
    with pytest.raises(ValueError, match="not the observation the agent is in"):
        agent.act(other)
    with pytest.raises(ValueError, match="not the observation the agent is in"):
        agent.observe(other, 0, obs, False)
    with pytest.raises(ValueError, match=r"action 7: not in 0 .. 3 \(up, down, left, right\)"):
        agent.observe(obs, 7, obs, False)
    with pytest.raises(TypeError, match="action"):
        agent.observe(obs, 1.0, obs, False)
    with pytest.raises(ValueError, match="action -1"):
        agent.spec_reward(obs, -1)
    steps = agent.steps
    assert agent.observe(obs, 2, other, False) is not None  # an action not the agent's own
    assert agent.steps == steps + 1
    agent.end_episode()
    assert not agent.in_episode


@pytest.mark.parametrize("kwargs, message", [
    (dict(alpha=2), "alpha 2: expected a step size in \\(0, 1\\]"),
    (dict(alpha="fast"), "alpha fast"),
    (dict(alpha=True), "alpha"),
    (dict(learner="td"), "learner 'td'|learner td"),
    (dict(arbiter="max"), "arbiter"),
    (dict(gamma=1.5), "gamma 1.5: expected a number in \\[0, 1\\]"),
    (dict(epsilon=-0.1), "epsilon"),
    (dict(merge="sometimes"), "merge"),
    (dict(max_merged_states=100), "max_merged_states requires merge"),
    (dict(preactivate=True, merge="auto"), "preactivate requires approximate"),
    (dict(relevance=0.5), "relevance requires arbitration_stats or merge"),
    (dict(loss_threshold=2, arbitration_stats=True), "loss_threshold 2"),
    (dict(warmup=-1, arbitration_stats=True), "warmup -1"),
    (dict(max_states=3), "max_states 3"),
    (dict(seed=-1), "seed -1: expected an int in 0 .. 2\\^64 - 1"),
    (dict(seed=2 ** 64), "seed 18446744073709551616: expected"),
    (dict(seed=1.0), "seed: 1.0 is not an int"),
    (dict(max_states=-1), "max_states -1: expected an int in 0 .. 2\\^64 - 1"),
    (dict(max_states=2.0), "max_states: 2.0 is not an int"),
    (dict(merge="auto", max_merged_states=-5), "max_merged_states -5: expected an int"),
    (dict(merge="auto", max_merged_states=0), "max_merged_states 0: expected at least 1"),
    (dict(fit_weights=["2:x=1"]), "fit_weights needs approximate"),
    (dict(relabel=True), "relabel: no module sees a static sensor"),
    (dict(relabel=True, learner="sarsa"), "relabel needs learner q or mean, not sarsa"),
    (dict(relabel=True, merge="auto"), "relabel and merge: merged modules are not relabelled"),
    (dict(replay=1.0), "^replay: 1.0 is not an int$"),
    (dict(replay=True), "^replay: True is not an int$"),
    (dict(replay="2"), "^replay: '2' is not an int$"),
])
def test_bad_agent_options(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        rewardc.Agent(GRID, **kwargs)


# The settings' check in Python's own words: keyword arguments, never the command line's
# options.
@pytest.mark.parametrize("kwargs, message", [
    (dict(alpha=0), "^alpha 0: expected a step size in \\(0, 1\\], or 1/n"),
    (dict(alpha="0"), "^alpha 0: expected a step size"),
    (dict(relevance=1.5, arbitration_stats=True), "^relevance 1.5: expected a number in \\[0, 1\\]$"),
    (dict(surprise_threshold=-1, merge="auto"), "^surprise_threshold -1: expected a number"),
    (dict(merge="auto", max_merged_states=5_000_000_000),
     "^max_merged_states 5000000000: expected at least 1 and at most 4000000000$"),
    (dict(surprise_threshold=0.2), "^surprise_threshold requires arbitration_stats or merge$"),
    (dict(warmup=5), "^warmup requires arbitration_stats or merge$"),
    (dict(preactivate=True, approximate=True), "^preactivate requires merge auto or detected$"),
    (dict(relabel=True, learner="global_greedy"),
     "^relabel needs learner q or mean, not global_greedy: a relabelled transition"),
    (dict(arbitration_stats=True, gamma=1),
     "^arbitration_stats needs a gamma below 1, not 1: it judges a module's values"),
    (dict(merge="detected", gamma=1), "^merge='detected' needs a gamma below 1, not 1"),
    (dict(merge="on"), "^merge on: expected off, auto or detected$"),
    (dict(learner="td"), "^learner td: expected q, sarsa, global_greedy or mean$"),
    (dict(replay=101), "^replay 101: expected an integer in 0 .. 100$"),
    (dict(replay=-1), "^replay -1: expected an integer in 0 .. 100$"),
    (dict(replay=2 ** 70), f"^replay {2 ** 70}: expected an integer in 0 .. 100$"),
    (dict(replay=1, learner="sarsa"),
     "^replay needs learner q or mean, not sarsa: sarsa bootstraps on the action the agent "
     "chose when it learned, which a replayed update does not have$"),
    (dict(replay=3, merge="auto"), "^replay and merge: merged modules are not replayed; use one$"),
    (dict(replay=1, arbitration_stats=True),
     "^replay and arbitration_stats: the statistics judge the steps as they are taken, and a "
     "replayed update is none; use one$"),
])
def test_agent_settings_errors_in_python_words(kwargs, message):
    with pytest.raises(ValueError, match=message) as caught:
        rewardc.Agent(GRID, **kwargs)
    assert "--" not in str(caught.value)


def test_agent_settings_against_the_decomposition():
    with pytest.raises(ValueError,
                       match="^merge='auto': merging needs at least two modules; this agent has 1$"):
        rewardc.Agent(GRID, {"N": 1}, merge="auto")
    with pytest.raises(ValueError, match="^relabel: no module sees a static sensor"):
        rewardc.Agent(GRID, relabel=True)
    assert rewardc.Agent(GRID, alpha="0.5").learner == "q"


def test_agent_options_reach_the_agent():
    agent = rewardc.Agent(GRID, arbiter="greatest_mass", learner="sarsa", alpha="1/n",
                          seed=2 ** 64 - 1)
    assert agent.arbiter == "greatest_mass" and agent.learner == "sarsa"
    assert agent.seed == 2 ** 64 - 1
    assert not agent.relabel
    assert rewardc.Agent(FRUIT_RELABEL, relabel=True).relabel
    assert agent.replay == 0
    assert rewardc.Agent(GRID, replay=100).replay == 100
    with pytest.raises(AttributeError):
        agent.replay = 2
    merging = rewardc.Agent(EXAMPLES / "gridworld_all.rwd", {"N": 3}, approximate=True,
                            merge="auto", alpha=1, epsilon=0.3)
    rewardc.train(rewardc.Environment("gridworld", EXAMPLES / "gridworld_all.rwd", {"N": 3}),
                  merging, 20000)
    assert isinstance(merging.merged_modules, list)
    assert len(merging.modules) == 3


def test_environments():
    assert sorted(rewardc.environment_names()) == ["fruit", "gridworld", "key_door", "sid", "taxi"]
    env = rewardc.Environment("fruit", FRUIT, step_cap=7)
    obs, _ = env.reset(seed=4)
    again, _ = env.reset(seed=4)
    assert np.array_equal(obs, again)
    # Without a seed, the next of a stream that starts at 0 and that a seed restarts.
    fresh = rewardc.Environment("fruit", FRUIT)
    first = fresh.reset()[0]
    second = fresh.reset()[0]
    assert not np.array_equal(first, second)
    env.reset(seed=0)
    assert np.array_equal(env.reset()[0], first)
    assert np.array_equal(env.reset()[0], second)
    steps = 0
    while True:
        _, _, terminated, truncated, _ = env.step(0)
        steps += 1
        if terminated or truncated:
            break
    assert steps <= 7 and env.config["step_cap"] == 7
    with pytest.raises(RuntimeError):
        env.step(0)  # after the episode ended
    env.reset(seed=1)
    with pytest.raises(ValueError, match="action 4: not in 0 .. 3"):
        env.step(4)
    with pytest.raises(TypeError, match="action"):
        env.step("up")
    with pytest.raises(ValueError, match="environment grid: expected gridworld, sid, fruit, taxi or key_door"):
        rewardc.Environment("grid")
    with pytest.raises(RuntimeError, match="before reset"):
        rewardc.Environment("sid").step(0)
    grid = rewardc.Environment("gridworld", GRID, {"N": 3})
    assert grid.config["goals"] == 3 and len(grid.slot_names) == 5


def test_an_environment_of_another_spec_is_refused():
    agent = rewardc.Agent(GRID)
    with pytest.raises(ValueError, match="does not match the agent's spec"):
        rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 10)
    with pytest.raises(ValueError, match="does not match"):
        agent.evaluate(rewardc.Environment("gridworld", GRID, {"N": 3}))
