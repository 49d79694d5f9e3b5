"""One rewardc.Agent from two threads: each call either does all its work or raises a
RuntimeError that names the other thread; the step counts are never wrong."""

import threading

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"


class PlainEnv:
    """A built-in environment seen only through Gymnasium's methods, so that train() takes its
    Python path; `gate`, when given, holds the first step until it is set."""

    def __init__(self, env, entered=None, gate=None):
        self.env = env
        self.entered = entered
        self.gate = gate

    def reset(self, seed=None, options=None):
        return self.env.reset(seed=seed)

    def step(self, action):
        if self.gate is not None and not self.gate.is_set():
            self.entered.set()
            assert self.gate.wait(30)
        return self.env.step(action)


def run_in_thread(name, target):
    outcome = {}

    def body():
        try:
            outcome["result"] = target()
        except Exception as e:  # noqa: BLE001 - the test inspects it
            outcome["error"] = e

    thread = threading.Thread(target=body, name=name)
    thread.start()
    return thread, outcome


def test_a_second_thread_during_cpp_training_is_refused_by_name():
    agent = rewardc.Agent(FRUIT)
    env = rewardc.Environment("fruit", FRUIT)
    obs, _ = env.reset(seed=0)
    for steps in (300_000, 3_000_000):
        start = agent.steps
        thread, outcome = run_in_thread("trainer-a", lambda: rewardc.train(
            rewardc.Environment("fruit", FRUIT), agent, steps, progress=False))
        seen = []
        # Until the training is seen running (the agent refuses even its step count then).
        while thread.is_alive() and not seen:
            try:
                agent.steps
            except RuntimeError as e:
                seen.append(str(e))
        if seen:
            assert "in use by thread 'trainer-a' (rewardc.train)" in seen[0]
            for call in (lambda: rewardc.train(env, agent, 1000),
                         lambda: agent.act(obs), lambda: agent.greedy(obs),
                         lambda: agent.q_values(np.stack([obs, obs])),
                         lambda: agent.end_episode()):
                with pytest.raises(RuntimeError, match="in use by thread 'trainer-a'"):
                    call()
        thread.join()
        assert "error" not in outcome, outcome
        assert outcome["result"]["steps"] == steps
        assert agent.steps == start + steps
        if seen:
            break
    assert seen, "the training never overlapped the other thread's calls"


def test_a_second_thread_during_python_training_is_refused_by_name():
    agent = rewardc.Agent(FRUIT)
    entered, gate = threading.Event(), threading.Event()
    thread, outcome = run_in_thread("trainer-a", lambda: rewardc.train(
        PlainEnv(rewardc.Environment("fruit", FRUIT), entered, gate), agent, 2000))
    assert entered.wait(30)  # trainer-a's episode is in progress, held in its first step
    env = rewardc.Environment("fruit", FRUIT)
    obs, _ = env.reset(seed=1)
    try:
        with pytest.raises(RuntimeError, match="thread 'trainer-a' has episodes"):
            rewardc.train(PlainEnv(env), agent, 100)
        for call in (lambda: agent.act(obs), lambda: agent.begin_episode(obs),
                     lambda: agent.observe(obs, False), lambda: agent.end_episode(),
                     lambda: agent.act(np.stack([obs, obs]))):
            with pytest.raises(RuntimeError, match="thread 'trainer-a' has episodes"):
                call()
        # What touches no episode still works: the policy may be read meanwhile.
        assert agent.greedy(obs) in range(4)
    finally:
        gate.set()
        thread.join()
    assert "error" not in outcome, outcome
    assert outcome["result"]["steps"] == 2000
    assert agent.steps == 2000
    # Its episodes ended with its training: now this thread may use the agent.
    assert agent.act(obs) in range(4)


@pytest.mark.parametrize("path", ["cpp", "python"])
def test_two_threads_training_at_once_never_miscount(path):
    agent = rewardc.Agent(FRUIT)
    steps = 200_000 if path == "cpp" else 20_000
    barrier = threading.Barrier(2)

    def train():
        env = rewardc.Environment("fruit", FRUIT)
        barrier.wait()
        return rewardc.train(env if path == "cpp" else PlainEnv(env), agent, steps,
                             progress=False)

    threads = [run_in_thread(name, train) for name in ("trainer-a", "trainer-b")]
    for thread, _ in threads:
        thread.join()
    done = 0
    for (thread, outcome), other in zip(threads, ("trainer-b", "trainer-a")):
        if "error" in outcome:
            assert isinstance(outcome["error"], RuntimeError), outcome
            assert f"thread '{other}'" in str(outcome["error"])
        else:
            assert outcome["result"]["steps"] == steps
            done += 1
    assert done >= 1
    if path == "cpp":
        # A refused C++ training made no step.
        assert agent.steps == done * steps
    else:
        # A Python loop refused between two of its episodes (the other thread began one there)
        # keeps the transitions it observed before: each counted once.
        assert done * steps <= agent.steps < done * steps + steps
