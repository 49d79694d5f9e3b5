"""rewardc.train on a Gymnasium-style vector environment (num_envs, batched reset/step,
Gymnasium 0.29's same-step autoreset), one agent lane per sub-environment
(the batch forms: a 2-D act/observe), and the built-in rewardc.VectorEnvironment trained in
C++."""

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"


def saved(agent, tmp_path, name):
    agent.save(tmp_path / name)
    return (tmp_path / name).read_bytes()


class SyncFruit:
    """K built-in fruit worlds behind Gymnasium 0.29's SyncVectorEnv API. An ended
    sub-environment resets at once (with `autoreset_seed`, or its own stream's next seed); the
    last observation goes to info["final_observation"], masked by info["_final_observation"]."""

    def __init__(self, num_envs, autoreset_seed=None):
        self.num_envs = num_envs
        self.envs = [rewardc.Environment("fruit", FRUIT) for _ in range(num_envs)]
        self.autoreset_seed = autoreset_seed

    def reset(self, seed=None, options=None):
        seeds = [None if seed is None else seed + k for k in range(self.num_envs)]
        return np.stack([e.reset(seed=s)[0] for e, s in zip(self.envs, seeds)]), {}

    def step(self, actions):
        rows, rewards, terms, truncs = [], [], [], []
        finals = np.full(self.num_envs, None, dtype=object)
        mask = np.zeros(self.num_envs, dtype=bool)
        for k, (env, a) in enumerate(zip(self.envs, actions)):
            obs, reward, term, trunc, _ = env.step(int(a))
            if term or trunc:
                finals[k], mask[k] = obs, True
                obs, _ = env.reset(seed=self.autoreset_seed)
            rows.append(obs)
            rewards.append(reward)
            terms.append(term)
            truncs.append(trunc)
        info = {"final_observation": finals, "_final_observation": mask} if mask.any() else {}
        return (np.stack(rows), np.array(rewards), np.array(terms), np.array(truncs), info)


def test_the_vector_loop_with_one_lane_is_the_single_loop(tmp_path):
    """One sub-environment, reset in a fixed world with the training seed: the same episodes,
    so the same training as the single environment's C++ path, bit for bit."""
    plain = rewardc.Agent(FRUIT, epsilon=0.2, seed=4)
    expected = rewardc.train(rewardc.Environment("fruit", FRUIT), plain, 2000, world="fixed")
    agent = rewardc.Agent(FRUIT, epsilon=0.2, seed=4)
    got = rewardc.train(SyncFruit(1, autoreset_seed=4), agent, 2000, world="fixed")
    assert got["records"] == expected["records"] and got["steps"] == 2000
    assert got["unfinished_steps"] == expected["unfinished_steps"]
    assert saved(agent, tmp_path, "a") == saved(plain, tmp_path, "b")
    assert not agent.in_episode


def test_a_vector_environment_is_checked():
    agent = rewardc.Agent(FRUIT)

    class Wrong(SyncFruit):
        def reset(self, seed=None, options=None):
            obs, info = super().reset(seed)
            return obs[:, :5], info

    with pytest.raises(ValueError, match="sub-environment 0 from env.reset\\(\\) does not fit "
                                         "the spec 'fruit'"):
        rewardc.train(Wrong(1), agent, 10)

    class NoFinal(SyncFruit):
        def step(self, actions):
            obs, rewards, terms, truncs, info = super().step(actions)
            return obs, rewards, terms, truncs, {}

    with pytest.raises(ValueError, match="no final_observation"):
        rewardc.train(NoFinal(1), agent, 400)
    assert not agent.in_episode
    with pytest.raises(TypeError, match="a vector environment takes None or a callable"):
        rewardc.train(SyncFruit(1), agent, 10, observation={"x": "x"})


def test_lanes_train_on_every_sub_environment(tmp_path):
    plain = rewardc.Agent(FRUIT, epsilon=0.2, seed=4)
    expected = rewardc.train(rewardc.Environment("fruit", FRUIT), plain, 2000, world="fixed")
    agent = rewardc.Agent(FRUIT, epsilon=0.2, seed=4)
    got = rewardc.train(SyncFruit(1, autoreset_seed=4), agent, 2000, world="fixed")
    assert got["records"] == expected["records"]
    assert saved(agent, tmp_path, "a") == saved(plain, tmp_path, "b")

    agent = rewardc.Agent(FRUIT, seed=1)
    calls = []
    result = rewardc.train(SyncFruit(3), agent, 2000, callback=calls.append)
    assert result["steps"] == agent.steps == 2001  # 667 lockstep steps of 3
    assert sum(result["lengths"]) + result["unfinished_steps"] == 2001
    assert result["episodes"] == len(calls) >= 6  # each lane's 667 steps end two episodes or more
    assert all(c["event"] == "episode" for c in calls)
    assert agent.lanes >= 3 and not agent.in_episode
    again = rewardc.Agent(FRUIT, seed=1)
    assert rewardc.train(SyncFruit(3), again, 2000) == dict(result, records=result["records"])
    assert saved(again, tmp_path, "c") == saved(agent, tmp_path, "d")


def test_a_builtin_vector_environment_trains_in_cpp():
    venv = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=4)
    agent = rewardc.Agent(FRUIT, seed=1)
    result = rewardc.train(venv, agent, 4000)
    assert result["steps"] == agent.steps >= 4000
    assert len(result["records"]) == result["episodes"] > 0
    assert sum(result["lengths"]) + result["unfinished_steps"] == result["steps"]
    # The records, built in C++ from the lists: the same values, the steps summed in order.
    step = 0
    for r, ret, spec, length, term in zip(result["records"], result["returns"],
                                          result["spec_returns"], result["lengths"],
                                          result["terminated"]):
        step += length
        assert r == {"step": step, "length": length, "return": ret, "spec_return": spec,
                     "terminated": term}
        assert list(r) == ["step", "length", "return", "spec_return", "terminated"]
        assert type(r["step"]) is int and type(r["terminated"]) is bool
        assert type(r["return"]) is float and type(r["spec_return"]) is float


def test_a_stop_in_a_batch_calls_no_more():
    """Two lanes ending in the same lockstep step: a callback that stops at the first is not
    called for the second, whose record is kept."""
    calls = []

    def stop(info):
        calls.append(info["record"])
        return False

    class TwoOnes(SyncFruit):
        """Two sub-environments that play the same episodes: both end together."""

        def reset(self, seed=None, options=None):
            obs = [e.reset(seed=seed)[0] for e in self.envs]
            return np.stack(obs), {}

    class Same:
        """An agent whose two lanes act as one, so that both end on the same step."""

        lanes = 2

        def __init__(self, agent):
            self.agent = agent

        def __getattr__(self, name):
            return getattr(self.agent, name)

        def act(self, obs):
            return np.array([self.agent.act(obs[0])] * 2, dtype=np.int32)

        def observe(self, next_obs, terminated, truncated):
            action = self.agent.observe(next_obs[0], bool(terminated[0]), bool(truncated[0]))
            return np.array([-1 if action is None else action] * 2, dtype=np.int32)

        def spec_reward(self, obs, action, previous=None):
            return self.agent.spec_reward(obs, action, previous)

    agent = Same(rewardc.Agent(FRUIT, seed=1))
    result = rewardc.train(TwoOnes(2, autoreset_seed=1), agent, 2000, world="fixed",
                           callback=stop)
    assert len(calls) == 1 and result["episodes"] == 2 and result["stopped_early"]
    assert result["records"][0] == result["records"][1] == calls[0]
