"""Probe (not a product command): can reinforcement learning pick the wait per seed if it chooses a
whole plan at the first decision?

The supervised plan chooser (plan_choice.py) picks "hold SLOWER for k decisions, then FASTER" from
the first observation better than any fixed plan when it sees the turn signals. Step-by-step
policies do not (bc_warm_start.py, ppo_probe.py). Here PPO's action is the plan itself, an option
k = 0..MAX_HOLD taken at decision 0. Each of its episodes is one decision: the first observation of
a pool seed in, the plan played to the end, the episode's discounted return (baseline reward,
gamma 0.99) out. Greedy on the held-out seeds 5000-5099, it is compared with always FASTER, the
best single plan and the oracle.

    python plan_bandit.py DECISIONS SEED OUT
    env: ROUTES=1 observes every vehicle's destination direction (as plan_choice.py); MAX_HOLD
         (default 3); EGO_ORIGIN as probe_env.py
"""
import os
import sys
from pathlib import Path

decisions, seed, out = int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
MAX_HOLD, GAMMA = int(os.environ.get("MAX_HOLD", "3")), 0.99
out.mkdir(parents=True, exist_ok=True)

import road_sim_node.envs as envs  # noqa: E402  (the observation is chosen before any env exists)

if os.environ.get("ROUTES") == "1":
    envs.KINEMATICS_OBSERVATION["features"] = [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"]
    envs.KINEMATICS_OBSERVATION["observe_intentions"] = True

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from probe_env import EpisodeLog, SessionEnv  # noqa: E402
from road_policy_node.attention import policy_kwargs  # noqa: E402
from road_policy_node.train import learner_settings  # noqa: E402


class PlanEnv(gym.Env):
    """One decision per episode: which plan to play from this seed's first observation."""

    def __init__(self, sim_seed: int, pool: int):
        self.inner = SessionEnv(sim_seed, pool)
        self.rows, self.features = self.inner.rows, self.inner.features
        self.observation_space = self.inner.observation_space
        self.action_space = gym.spaces.Discrete(MAX_HOLD + 1)
        names = self.inner.session.action_names
        self.slower, self.faster = names.index("SLOWER"), names.index("FASTER")

    def reset(self, *, seed=None, options=None):
        return self.inner.reset(seed=seed)

    def step(self, k):
        total, discount, decision = 0.0, 1.0, 0
        while True:
            _, reward, terminated, truncated, info = self.inner.step(self.slower if decision < k else self.faster)
            total += discount * reward
            discount *= GAMMA
            decision += 1
            if terminated or truncated:
                return self.observation_space.sample() * 0, total, True, False, info


learner_settings()
train_env = PlanEnv(seed * 100, 2000)
print("plan bandit", train_env.features, f"holds 0..{MAX_HOLD}", flush=True)
model = PPO("MlpPolicy", DummyVecEnv([lambda: train_env]), n_steps=512, batch_size=64, n_epochs=10, gamma=GAMMA,
            learning_rate=3e-4, seed=seed, device="cpu", verbose=0,
            policy_kwargs=policy_kwargs("attention", [64, 64], train_env.rows, list(train_env.features), False))
model.learn(total_timesteps=decisions, callback=EpisodeLog(out / "episodes.csv", "plan bandit"))

held = PlanEnv(0, 0)
table = np.zeros((100, MAX_HOLD + 1), bool)  # arrives with hold k, per held-out seed
for row, episode_seed in enumerate(range(5000, 5100)):
    for k in range(MAX_HOLD + 1):
        held.reset(seed=episode_seed)
        table[row, k] = held.step(k)[4]["outcome"] == "arrival"
choices = []
for episode_seed in range(5000, 5100):
    observation, _ = held.reset(seed=episode_seed)
    choices.append(int(model.predict(observation, deterministic=True)[0]))
arrived = int(table[np.arange(100), choices].sum())
print(f"held-out seeds 5000-5099: always FASTER {int(table[:, 0].sum())}, per hold {table.sum(0).tolist()}, "
      f"oracle {int(table.any(1).sum())}; the bandit's greedy plan arrives {arrived} "
      f"(holds chosen {np.bincount(choices, minlength=MAX_HOLD + 1).tolist()})", flush=True)
