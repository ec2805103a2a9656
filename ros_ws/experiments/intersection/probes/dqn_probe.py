"""Probe (not a product command): does a value-based learner that reuses its samples (DQN with the
same ego-attention network, as Leurent & Mercat trained it) get past "always FASTER" at the
intersection, where PPO plateaus?

In-process, no graph and no judge, like ppo_probe.py: the simulator session on the vector core,
the baseline reward, the training pool of `road experiment` (2000 seeds from 5), today's
observation. Writes OUT/episodes.csv (timesteps, outcome), prints the success over the last 20k
steps every 8192 steps, and at the end evaluates the greedy policy on held-out seeds 5000-5099
(the experiment's evaluation seeds), printing arrivals and crashes there.

    python dqn_probe.py STEPS SEED OUT
    env: GAMMA (default 0.95, rl-agents' intersection setting), LR (5e-4), BUFFER (15000),
         TARGET (target update interval, 512), EXPLORE (steps of epsilon decay, 6000),
         ROUTES=1 (observe every vehicle's destination direction, as plan_choice.py)
"""
import csv
import os
import sys
import time
from pathlib import Path

steps, seed, out = int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
GAMMA, LR = float(os.environ.get("GAMMA", "0.95")), float(os.environ.get("LR", "5e-4"))
BUFFER, TARGET, EXPLORE = int(os.environ.get("BUFFER", "15000")), int(os.environ.get("TARGET", "512")), int(os.environ.get("EXPLORE", "6000"))
out.mkdir(parents=True, exist_ok=True)

import road_sim_node.envs as envs  # noqa: E402  (the observation is chosen before any env exists)

if os.environ.get("ROUTES") == "1":
    envs.KINEMATICS_OBSERVATION["features"] = [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"]
    envs.KINEMATICS_OBSERVATION["observe_intentions"] = True

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3 import DQN  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402

from road_policy_node.attention import EgoAttentionExtractor  # noqa: E402
from road_policy_node.reward import RewardConfig, reward_terms  # noqa: E402
from road_policy_node.train import learner_settings  # noqa: E402
from road_sim_node.session import SimConfig, SimSession  # noqa: E402


class SessionEnv(gym.Env):
    def __init__(self, sim_seed: int, pool: int):
        self.session = SimSession(SimConfig(scenario="intersection", core="vector", seed=sim_seed, frame_every=0,
                                            seed_pool=pool, seed_pool_start=5, run_id="probe"))
        first = self.session.reset(0, frame=False).observation
        self.rows, self.columns = np.asarray(first["observation"]).shape
        self.features = first["features"]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.rows * self.columns,), np.float32)
        self.action_space = gym.spaces.Discrete(self.session.action_count)
        self.reward = RewardConfig(mode="baseline")
        self.episode = 0

    def reset(self, *, seed=None, options=None):
        self.episode += 1
        # Training draws from the pool (SB3 seeds the first reset with the learner's seed: ignored);
        # the held-out evaluation names its seeds.
        episode_seed = seed if not self.session.config.seed_pool else None
        table = self.session.reset(self.episode, seed=episode_seed, frame=False).observation["observation"]
        return np.asarray(table, np.float32).ravel(), {}

    def step(self, action):
        o = self.session.step(int(action), frame=False).observation
        total = reward_terms(o["reward_terms"], o["outcome"], None, self.reward)["total"]
        return (np.asarray(o["observation"], np.float32).ravel(), float(total), bool(o["terminated"]),
                bool(o["truncated"]), {"outcome": o["outcome"]})


learner_settings()
env = SessionEnv(seed * 100, 2000)
print(f"DQN gamma {GAMMA} lr {LR} buffer {BUFFER} target {TARGET} explore {EXPLORE}", env.features, flush=True)
model = DQN("MlpPolicy", env, learning_rate=LR, buffer_size=BUFFER, learning_starts=1000, batch_size=64,
            gamma=GAMMA, train_freq=1, gradient_steps=1, target_update_interval=TARGET,
            exploration_fraction=EXPLORE / steps, exploration_final_eps=0.05, seed=seed, device="cpu", verbose=0,
            policy_kwargs={"net_arch": [64, 64], "features_extractor_class": EgoAttentionExtractor,
                           "features_extractor_kwargs": {"vehicles": env.rows, "features": list(env.features)}})
log = (out / "episodes.csv").open("w", newline="")
writer = csv.writer(log)
writer.writerow(["timesteps", "outcome"])
outcomes = []


class Log(BaseCallback):
    def _on_step(self):
        for done, info in zip(self.locals["dones"], self.locals["infos"]):
            if done:
                writer.writerow([self.num_timesteps, info["outcome"]])
                outcomes.append((self.num_timesteps, info["outcome"] == "arrival"))
        if self.num_timesteps % 8192 == 0:
            log.flush()
            recent = [ok for t, ok in outcomes if t > self.num_timesteps - 20000]
            print(f"{time.strftime('%H:%M:%S')} dqn {self.num_timesteps} success(last 20k) "
                  f"{np.mean(recent):.3f} n={len(recent)}", flush=True)
        return True


model.learn(total_timesteps=steps, callback=Log())
log.close()
model.save(out / "dqn.zip")

held_out = SessionEnv(0, 0)
counts = {}
for episode_seed in range(5000, 5100):
    observation, _ = held_out.reset(seed=episode_seed)
    while True:
        action, _ = model.predict(observation, deterministic=True)
        observation, _, terminated, truncated, info = held_out.step(action)
        if terminated or truncated:
            counts[info["outcome"]] = counts.get(info["outcome"], 0) + 1
            break
print("held-out seeds 5000-5099, greedy:", counts, flush=True)
