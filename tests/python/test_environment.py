"""rewardc.Environment's Gymnasium conventions (spaces, reset options, render, np_random,
unwrapped, close), pickling and copying with the episode in progress, rewardc.spaces, and
scalar observations for one-slot specs."""

import copy
import pickle

import numpy as np
import pytest

import rewardc
from rewardc import spaces

from conftest import EXAMPLES, SOURCE_DIR

NAMES = ["gridworld", "sid", "fruit", "taxi", "key_door"]
# A spec per environment that fits it (a small grid world, so that episodes end).
SPECS = {
    "gridworld": (EXAMPLES / "gridworld.rwd", {"N": 2, "SIZE": 5}),
    "sid": (EXAMPLES / "sid.rwd", None),
    "fruit": (EXAMPLES / "fruit.rwd", None),
    "taxi": (EXAMPLES / "taxi.rwd", None),
    "key_door": (EXAMPLES / "key_door.rwd", None),
}
ONE_SLOT = "task t;\nsensor n : 2 .. 6;\naction down, up;\nreward = n == 6;\n"


def make(name, **kwargs):
    spec, defines = SPECS[name]
    return rewardc.Environment(name, spec, defines, **kwargs)


def play(env, actions):
    """Steps env through `actions`, resetting (from its stream) where an episode ends; every
    step's result, and the observation of every reset."""
    out = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(int(a))
        out.append((obs.tolist(), reward, terminated, truncated, info))
        if terminated or truncated:
            obs, _ = env.reset()
            out.append(("reset", obs.tolist()))
    return out


@pytest.mark.parametrize("name", NAMES)
def test_spaces_describe_the_observations_and_actions(name):
    env = make(name)
    assert env.action_space == spaces.Discrete(env.action_count)
    assert env.action_space is env.action_space  # kept: seeding it lasts
    space = env.observation_space
    assert isinstance(space, spaces.MultiDiscrete)
    assert space.shape == (len(env.slot_names),)
    obs, info = env.reset(seed=1)
    assert info == {}
    assert obs.dtype == np.int32
    assert space.contains(obs) and obs in space
    env.action_space.seed(4)
    for _ in range(200):
        obs, _, terminated, truncated, _ = env.step(env.action_space.sample())
        assert space.contains(obs)
        if terminated or truncated:
            env.reset()
    space.seed(2)
    sample = space.sample()
    assert space.contains(sample)
    assert (space.nvec >= 1).all() and space.start.shape == space.nvec.shape


def test_reset_takes_options_and_names_unknown_keys():
    env = make("fruit")
    first, _ = env.reset(seed=3, options=None)
    again, _ = env.reset(seed=3, options={})
    assert first.tolist() == again.tolist()
    with pytest.raises(ValueError, match="unknown options 'a', 'b'"):
        env.reset(seed=3, options={"a": 1, "b": 2})
    with pytest.raises(ValueError, match="unknown option 'layout'"):
        env.reset(options={"layout": 1})
    with pytest.raises(TypeError, match="reset\\(options\\): expected a dict or None, not list"):
        env.reset(options=["a"])
    with pytest.raises(TypeError, match="reset\\(seed\\): expected an int or None, not float"):
        env.reset(seed=1.0)


def test_metadata_render_mode_unwrapped_close():
    env = make("taxi")
    assert "ansi" in env.metadata["render_modes"]
    assert rewardc.Environment.metadata["render_modes"] == ["ansi"]
    assert env.render_mode == "ansi"
    assert env.unwrapped is env
    env.reset(seed=0)
    assert env.close() is None
    env.step(0)  # close releases nothing: the environment stays usable
    quiet = make("taxi", render_mode=None)
    quiet.reset(seed=0)
    assert quiet.render() is None and quiet.render_mode is None
    with pytest.raises(ValueError, match="render_mode 'human': expected 'ansi' or None"):
        make("taxi", render_mode="human")


def test_np_random_is_seeded_by_reset():
    env = make("fruit")
    assert env.np_random.integers(1 << 30) == np.random.default_rng(0).integers(1 << 30)
    env.reset(seed=5)
    expected = np.random.default_rng(5).integers(1 << 30, size=3).tolist()
    drawn = [int(env.np_random.integers(1 << 30))]
    env.reset()  # no seed: the generator goes on
    drawn += [int(env.np_random.integers(1 << 30)) for _ in range(2)]
    assert drawn == expected
    env.reset(seed=5)
    assert int(env.np_random.integers(1 << 30)) == expected[0]
    env.np_random = np.random.default_rng(9)
    assert int(env.np_random.integers(1 << 30)) == int(np.random.default_rng(9).integers(1 << 30))


def grid_of(text, rows):
    lines = text.splitlines()
    return lines[:rows], lines[rows:]


@pytest.mark.parametrize("name", NAMES)
def test_render_draws_the_world(name):
    env = make(name)
    assert "no episode yet" in env.render()
    rng = np.random.default_rng(7)
    obs, _ = env.reset(seed=11)
    for step in range(60):
        text = env.render()
        assert isinstance(text, str) and text.endswith("\n")
        slots = dict(zip(env.slot_names, obs.tolist()))
        if name in ("gridworld", "fruit", "key_door"):
            size = {"gridworld": 5, "fruit": 10, "key_door": env.config.get("size", 8)}[name]
            grid, status = grid_of(text, size)
            assert all(len(line) == size for line in grid) and len(status) == 1
            assert "".join(grid).count("@") == 1
            # North up: row 0 of the text is y = size - 1.
            assert grid[size - 1 - slots["y"]][slots["x"]] == "@"
            cells = "".join(grid)
            if name == "gridworld":
                visited = [v for k, v in slots.items() if k.startswith("visited")]
                assert cells.count("G") == len(visited) - sum(visited)
            elif name == "fruit":
                present = [slots[f"present[{i}]"] for i in range(10)]
                eaten = [slots[f"eaten[{i}]"] for i in range(10)]
                assert cells.count("F") == sum(p and not e for p, e in zip(present, eaten))
                assert status[0].startswith(f"step {step}, eaten {sum(eaten)}/5")
            else:
                held = [v for k, v in slots.items() if k.startswith("has_key")]
                keys_shown = sum(c.islower() for c in cells)
                assert keys_shown == len(held) - sum(held)
        elif name == "taxi":
            grid, status = grid_of(text, 7)
            assert grid[0] == "+---------+" and grid[6] == "+---------+"
            row = grid[1 + 4 - slots["taxi_y"]]
            assert row[1 + 2 * slots["taxi_x"]] == "@"
            assert "RGYB"[slots["dest"]] in status[0].split("destination ")[1]
            if slots["pass"] == 4:
                assert "passenger in the taxi" in status[0]
        else:
            grid, status = grid_of(text, 3)
            assert all(len(line) == 7 for line in grid)
            assert grid[2].count("^") == 1 and "^" not in grid[0] + grid[1]
            assert status[0].startswith(f"step {step}")
        obs, _, terminated, truncated, _ = env.step(int(rng.integers(env.action_count)))
        if terminated or truncated:
            assert "episode over" in env.render()
            break


def test_render_taxi_exactly():
    env = make("taxi")
    env.reset(seed=0)
    text = env.render().splitlines()
    walls = ["+---------+", "|R: | : :G|", "| : | : : |", "| : : : : |", "| | : | : |",
             "|Y| : |B: |", "+---------+"]
    # The map is Dietterich's with the taxi drawn over one cell.
    differing = [(a, b) for a, b in zip(text[:7], walls) if a != b]
    assert len(differing) == 1 and sum(x != y for x, y in zip(*differing[0])) == 1
    assert "@" in differing[0][0]


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("how", ["pickle", "copy", "deepcopy"])
def test_copy_carries_the_episode_in_progress(name, how):
    env = make(name)
    rng = np.random.default_rng(3)
    env.reset(seed=21)
    env.action_space.seed(8)
    play(env, rng.integers(env.action_count, size=37))
    clone = {"pickle": lambda e: pickle.loads(pickle.dumps(e)), "copy": copy.copy,
             "deepcopy": copy.deepcopy}[how](env)
    assert clone is not env and clone.name == env.name and clone.config == env.config
    assert clone.render() == env.render()
    # The same steps from here, episode ends and the seed stream's resets included.
    actions = rng.integers(env.action_count, size=400)
    assert play(clone, actions) == play(env, actions)
    assert clone.reset()[0].tolist() == env.reset()[0].tolist()
    if how != "copy":
        assert clone.action_space is not env.action_space
        assert clone.action_space.sample() == env.action_space.sample()


def test_copy_is_independent_and_before_reset():
    env = make("fruit")
    fresh = copy.deepcopy(env)
    with pytest.raises(RuntimeError, match="before reset"):
        fresh.step(0)
    assert fresh.reset()[0].tolist() == env.reset()[0].tolist()
    before = env.render()
    twin = pickle.loads(pickle.dumps(env))
    play(twin, [1, 1, 1, 3, 3])
    assert twin.render() != before
    assert env.render() == before  # the original did not move with its copy


def test_pickle_holds_the_spec_text_not_its_path(tmp_path, monkeypatch):
    monkeypatch.chdir(SOURCE_DIR)
    from_path = rewardc.Environment("gridworld", "examples/gridworld.rwd", {"N": 3, "SIZE": 6})
    text = (EXAMPLES / "gridworld.rwd").read_text()
    from_text = rewardc.Environment("gridworld", text, {"N": 3, "SIZE": 6}, step_cap=50)
    for env in (from_path, from_text):
        env.reset(seed=4)
        env.step(0)
    blobs = [pickle.dumps(from_path), pickle.dumps(from_text)]
    monkeypatch.chdir(tmp_path)  # the relative path no longer exists here
    copies = [pickle.loads(b) for b in blobs]
    assert copies[0].config == from_path.config
    assert copies[1].config == from_text.config and copies[1].config["step_cap"] == 50
    actions = [3, 3, 0, 2] * 30
    for original, clone in zip((from_path, from_text), copies):
        assert play(clone, actions) == play(original, actions)


def test_copy_after_cpp_code_stepped_it_starts_without_episode():
    env = rewardc.Environment("fruit", EXAMPLES / "fruit.rwd")
    agent = rewardc.Agent(EXAMPLES / "fruit.rwd")
    env.reset(seed=2)
    agent.evaluate(env, 1)  # steps the environment in C++, outside its record of actions
    clone = copy.deepcopy(env)
    with pytest.raises(RuntimeError, match="before reset"):
        clone.step(0)
    assert clone.reset(seed=6)[0].tolist() == env.reset(seed=6)[0].tolist()
    actions = [0, 1, 2, 3] * 20
    assert play(clone, actions) == play(env, actions)


@pytest.mark.skipif(spaces.GYMNASIUM, reason="rewardc's own classes; Gymnasium's differ in details")
def test_spaces_discrete():
    d = spaces.Discrete(5)
    assert d.n == 5 and d.start == 0 and d.shape == () and d.dtype == np.int64
    assert repr(d) == "Discrete(5)"
    assert repr(spaces.Discrete(3, start=-1)) == "Discrete(3, start=-1)"
    assert d.contains(0) and d.contains(np.int32(4)) and 4 in d and d.contains(np.array(2))
    assert not d.contains(5) and not d.contains(-1) and not d.contains(1.0)
    assert not d.contains("1") and not d.contains(np.array([1]))
    d.seed(3)
    first = [d.sample() for _ in range(20)]
    d.seed(3)
    assert [d.sample() for _ in range(20)] == first
    assert all(d.contains(x) for x in first) and len(set(first)) > 1
    assert spaces.Discrete(5) == d and spaces.Discrete(5, start=1) != d and d != spaces.Discrete(4)
    shifted = spaces.Discrete(3, start=-1, seed=0)
    assert {int(shifted.sample()) for _ in range(100)} == {-1, 0, 1}
    mask = np.array([0, 0, 1, 0, 0], dtype=np.int8)
    assert {int(d.sample(mask)) for _ in range(10)} == {2}
    with pytest.raises(ValueError, match="n 0"):
        spaces.Discrete(0)
    with pytest.raises(TypeError):
        spaces.Discrete(2.5)
    assert pickle.loads(pickle.dumps(d)) == d


@pytest.mark.skipif(spaces.GYMNASIUM, reason="rewardc's own classes; Gymnasium's differ in details")
def test_spaces_multidiscrete():
    m = spaces.MultiDiscrete([2, 3, 4])
    assert m.shape == (3,) and m.dtype == np.int64 and m.nvec.tolist() == [2, 3, 4]
    assert repr(m) == "MultiDiscrete([2 3 4])"
    assert m.contains(np.array([1, 2, 3], dtype=np.int32)) and m.contains([0, 0, 0])
    assert not m.contains([2, 0, 0]) and not m.contains([0, 0]) and not m.contains([0.0, 0, 0])
    assert not m.contains(np.array([-1, 0, 0]))
    m.seed(1)
    a = [m.sample().tolist() for _ in range(30)]
    m.seed(1)
    assert [m.sample().tolist() for _ in range(30)] == a
    assert all(m.contains(np.array(x)) for x in a)
    s = spaces.MultiDiscrete([3, 3], start=[-1, 5], seed=0)
    values = np.array([s.sample() for _ in range(200)])
    assert values[:, 0].min() == -1 and values[:, 0].max() == 1
    assert values[:, 1].min() == 5 and values[:, 1].max() == 7
    assert "start=" in repr(s) and s != spaces.MultiDiscrete([3, 3])
    assert m == spaces.MultiDiscrete(np.array([2, 3, 4])) and m != spaces.MultiDiscrete([2, 3, 5])
    grid = spaces.MultiDiscrete([[2, 3], [4, 5]])
    assert grid.shape == (2, 2) and grid.contains(np.array([[1, 2], [3, 4]]))
    with pytest.raises(ValueError):
        spaces.MultiDiscrete([2, 0])


@pytest.mark.skipif(spaces.GYMNASIUM, reason="rewardc's own classes; Gymnasium's differ in details")
def test_spaces_box_and_dict():
    b = spaces.Box(0.0, 1.0, shape=(3,), seed=2)
    assert b.shape == (3,) and b.dtype == np.float32
    assert b.contains(np.array([0, 0.5, 1], dtype=np.float32)) and not b.contains([0, 2, 0])
    assert b.contains(b.sample()) and b.is_bounded()
    unbounded = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64, seed=1)
    assert unbounded.contains(unbounded.sample()) and not unbounded.is_bounded()
    ints = spaces.Box(np.array([0, -2]), np.array([3, 2]), dtype=np.int64, seed=0)
    draws = np.array([ints.sample() for _ in range(200)])
    assert draws.min(axis=0).tolist() == [0, -2] and draws.max(axis=0).tolist() == [3, 2]
    assert b == spaces.Box(0.0, 1.0, shape=(3,)) and b != spaces.Box(0.0, 2.0, shape=(3,))
    with pytest.raises(ValueError):
        spaces.Box(1.0, 0.0, shape=(1,))
    d = spaces.Dict({"position": spaces.MultiDiscrete([10, 10]), "fruit": spaces.Discrete(2)},
                    seed=5)
    assert list(d.keys()) == ["fruit", "position"]  # a plain dict's keys sorted
    sample = d.sample()
    assert set(sample) == {"fruit", "position"} and d.contains(sample)
    assert not d.contains({"fruit": 0}) and not d.contains({"fruit": 2, "position": [0, 0]})
    d.seed(5)
    again = spaces.Dict({"position": spaces.MultiDiscrete([10, 10]), "fruit": spaces.Discrete(2)},
                        seed=5)
    assert repr(again.sample()) == repr(d.sample())
    assert d["fruit"] == spaces.Discrete(2) and len(d) == 2
    assert d == again and "Dict(" in repr(d)
    with pytest.raises(TypeError):
        spaces.Dict({"a": 3})


def test_one_slot_spec_takes_scalar_observations():
    def session(make_obs):
        # Ties are broken by the agent's stream: twin agents given the same observations in
        # any form make the same choices.
        agent = rewardc.Agent(ONE_SLOT, seed=1, epsilon=0.5)
        out = [agent.greedy(make_obs(3)), agent.q_values(make_obs(4)).tolist()]
        out.append(agent.act(make_obs(2)))
        for value in (3, 4, 5, 6, 5, 2):
            out.append(agent.observe(make_obs(value), value == 6))
            if value == 6:
                out.append(agent.act(make_obs(2)))
        out.append(agent.q_values(make_obs(5)).tolist())
        return out

    reference = session(lambda v: np.array([v], dtype=np.int32))
    for make_obs in (int, np.int64, np.int8, np.uint16, np.array, lambda v: [v]):
        assert session(make_obs) == reference
    agent = rewardc.Agent(ONE_SLOT, seed=1)
    with pytest.raises(ValueError, match=r"obs\[0\] \(n\): 7 is outside the slot's domain 2 .. 6"):
        agent.greedy(7)
    with pytest.raises(ValueError, match="outside"):
        agent.greedy(1 << 70)
    with pytest.raises(TypeError, match="float"):
        agent.greedy(3.0)
    with pytest.raises(TypeError):
        agent.greedy(np.float64(3))
    with pytest.raises(ValueError, match="1 is outside"):
        agent.greedy(True)  # a bool is the int 1 here, as in a sequence


def test_multi_slot_spec_refuses_a_scalar_clearly():
    agent = rewardc.Agent(EXAMPLES / "fruit.rwd")
    with pytest.raises(TypeError, match="5 is a single integer, which only a spec of one slot"):
        agent.act(5)
    with pytest.raises(TypeError, match="22 slots"):
        agent.greedy(np.int64(5))


def test_copy_of_a_very_long_episode_starts_without_it():
    env = rewardc.Environment("fruit", EXAMPLES / "fruit.rwd", step_cap=1 << 21)
    env.reset(seed=1)
    step = env.step
    for _ in range(1 << 20):
        step(0)  # up: one column holds at most two fruits, so the episode never ends
    assert copy.deepcopy(env).render() == env.render()  # 2**20 steps: still carried
    step(0)
    clone = copy.deepcopy(env)
    with pytest.raises(RuntimeError, match="before reset"):
        clone.step(0)
    assert clone.reset()[0].tolist() == env.reset()[0].tolist()
