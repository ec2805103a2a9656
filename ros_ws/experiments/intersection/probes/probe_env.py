"""Shared by the learner probes (ppo_probe.py, dqn_probe.py, bc_warm_start.py, plan_bandit.py): the
simulator session as a gymnasium env with the baseline reward, the episode log they write, and
their greedy play on the held-out seeds, and open-loop plans ("hold SLOWER for k decisions, then
FASTER") played with their rewards. ``ROUTES=1`` (environment) turns the session's turn signals on
(``SimConfig.turn_signals``); a probe that changes road_sim_node.envs.KINEMATICS_OBSERVATION
otherwise (ppo_probe.py) imports this after doing so."""
import csv
import os
import time

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from road_policy_node.reward import RewardConfig, reward_terms
from road_sim_node.session import SimConfig, SimSession


class SessionEnv(gym.Env):
    """The intersection on the vector core. With ``pool`` > 0 every episode comes from the training
    pool (2000 seeds from 5) and the seed SB3 passes to the first reset is ignored; with 0 the
    caller names each episode's seed (held-out evaluation). ``EGO_ORIGIN`` (environment; default
    south, as the experiments) is the ego's arm: ``random`` draws it per episode. ``ROUTES=1`` adds
    every vehicle's destination direction (``cos_d``, ``sin_d``: the turn signals)."""

    def __init__(self, sim_seed: int, pool: int = 2000):
        self.session = SimSession(SimConfig(scenario="intersection", core="vector", seed=sim_seed, frame_every=0,
                                            seed_pool=pool, seed_pool_start=5, run_id="probe",
                                            ego_origin=os.environ.get("EGO_ORIGIN", "south"),
                                            turn_signals=os.environ.get("ROUTES") == "1"))
        first = self.session.reset(0, frame=False).observation
        self.rows, self.columns = np.asarray(first["observation"]).shape
        self.features = first["features"]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.rows * self.columns,), np.float32)
        self.action_space = gym.spaces.Discrete(self.session.action_count)
        self.reward = RewardConfig(mode="baseline")
        self.episode = 0

    def reset(self, *, seed=None, options=None):
        self.episode += 1
        episode_seed = seed if not self.session.config.seed_pool else None
        table = self.session.reset(self.episode, seed=episode_seed, frame=False).observation["observation"]
        return np.asarray(table, np.float32).ravel(), {}

    def step(self, action):
        o = self.session.step(int(action), frame=False).observation
        total = reward_terms(o["reward_terms"], o["outcome"], None, self.reward)["total"]
        return (np.asarray(o["observation"], np.float32).ravel(), float(total), bool(o["terminated"]),
                bool(o["truncated"]), {"outcome": o["outcome"]})


def play_plan(env: SessionEnv, observation, k: int) -> tuple[list, list, list, dict]:
    """Observations, actions, rewards and the last step's info of an episode that ``env`` has just
    reset to ``observation``, driven by "hold SLOWER for ``k`` decisions, then FASTER"."""
    names = env.session.action_names
    slower, faster = names.index("SLOWER"), names.index("FASTER")
    observations, actions, rewards = [], [], []
    while True:
        action = slower if len(actions) < k else faster
        observations.append(observation)
        actions.append(action)
        observation, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        if terminated or truncated:
            return observations, actions, rewards, info


def discounted_returns(rewards: list, gamma: float) -> list:
    """Each step's discounted return to the episode's end."""
    total, returns = 0.0, []
    for reward in reversed(rewards):
        total = reward + gamma * total
        returns.append(total)
    return returns[::-1]


def held_out_outcomes(env: SessionEnv, label: str, choose) -> dict:
    """Outcome counts of ``choose(observation) -> action`` on the held-out seeds 5000-5099 (``env``
    made with pool 0, so that each reset plays the seed it names); printed with ``label``."""
    counts = {}
    for episode_seed in range(5000, 5100):
        observation, _ = env.reset(seed=episode_seed)
        while True:
            observation, _, terminated, truncated, info = env.step(choose(observation))
            if terminated or truncated:
                counts[info["outcome"]] = counts.get(info["outcome"], 0) + 1
                break
    print(f"held-out seeds 5000-5099, {label}: {dict(sorted(counts.items()))}", flush=True)
    return counts


class EpisodeLog(BaseCallback):
    """OUT/episodes.csv (timesteps, outcome) and, every 8192 steps, the success over the last 20k."""

    def __init__(self, path, label: str):
        super().__init__()
        self.label = label
        self.file = open(path, "w", newline="")
        self.writer = csv.writer(self.file)
        self.writer.writerow(["timesteps", "outcome"])
        self.outcomes = []

    def _on_step(self):
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                self.writer.writerow([self.num_timesteps, info["outcome"]])
                self.outcomes.append((self.num_timesteps, info["outcome"] == "arrival"))
        if self.num_timesteps % 8192 == 0:
            self.file.flush()
            recent = [ok for t, ok in self.outcomes if t > self.num_timesteps - 20000]
            print(f"{time.strftime('%H:%M:%S')} {self.label} {self.num_timesteps} success(last 20k) "
                  f"{np.mean(recent):.3f} n={len(recent)}", flush=True)
        return True

    def _on_training_end(self):
        self.file.close()
