#!/usr/bin/env python3
"""The Python module's speed targets, measured in one run (bench/README.md).

1. A Python loop calling act/observe per step, Gymnasium style, on the built-in fruit world
   stepped from Python (env.step returns a new observation each step), and the same loop with
   the agent alone (observations precomputed), so that the agent's share is visible; then
   rewardc.train on examples/python's fruit world, written in Python, with its dict mapping.
2. rewardc.train on that Python fruit world against the same loop written by hand
   (begin_episode/observe, the same environment, observation mapping, settings and steps),
   interleaved: the cost of train's own loop (target: at most 1.1x).
3. 8 built-in fruit worlds through the vector path (rewardc.VectorEnvironment and C++
   lockstep training, when the build has them) against one through the Python loop of 1
   (target: at least 4x the steps per second).
4. The batch entry point, rewardc.train on a built-in Environment, against `rewardc run` on
   the same work: the same spec, settings, seed and steps, no evaluation episodes. Whole
   processes are timed for the command; for Python the agent's construction (spec analysis
   included) and the training, in a process that has imported the module.

Each measurement is repeated and the median reported; the ratios are of medians taken in
this one run. Usage: PYTHONPATH=build/python python3 bench/python_bench.py [--rewardc PATH]
[--steps N] [--batch-steps N] [--repeats K] [--vector-only] (item 3 alone, interleaved with the
Python loop)
"""

import argparse
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import rewardc

ROOT = pathlib.Path(__file__).resolve().parents[1]
FRUIT = ROOT / "examples" / "fruit.rwd"
HRA_STEPS_PER_SECOND = 4200  # HRA's tabular agent on this machine kind, measured with HRA's code


def python_loop(steps, seed):
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    env = rewardc.Environment("fruit", FRUIT)
    start = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    episode = 0
    for _ in range(steps):
        action = agent.act(obs)
        next_obs, _, terminated, truncated, _ = env.step(action)
        agent.observe(next_obs, terminated, truncated)
        obs = next_obs
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    return steps / (time.perf_counter() - start)


def agent_only_loop(steps, seed):
    """The agent's calls alone: a recorded trajectory replayed through act/observe."""
    env = rewardc.Environment("fruit", FRUIT)
    rng = np.random.default_rng(seed)
    record = []
    obs, _ = env.reset(seed=seed)
    for _ in range(min(steps, 20000)):
        next_obs, _, terminated, truncated, _ = env.step(int(rng.integers(4)))
        record.append((obs, next_obs, terminated, truncated))
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset(seed=seed + len(record))
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    start = time.perf_counter()
    done = 0
    while done < steps:
        for obs, next_obs, terminated, truncated in record:
            if not agent.in_episode:
                agent.begin_episode(obs)
            agent.observe(obs, agent.act(), next_obs, terminated, truncated)
            done += 1
            if done == steps:
                break
        agent.end_episode()
    return steps / (time.perf_counter() - start)


def python_environment(steps, seed):
    """rewardc.train on the example's fruit world written in Python, through its dict
    observation mapping: what a user's own environment costs."""
    sys.path.insert(0, str(ROOT / "examples" / "python"))
    from fruit_collection import OBSERVATION, FruitCollection
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    start = time.perf_counter()
    rewardc.train(FruitCollection(), agent, steps, observation=OBSERVATION, progress=False)
    return steps / (time.perf_counter() - start)


def _fruit_collection():
    sys.path.insert(0, str(ROOT / "examples" / "python"))
    from fruit_collection import FruitCollection
    return FruitCollection


def fruit_slots(o):
    """The example's dict observation as the spec's slots, by hand."""
    p = o["position"]
    return [p[0], p[1], *o["fruit"].tolist(), *o["eaten"].tolist()]


def hand_written(steps, seed):
    """The loop train makes, written by hand: reset, begin_episode, step, observe."""
    env = _fruit_collection()()
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    start = time.perf_counter()
    made = episode = 0
    while made < steps:
        obs, _ = env.reset(seed=seed + episode)
        episode += 1
        action = agent.begin_episode(fruit_slots(obs))
        while action is not None and made < steps:
            obs, reward, terminated, truncated, _ = env.step(action)
            action = agent.observe(fruit_slots(obs), terminated, truncated)
            made += 1
    agent.end_episode()
    return time.perf_counter() - start


def train_python_env(steps, seed):
    env = _fruit_collection()()
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    start = time.perf_counter()
    rewardc.train(env, agent, steps, observation=fruit_slots, progress=False)
    return time.perf_counter() - start


def vector_path(steps, seed, lanes=8):
    """rewardc.train on a built-in VectorEnvironment of `lanes` fruit worlds (C++ lockstep);
    None when the build has no vector path."""
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    if hasattr(rewardc, "VectorEnvironment") and hasattr(rewardc.Agent, "_train_vector"):
        venv = rewardc.VectorEnvironment("fruit", FRUIT, num_envs=lanes)
        start = time.perf_counter()
        rewardc.train(venv, agent, steps, progress=False)
    elif hasattr(rewardc.Agent, "_train_lanes"):
        # The same C++ lockstep loop on a list of built-in environments (a build with the
        # agent's lanes but without rewardc.VectorEnvironment).
        envs = [rewardc.Environment("fruit", FRUIT) for _ in range(lanes)]
        start = time.perf_counter()
        agent._train_lanes(envs, steps, seed, None, False)
    else:
        return None
    return agent.steps / (time.perf_counter() - start)


def batch(steps, seed):
    start = time.perf_counter()
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.1, seed=seed)
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, steps, progress=False)
    return time.perf_counter() - start, agent


def command(rewardc_path, steps, seed, save):
    start = time.perf_counter()
    subprocess.run([rewardc_path, "run", str(FRUIT), "--env", "fruit", "--steps", str(steps),
                    "--seed", str(seed), "--alpha", "1", "--epsilon", "0.1",
                    "--eval-episodes", "0", "--save", save, "-o", "/dev/null"], check=True)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rewardc", default=str(ROOT / "build" / "driver" / "rewardc"))
    parser.add_argument("--steps", type=int, default=300000, help="steps of the Python loops")
    parser.add_argument("--batch-steps", type=int, default=3000000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", default="/tmp", help="where the checkpoints are written")
    parser.add_argument("--vector-only", action="store_true",
                        help="only the vector path against the Python loop, interleaved")
    args = parser.parse_args()

    if args.vector_only:
        # The one ratio, quickly: each repetition runs both, so a slow moment hits both alike.
        vector, loop = [], []
        for _ in range(args.repeats):
            vector.append(vector_path(args.batch_steps, 1))
            loop.append(python_loop(args.steps, 1))
        if vector[0] is None:
            print("vector path: not in this build")
            return 1
        v, p = statistics.median(vector), statistics.median(loop)
        print(f"vector path, 8 built-in fruit worlds: {v:,.0f} steps/s; python loop of one: "
              f"{p:,.0f} steps/s; {v / p:.2f}x (target at least 4x)")
        return 0

    loop = [python_loop(args.steps, 1) for _ in range(args.repeats)]
    alone = [agent_only_loop(args.steps, 1) for _ in range(args.repeats)]
    own_env = [python_environment(args.steps // 10, 1) for _ in range(args.repeats)]
    by_hand, by_train = [], []
    for _ in range(args.repeats):  # interleaved, as below
        by_hand.append(hand_written(args.steps // 3, 1))
        by_train.append(train_python_env(args.steps // 3, 1))
    vector = [vector_path(args.batch_steps, 1) for _ in range(args.repeats)]
    py_times, cli_times = [], []
    out = pathlib.Path(args.out)
    for r in range(args.repeats):
        # Interleaved, so that a slow moment of the machine hits both alike.
        seconds, agent = batch(args.batch_steps, 2)
        py_times.append(seconds)
        agent.save(out / "python_bench.py.ckpt")
        cli_times.append(command(args.rewardc, args.batch_steps, 2, str(out / "python_bench.cli.ckpt")))
    same = (out / "python_bench.py.ckpt").read_bytes() == (out / "python_bench.cli.ckpt").read_bytes()

    loop_rate = statistics.median(loop)
    print(f"python loop, act/observe + built-in env.step: {loop_rate:,.0f} steps/s "
          f"({loop_rate / HRA_STEPS_PER_SECOND:.1f}x HRA's {HRA_STEPS_PER_SECOND:,}; target 200x)")
    print(f"python loop, act/observe alone:               {statistics.median(alone):,.0f} steps/s")
    print(f"rewardc.train, the example's Python fruit world: {statistics.median(own_env):,.0f} "
          "steps/s")
    hand, trained = statistics.median(by_hand), statistics.median(by_train)
    print(f"train on the Python fruit world / the loop by hand, {args.steps // 3:,} steps: "
          f"{trained:.3f} s / {hand:.3f} s = {trained / hand:.3f} (target at most 1.1; "
          f"Agent._observe_scored {'used' if hasattr(rewardc.Agent, '_observe_scored') else 'absent: two calls per step'})")
    if vector[0] is None:
        print("vector path, 8 built-in fruit worlds: not in this build (rewardc.VectorEnvironment,"
              " Agent._train_vector)")
    else:
        rate = statistics.median(vector)
        how = "VectorEnvironment" if hasattr(rewardc, "VectorEnvironment") and hasattr(
            rewardc.Agent, "_train_vector") else "Agent._train_lanes on 8 Environments"
        print(f"vector path ({how}), 8 built-in fruit worlds: {rate:,.0f} steps/s, "
              f"{rate / loop_rate:.2f}x the Python loop of one (target at least 4x)")
    py, cli = statistics.median(py_times), statistics.median(cli_times)
    print(f"batch, rewardc.train {args.batch_steps:,} steps: {py:.3f} s "
          f"({args.batch_steps / py:,.0f} steps/s)")
    print(f"rewardc run, same work:               {cli:.3f} s ({args.batch_steps / cli:,.0f} steps/s)")
    print(f"batch / rewardc run time: {py / cli:.3f} (target at most 1.2)")
    print(f"checkpoints identical: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
