"""rewardc.train's monitoring: per-episode records, the callback (early stopping, an exception
from it), periodic evaluation on eval_env; and the greedy evaluation on any Gymnasium-style
environment (rewardc._training._evaluate_python, which Agent.evaluate calls for them)."""

import sys

import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"
sys.path.insert(0, str(EXAMPLES / "python"))
from fruit_collection import OBSERVATION, FruitCollection  # noqa: E402

evaluate_python = rewardc._training._evaluate_python
EVALUATION_KEYS = ["episodes", "mean_spec_return", "mean_environment_return", "mean_length",
                   "terminated_rate", "goals_reached"]


def saved(agent, tmp_path, name):
    agent.save(tmp_path / name)
    return (tmp_path / name).read_bytes()


def fruit():
    return rewardc.Environment("fruit", FRUIT)


def test_records_on_both_paths():
    result = rewardc.train(fruit(), rewardc.Agent(FRUIT, seed=1), 5000)
    records = result["records"]
    assert len(records) == result["episodes"] > 0
    step = 0
    for r, ret, spec, length, term in zip(records, result["returns"], result["spec_returns"],
                                          result["lengths"], result["terminated"]):
        step += length
        assert r == {"step": step, "length": length, "return": ret, "spec_return": spec,
                     "terminated": term}
    assert step + result["unfinished_steps"] == 5000
    assert result["evaluations"] == [] and result["stopped_early"] is False
    assert result["stopped_at"] is None
    python = rewardc.train(FruitCollection(), rewardc.Agent(FRUIT, seed=1), 3000,
                           observation=OBSERVATION)
    assert [r["step"] for r in python["records"]] == [
        sum(python["lengths"][:i + 1]) for i in range(python["episodes"])]


def test_a_callback_on_a_builtin_environment_trains_as_without(tmp_path):
    """With a callback, a built-in environment is stepped from Python: the same training, bit
    for bit, with a call per finished episode as it finishes."""
    plain = rewardc.Agent(FRUIT, epsilon=0.2, seed=3)
    expected = rewardc.train(fruit(), plain, 6000)
    calls = []

    def callback(info):
        calls.append((info["event"], info["step"], info["episodes"], dict(info["record"])))
        assert info["agent"] is agent and info["steps"] == 6000
        assert not info["agent"].in_episode  # called between episodes

    agent = rewardc.Agent(FRUIT, epsilon=0.2, seed=3)
    got = rewardc.train(fruit(), agent, 6000, callback=callback)
    assert got == dict(expected, records=expected["records"])
    assert saved(agent, tmp_path, "a") == saved(plain, tmp_path, "b")
    assert calls == [("episode", r["step"], i + 1, r) for i, r in enumerate(expected["records"])]


def test_returning_false_stops_early(tmp_path):
    def stop_after_three(info):
        return info["episodes"] < 3  # False at the third

    for env, kwargs in ((fruit(), {}), (FruitCollection(), {"observation": OBSERVATION})):
        agent = rewardc.Agent(FRUIT, seed=4)
        result = rewardc.train(env, agent, 100000, callback=stop_after_three, **kwargs)
        assert result["episodes"] == 3 and result["stopped_early"] is True
        assert result["stopped_at"] == result["steps"] == sum(result["lengths"])
        assert result["unfinished_steps"] == 0 and agent.steps == result["steps"]
        assert not agent.in_episode
    # None (a callback that returns nothing) goes on.
    result = rewardc.train(fruit(), rewardc.Agent(FRUIT), 2000, callback=lambda info: None)
    assert result["steps"] == 2000 and not result["stopped_early"]


def test_a_callback_that_raises_propagates(tmp_path):
    class Stop(Exception):
        pass

    def fail_at_the_second(info):
        if info["episodes"] == 2:
            raise Stop("enough")

    agent = rewardc.Agent(FRUIT, seed=6)
    with pytest.raises(Stop, match="enough"):
        rewardc.train(fruit(), agent, 100000, callback=fail_at_the_second)
    assert not agent.in_episode and agent.steps == 600  # two fruit episodes of 300 steps
    # The agent is what training those steps without a callback makes.
    plain = rewardc.Agent(FRUIT, seed=6)
    rewardc.train(fruit(), plain, agent.steps)
    assert saved(agent, tmp_path, "a") == saved(plain, tmp_path, "b")
    # And it trains on afterwards.
    assert rewardc.train(fruit(), agent, 100)["steps"] == 100


def test_periodic_evaluation_changes_no_training(tmp_path):
    plain = rewardc.Agent(FRUIT, epsilon=0.2, seed=8)
    expected = rewardc.train(fruit(), plain, 5000)
    events = []
    agent = rewardc.Agent(FRUIT, epsilon=0.2, seed=8)
    got = rewardc.train(fruit(), agent, 5000, eval_env=fruit(), eval_every=1000, eval_episodes=2,
                        callback=lambda info: events.append(info["event"]))
    assert saved(agent, tmp_path, "a") == saved(plain, tmp_path, "b")
    assert got["records"] == expected["records"]
    assert [e["step"] for e in got["evaluations"]] == [1000, 2000, 3000, 4000, 5000]
    for e in got["evaluations"]:
        assert list(e) == ["step"] + EVALUATION_KEYS and e["episodes"] == 2
    assert events.count("evaluation") == 5 and events.count("episode") == got["episodes"]
    # The last evaluation is the agent's own evaluation at the end.
    assert got["evaluations"][-1] == dict(step=5000, **agent.evaluate(fruit(), 2))

    # An evaluation on a Python environment, and a stop there, in the middle of an episode.
    def stop_at_evaluation(info):
        return info["event"] != "evaluation"

    agent = rewardc.Agent(FRUIT, seed=8)
    result = rewardc.train(FruitCollection(), agent, 5000, observation=OBSERVATION,
                           eval_env=FruitCollection(), eval_every=450, eval_episodes=2,
                           callback=stop_at_evaluation)
    assert result["stopped_early"] and result["stopped_at"] == result["steps"] == 450
    assert result["unfinished_steps"] == 150 and not agent.in_episode
    assert len(result["evaluations"]) == 1 and result["evaluations"][0]["step"] == 450


def test_monitoring_arguments_are_checked():
    agent = rewardc.Agent(FRUIT)
    env = fruit()
    with pytest.raises(ValueError, match="eval_env: the training environment itself"):
        rewardc.train(env, agent, 10, eval_env=env, eval_every=5)
    with pytest.raises(ValueError, match="eval_env and eval_every: give both"):
        rewardc.train(env, agent, 10, eval_every=5)
    with pytest.raises(ValueError, match="eval_env and eval_every: give both"):
        rewardc.train(env, agent, 10, eval_env=fruit())
    with pytest.raises(ValueError, match="eval_every 0: expected an int, 1 or more"):
        rewardc.train(env, agent, 10, eval_env=fruit(), eval_every=0)
    with pytest.raises(ValueError, match="eval_episodes 0: expected an int, 1 or more"):
        rewardc.train(env, agent, 10, eval_env=fruit(), eval_every=5, eval_episodes=0)
    with pytest.raises(TypeError, match="eval_every: 1.5 is a float; expected an int"):
        rewardc.train(env, agent, 10, eval_env=fruit(), eval_every=1.5)
    with pytest.raises(TypeError, match="callback: expected None or a callable"):
        rewardc.train(env, agent, 10, callback=3)
    assert agent.steps == 0


@pytest.mark.filterwarnings("ignore::rewardc.SpecWarning")
def test_evaluate_python_is_the_builtin_evaluation():
    """On a built-in environment read through a mapping, the Python evaluation plays the C++
    one's episodes: for a fresh agent, whose greedy stream starts where the C++ evaluation's
    tie stream does, the same figures bit for bit."""
    for name, spec in (("fruit", FRUIT), ("key_door", EXAMPLES / "key_door.rwd")):
        a = rewardc.Agent(spec, seed=2)
        b = rewardc.Agent(spec, seed=2)
        env = rewardc.Environment(name, spec)
        expected = a.evaluate(env, 3)
        got = evaluate_python(b, rewardc.Environment(name, spec), 3, observation=lambda o: o)
        assert list(got) == EVALUATION_KEYS
        assert got == expected


def test_evaluate_python_on_a_python_environment():
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.3, seed=1)
    rewardc.train(FruitCollection(), agent, 30000, observation=OBSERVATION)
    result = evaluate_python(agent, FruitCollection(), 5, observation=OBSERVATION)
    assert list(result) == EVALUATION_KEYS and result["episodes"] == 5
    # One goal per fruit eaten: the environment pays 1 for each.
    assert result["goals_reached"] == [result["mean_environment_return"]]
    assert result["mean_environment_return"] > 3
    assert agent.steps == 30000 and not agent.in_episode  # nothing learnt
    with pytest.raises(ValueError, match="episodes 0: expected at least 1"):
        evaluate_python(agent, FruitCollection(), 0, observation=OBSERVATION)


def test_evaluate_python_is_reproducible():
    agent = rewardc.Agent(FRUIT, seed=5)  # untrained: every choice a tie
    first = evaluate_python(agent, FruitCollection(), 3, observation=OBSERVATION)
    assert evaluate_python(agent, FruitCollection(), 3, observation=OBSERVATION) == first
    assert agent.evaluate(FruitCollection(), 3, observation=OBSERVATION) == first


def test_evaluate_python_epsilon_greedy():
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.5, seed=1)
    rewardc.train(FruitCollection(), agent, 20000, observation=OBSERVATION)
    runs = [evaluate_python(agent, FruitCollection(), 4, 9, None, False, OBSERVATION)
            for _ in range(2)]
    assert runs[0] == runs[1]
    greedy = evaluate_python(agent, FruitCollection(), 4, 9, None, True, OBSERVATION)
    assert runs[0]["mean_length"] != greedy["mean_length"] or \
        runs[0]["mean_spec_return"] != greedy["mean_spec_return"]
