"""Probe (not a product command): does PPO at the intersection get past "always FASTER" when it can
see routes, or with more updates per sample?

In-process, no graph and no judge: the simulator session on the vector core, the baseline reward
(road_policy_node.reward, crash -20 whatever the fault), the training pool of `road experiment`
(2000 seeds from 5), ego-attention PPO with the experiment's settings except where the
environment variables below change them. Writes OUT/episodes.csv (timesteps, outcome) and prints
the success over the last 20k steps every 8192 steps.

    python ppo_probe.py {kinematics|ego-route|routes} STEPS SEED OUT
    env: NSTEPS (rollout, default 4096), LR (default 3e-4), ENT (entropy coefficient, default 0)

kinematics: today's observation (presence, x, y, vx, vy, cos_h, sin_h); ego-route: + the ego's own
destination direction (cos_d, sin_d); routes: + every vehicle's (highway-env's observe_intentions:
the turn signals the law asks drivers to give).
"""
import csv
import os
import sys
import time
from pathlib import Path

variant, steps, seed, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])
NSTEPS, LR, ENT = int(os.environ.get("NSTEPS", "4096")), float(os.environ.get("LR", "3e-4")), float(os.environ.get("ENT", "0"))
out.mkdir(parents=True, exist_ok=True)

import road_sim_node.envs as envs  # noqa: E402  (the observation is chosen before any env exists)

if variant in ("ego-route", "routes"):
    envs.KINEMATICS_OBSERVATION["features"] = [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"]
    envs.KINEMATICS_OBSERVATION["observe_intentions"] = variant == "routes"

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from road_policy_node.attention import policy_kwargs  # noqa: E402
from road_policy_node.reward import RewardConfig, reward_terms  # noqa: E402
from road_policy_node.train import learner_settings  # noqa: E402
from road_sim_node.session import SimConfig, SimSession  # noqa: E402


class SessionEnv(gym.Env):
    def __init__(self):
        self.session = SimSession(SimConfig(scenario="intersection", core="vector", seed=seed * 100, frame_every=0,
                                            seed_pool=2000, seed_pool_start=5, run_id="probe"))
        first = self.session.reset(0, frame=False).observation
        self.rows, self.columns = np.asarray(first["observation"]).shape
        self.features = first["features"]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.rows * self.columns,), np.float32)
        self.action_space = gym.spaces.Discrete(self.session.action_count)
        self.reward = RewardConfig(mode="baseline")
        self.episode = 0

    def reset(self, *, seed=None, options=None):
        self.episode += 1
        table = self.session.reset(self.episode, frame=False).observation["observation"]
        return np.asarray(table, np.float32).ravel(), {}

    def step(self, action):
        o = self.session.step(int(action), frame=False).observation
        total = reward_terms(o["reward_terms"], o["outcome"], None, self.reward)["total"]
        return (np.asarray(o["observation"], np.float32).ravel(), float(total), bool(o["terminated"]),
                bool(o["truncated"]), {"outcome": o["outcome"]})


learner_settings()
env = SessionEnv()
print(variant, env.features, f"n_steps {NSTEPS} lr {LR} ent {ENT}", flush=True)
model = PPO("MlpPolicy", DummyVecEnv([lambda: env]), n_steps=NSTEPS, batch_size=64, n_epochs=10, gamma=0.99,
            learning_rate=LR, ent_coef=ENT, seed=seed, device="cpu", verbose=0,
            policy_kwargs=policy_kwargs("attention", [64, 64], env.rows, list(env.features), False))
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
            print(f"{time.strftime('%H:%M:%S')} {variant} {self.num_timesteps} success(last 20k) "
                  f"{np.mean(recent):.3f} n={len(recent)}", flush=True)
        return True


model.learn(total_timesteps=steps, callback=Log())
log.close()
