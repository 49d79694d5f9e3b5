"""Fruit collection in plain Python, learned by the modular agent of examples/fruit.rwd.

The environment below is written in Python with Gymnasium's signatures (reset/step), without
importing Gymnasium. Its rules are those of the built-in fruit world (docs/environments.md,
"Fruit collection"): a 10 x 10 grid, ten possible fruit cells, five of them holding a fruit in
each episode, a start off the fruit cells, moves up/down/left/right, 1 per fruit eaten, the
episode terminated when every placed fruit is eaten and truncated after 300 steps. Its
random placement is numpy's, not the C++ world's, so the same seed gives other episodes.

Its observations are a dict, not the spec's slots, so the script shows an observation
mapping: each sensor of the spec (x, y, present, eaten) read from the dict.

Run from the top of the tree (docs/python.md):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/fruit_collection.py
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

import rewardc

SPEC = pathlib.Path(__file__).resolve().parent.parent / "fruit.rwd"


class Discrete:
    """The part of Gymnasium's Discrete space that rewardc reads: `n`."""

    def __init__(self, n: int):
        self.n = n


class FruitCollection:
    """Fruit collection "mini" (van Seijen et al. 2017), with Gymnasium's reset/step.

    Observation: {"position": (x, y), "fruit": 10 bools (placed this episode),
    "eaten": 10 bools}. Actions: 0 up (y + 1), 1 down (y - 1), 2 left (x - 1),
    3 right (x + 1); a move off the grid leaves the agent where it is.
    """

    SIZE = 10
    # Fruit i can only be at FRUIT_CELLS[i], as (x, y): runtime/include/rewardc/fruit.hpp.
    FRUIT_CELLS = ((0, 0), (0, 9), (1, 2), (3, 6), (4, 4),
                   (5, 7), (6, 2), (7, 7), (8, 8), (9, 0))
    MOVES = ((0, 1), (0, -1), (-1, 0), (1, 0))  # up, down, left, right

    def __init__(self, fruits_present: int = 5, step_cap: int = 300):
        self.fruits_present = fruits_present
        self.step_cap = step_cap
        self.action_space = Discrete(4)
        self._fruit_at = {cell: i for i, cell in enumerate(self.FRUIT_CELLS)}
        # The 90 cells that never hold a fruit, in row order (y, then x).
        self._free = [(x, y) for y in range(self.SIZE) for x in range(self.SIZE)
                      if (x, y) not in self._fruit_at]
        self._rng = np.random.default_rng()
        self._started = False

    def reset(self, seed=None, options=None):
        """Starts an episode: `fruits_present` fruits placed at random, a random start off the
        fruit cells. `options` may force them: {"fruit": 10 bools, "position": (x, y)}."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        fruit = options.get("fruit")
        if fruit is None:
            fruit = np.zeros(len(self.FRUIT_CELLS), dtype=bool)
            fruit[self._rng.choice(len(self.FRUIT_CELLS), self.fruits_present,
                                   replace=False)] = True
        self._present = np.array(fruit, dtype=bool)
        self._eaten = np.zeros(len(self.FRUIT_CELLS), dtype=bool)
        position = options.get("position")
        if position is None:
            position = self._free[int(self._rng.integers(len(self._free)))]
        self._position = (int(position[0]), int(position[1]))
        self._steps = 0
        self._started = True
        return self._observation(), {}

    def step(self, action):
        if not self._started:
            raise RuntimeError("step() before reset(), or after the episode ended")
        dx, dy = self.MOVES[int(action)]
        x, y = self._position
        if 0 <= x + dx < self.SIZE and 0 <= y + dy < self.SIZE:
            self._position = (x + dx, y + dy)
        self._steps += 1
        reward = 0.0
        i = self._fruit_at.get(self._position)
        if i is not None and self._present[i] and not self._eaten[i]:
            self._eaten[i] = True
            reward = 1.0
        terminated = bool(self._eaten.sum() == self._present.sum())
        truncated = not terminated and self._steps >= self.step_cap
        if terminated or truncated:
            self._started = False
        return self._observation(), reward, terminated, truncated, {}

    def _observation(self):
        return {"position": self._position, "fruit": self._present.copy(),
                "eaten": self._eaten.copy()}


# The spec's sensors from the environment's dict (rewardc.GymAdapter): a callable of the
# observation, or the key whose value holds the sensor's slots.
OBSERVATION = {
    "x": lambda o: o["position"][0],
    "y": lambda o: o["position"][1],
    "present": "fruit",
    "eaten": "eaten",
}


def greedy_episodes(env, agent, episodes: int, seed: int):
    """Greedy episodes (learning nothing), each reset with seed, seed + 1, ...:
    (fruits eaten, steps) for each."""
    adapter = rewardc.GymAdapter(env, agent, observation=OBSERVATION)
    results = []
    for episode in range(episodes):
        obs, _ = adapter.reset(seed=seed + episode)
        eaten, steps = 0, 0
        while True:
            obs, reward, terminated, truncated, _ = adapter.step(agent.greedy(obs))
            eaten += int(reward)
            steps += 1
            if terminated or truncated:
                break
        results.append((eaten, steps))
    return results


def show(label: str, results, fruits_present: int) -> float:
    eaten = [e for e, _ in results]
    steps = [s for _, s in results]
    print(f"{label}: {np.mean(eaten):.2f} of {fruits_present} fruits in {np.mean(steps):.1f} "
          f"steps per episode ({len(results)} greedy episodes)")
    print("  " + "  ".join(f"{e}/{s}" for e, s in results) + "   (fruits/steps)")
    return float(np.mean(eaten))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100000, help="training steps (100000)")
    parser.add_argument("--seed", type=int, default=1, help="agent and environment seed (1)")
    parser.add_argument("--episodes", type=int, default=10,
                        help="greedy episodes before and after training (10)")
    args = parser.parse_args(argv)

    env = FruitCollection()
    agent = rewardc.Agent(SPEC, alpha=1, epsilon=0.3, seed=args.seed)
    print(f"{agent.task}: {len(agent.modules)} modules ({', '.join(agent.modules)}), "
          f"{agent.table_entries} table entries; arbiter {agent.arbiter}, learner "
          f"{agent.learner}")

    eval_seed = 1_000_000  # evaluation episodes apart from the training ones
    before = show("before training", greedy_episodes(env, agent, args.episodes, eval_seed),
                  env.fruits_present)
    result = rewardc.train(env, agent, args.steps, observation=OBSERVATION, seed=args.seed)
    episodes = result["episodes"]
    tail = result["returns"][-max(1, episodes // 10):] if episodes else [0.0]
    print(f"trained {result['steps']} steps, {episodes} episodes; last tenth: "
          f"{np.mean(tail):.2f} fruits per episode")
    after = show("after training", greedy_episodes(env, agent, args.episodes, eval_seed),
                 env.fruits_present)
    print(f"greedy fruits per episode: {before:.2f} before, {after:.2f} after")
    return 0


if __name__ == "__main__":
    sys.exit(main())
