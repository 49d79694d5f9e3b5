"""rewardc.VectorEnvironment: K lanes in lockstep equal K Environments stepped by hand, bit for
bit (autoreset and final_observation included); its seeds, spaces, render, and bad input."""

import copy
import pickle

import numpy as np
import pytest

import rewardc
from rewardc import spaces

from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"


def by_hand(envs, actions):
    """One vector step done with separate Environments, as Gymnasium 0.29's SyncVectorEnv
    does it: a lane that ends is reset (from its own stream) in the same step."""
    rows, rewards, terminated, truncated, finals = [], [], [], [], {}
    for k, (env, a) in enumerate(zip(envs, actions)):
        obs, reward, term, trunc, _ = env.step(int(a))
        if term or trunc:
            finals[k] = obs
            obs, _ = env.reset()
        rows.append(obs)
        rewards.append(reward)
        terminated.append(term)
        truncated.append(trunc)
    return np.array(rows), np.array(rewards), np.array(terminated), np.array(truncated), finals


@pytest.mark.parametrize("name, spec, defines, cap", [
    ("fruit", FRUIT, None, 25),
    ("taxi", EXAMPLES / "taxi.rwd", None, 30),
    ("sid", EXAMPLES / "sid.rwd", None, 15),
    ("gridworld", EXAMPLES / "gridworld.rwd", {"N": 1, "SIZE": 3}, 40),
    ("key_door", EXAMPLES / "key_door.rwd", None, 20),
])
def test_lanes_equal_separate_environments(name, spec, defines, cap):
    lanes = 4
    vec = rewardc.VectorEnvironment(name, spec, defines, num_envs=lanes, step_cap=cap)
    envs = [rewardc.Environment(name, spec, defines, step_cap=cap) for _ in range(lanes)]
    obs, info = vec.reset(seed=100)
    assert info == {} and obs.dtype == np.int32 and obs.shape == (lanes, len(vec.slot_names))
    assert obs.tolist() == [env.reset(seed=100 + k)[0].tolist() for k, env in enumerate(envs)]
    rng = np.random.default_rng(5)
    ended = 0
    for step in range(120):
        actions = rng.integers(vec.action_count, size=lanes)
        obs, rewards, terminated, truncated, info = vec.step(actions)
        want_obs, want_rewards, want_term, want_trunc, finals = by_hand(envs, actions)
        assert obs.dtype == np.int32 and rewards.dtype == np.float64
        assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
        assert obs.tolist() == want_obs.tolist()
        assert rewards.tolist() == want_rewards.tolist()  # exact: the same doubles
        assert terminated.tolist() == want_term.tolist()
        assert truncated.tolist() == want_trunc.tolist()
        if not finals:
            assert info == {}
            continue
        ended += len(finals)
        assert set(info) == {"final_observation", "_final_observation", "final_info",
                             "_final_info"}
        mask = info["_final_observation"]
        assert mask.dtype == np.bool_ and mask.tolist() == [k in finals for k in range(lanes)]
        assert info["_final_info"].tolist() == mask.tolist()
        for k in range(lanes):
            final = info["final_observation"][k]
            if k in finals:
                assert final.dtype == np.int32 and final.tolist() == finals[k].tolist()
                assert info["final_info"][k] == {}
            else:
                assert final is None and info["final_info"][k] is None
    assert ended >= 4  # the test saw autoresets


def test_seeds():
    vec = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=3)
    env = rewardc.Environment("fruit", FRUIT)
    # A new vector's lane k: the stream of seed k.
    first, _ = vec.reset()
    for k in range(3):
        env.reset(seed=k)
        assert first[k].tolist() == env.reset()[0].tolist()
    # One seed per lane, None taking the lane's stream.
    obs, _ = vec.reset(seed=[7, None, 2 ** 64 + 9])
    assert obs[0].tolist() == env.reset(seed=7)[0].tolist()
    assert obs[2].tolist() == env.reset(seed=9)[0].tolist()  # modulo 2**64
    env.reset(seed=1)
    env.reset()
    assert obs[1].tolist() == env.reset()[0].tolist()
    a, _ = vec.reset(seed=12)
    b, _ = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=3).reset(seed=12)
    assert a.tolist() == b.tolist() and len({tuple(row) for row in a.tolist()}) == 3
    assert vec.reset(seed=np.array([12, 13, 14]))[0].tolist() == a.tolist()
    with pytest.raises(ValueError, match="2 seeds for 3 lanes"):
        vec.reset(seed=[1, 2])
    with pytest.raises(TypeError, match=r"reset\(seed\)\[1\]: expected an int or None, not float"):
        vec.reset(seed=[1, 2.0, 3])
    with pytest.raises(TypeError, match="reset\\(seed\\): expected None, an int or a sequence"):
        vec.reset(seed="1")
    with pytest.raises(ValueError, match="unknown option 'x'"):
        vec.reset(options={"x": 0})
    # A refused reset left every lane where it was.
    assert vec.reset(seed=12)[0].tolist() == a.tolist()


def test_spaces_render_and_properties():
    vec = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=5)
    assert vec.num_envs == 5 and vec.name == "fruit" and vec.action_count == 4
    assert vec.single_action_space == spaces.Discrete(4)
    env = rewardc.Environment("fruit", FRUIT)
    assert vec.single_observation_space == env.observation_space
    assert vec.action_space == spaces.MultiDiscrete([4] * 5)
    assert vec.observation_space.shape == (5, 22)
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    assert vec.action_space.contains(vec.action_space.sample())
    views = vec.render()
    assert isinstance(views, tuple) and len(views) == 5
    assert views[2] == (env.reset(seed=2), env.render())[1]
    assert vec.unwrapped is vec and vec.close() is None
    assert vec.metadata["autoreset_mode"] == "same-step" and vec.is_vector_env
    assert "VectorEnvironment 5 x fruit" in repr(vec)
    assert rewardc.VectorEnvironment("fruit", num_envs=1, render_mode=None).render() is None
    assert vec.slot_names == env.slot_names and vec.config == env.config


def test_bad_input_names_the_lane_and_changes_nothing():
    with pytest.raises(ValueError, match="num_envs 0: expected a number of lanes"):
        rewardc.VectorEnvironment("fruit", num_envs=0)
    with pytest.raises(TypeError):
        rewardc.VectorEnvironment("fruit")  # num_envs is required
    with pytest.raises(ValueError, match="environment fruits"):
        rewardc.VectorEnvironment("fruits", num_envs=2)
    vec = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=3)
    with pytest.raises(RuntimeError, match="step\\(\\) before reset\\(\\)"):
        vec.step([0, 0, 0])
    vec.reset(seed=3)
    twin = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=3)
    twin.reset(seed=3)
    with pytest.raises(ValueError, match="2 actions for 3 lanes"):
        vec.step([0, 1])
    with pytest.raises(ValueError, match=r"an array of shape \(3, 1\)"):
        vec.step(np.zeros((3, 1), dtype=np.int64))
    with pytest.raises(TypeError, match="dtype float64"):
        vec.step(np.zeros(3))
    with pytest.raises(TypeError, match="dtype bool"):
        vec.step(np.zeros(3, dtype=bool))
    with pytest.raises(TypeError, match=r"actions\[1\] \(lane 1\): 1.0 is a float"):
        vec.step([0, 1.0, 2])
    with pytest.raises(ValueError, match=r"actions\[2\] \(lane 2\): action 4 is not in 0 .. 3"):
        vec.step([0, 1, 4])
    with pytest.raises(ValueError, match=r"lane 0\): action -1"):
        vec.step(np.array([-1, 0, 0], dtype=np.int8))
    with pytest.raises(ValueError, match=r"lane 1\): action 18446744073709551615"):
        vec.step(np.array([0, 2 ** 64 - 1, 0], dtype=np.uint64))
    with pytest.raises(TypeError, match="not int"):
        vec.step(3)
    # No lane stepped: the next good step is the twin's.
    for dtype in (np.int8, np.uint32, np.int64):
        actions = np.array([1, 2, 3], dtype=dtype)
        got, want = vec.step(actions), twin.step([1, 2, 3])
        assert got[0].tolist() == want[0].tolist() and got[1].tolist() == want[1].tolist()
    # A strided view is read element by element.
    strided = np.array([3, 9, 0, 9, 2, 9], dtype=np.int32)[::2]
    assert vec.step(strided)[0].tolist() == twin.step([3, 0, 2])[0].tolist()


@pytest.mark.parametrize("how", ["pickle", "copy", "deepcopy"])
def test_copies_continue_bit_for_bit(how):
    vec = rewardc.VectorEnvironment("taxi", EXAMPLES / "taxi.rwd", num_envs=3, step_cap=12)
    rng = np.random.default_rng(2)
    fresh = {"pickle": lambda v: pickle.loads(pickle.dumps(v)), "copy": copy.copy,
             "deepcopy": copy.deepcopy}[how]
    unstarted = fresh(vec)
    with pytest.raises(RuntimeError, match="before reset"):
        unstarted.step([0, 0, 0])
    vec.reset(seed=40)
    for _ in range(17):  # past one autoreset in every lane
        vec.step(rng.integers(6, size=3))
    clone = fresh(vec)
    assert clone.num_envs == 3 and clone.render() == vec.render()
    for _ in range(40):
        actions = rng.integers(6, size=3)
        got, want = clone.step(actions), vec.step(actions)
        for g, w in zip(got[:4], want[:4]):
            assert g.tolist() == w.tolist()
        assert got[4].keys() == want[4].keys()
        if want[4]:
            assert got[4]["_final_observation"].tolist() == want[4]["_final_observation"].tolist()
            assert [None if o is None else o.tolist() for o in got[4]["final_observation"]] == \
                [None if o is None else o.tolist() for o in want[4]["final_observation"]]
    assert clone.reset()[0].tolist() == vec.reset()[0].tolist()
