"""Probe (not a product command): can reinforcement learning pick the wait per seed if it chooses a
whole plan at the first decision?

The supervised plan chooser (plan_choice.py) picks "hold SLOWER for k decisions, then FASTER" from
the first observation better than any fixed plan when it sees the turn signals. Step-by-step
policies do not (bc_warm_start.py, ppo_probe.py). Here PPO's action is the plan itself, an option
k = 0..MAX_HOLD taken at decision 0. Each of its episodes is one decision: the first observation of
a pool seed in, the plan played to the end, the episode's discounted return (baseline reward,
gamma 0.99) out. Greedy on the held-out seeds 5000-5099, it is compared with always FASTER, the
best single plan and the oracle.

With WARM=N the actor starts from a supervised fit instead (as plan_choice.py's chooser). On N pool
seeds every plan is played; the actor is fit to the arriving plans (uniform over them, or over all
plans where none arrives) and the critic to that mix's return. Then PPO fine-tunes it, so the probe
asks whether reinforcement keeps a chooser that already beats always FASTER.

    python plan_bandit.py DECISIONS SEED OUT
    env: ROUTES=1 observes every vehicle's destination direction (as plan_choice.py); MAX_HOLD
         (default 3); WARM (pool seeds for the supervised start, default 0: none); EGO_ORIGIN as
         probe_env.py
"""
import os
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from probe_env import EpisodeLog, SessionEnv, discounted_returns, play_plan
from road_policy_node.attention import policy_kwargs
from road_policy_node.train import learner_settings

decisions, seed, out = int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
MAX_HOLD, GAMMA, WARM = int(os.environ.get("MAX_HOLD", "3")), 0.99, int(os.environ.get("WARM", "0"))
out.mkdir(parents=True, exist_ok=True)


class PlanEnv(gym.Env):
    """One decision per episode: which plan to play from this seed's first observation."""

    def __init__(self, sim_seed: int, pool: int):
        self.inner = SessionEnv(sim_seed, pool)
        self.rows, self.features = self.inner.rows, self.inner.features
        self.observation_space = self.inner.observation_space
        self.action_space = gym.spaces.Discrete(MAX_HOLD + 1)

    def reset(self, *, seed=None, options=None):
        observation, info = self.inner.reset(seed=seed)
        self.first_observation = observation
        return observation, info

    def step(self, k):
        _, _, rewards, info = play_plan(self.inner, self.first_observation, int(k))
        return (np.zeros(self.observation_space.shape, np.float32), discounted_returns(rewards, GAMMA)[0], True, False,
                info)


learner_settings()
train_env = PlanEnv(seed * 100, 2000)
print("plan bandit", train_env.features, f"holds 0..{MAX_HOLD}", flush=True)
model = PPO("MlpPolicy", DummyVecEnv([lambda: train_env]), n_steps=512, batch_size=64, n_epochs=10, gamma=GAMMA,
            learning_rate=3e-4, seed=seed, device="cpu", verbose=0,
            policy_kwargs=policy_kwargs("attention", [64, 64], train_env.rows, list(train_env.features), False))
held = PlanEnv(0, 0)


def every_plan(seeds) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """First observations, arrivals (seed x hold) and returns of every plan on ``seeds``."""
    observations, arrivals, returns = [], [], []
    for episode_seed in seeds:
        observations.append(held.reset(seed=episode_seed)[0])
        row_arrivals, row_returns = [], []
        for k in range(MAX_HOLD + 1):
            held.reset(seed=episode_seed)
            _, total, _, _, info = held.step(k)
            row_arrivals.append(info["outcome"] == "arrival")
            row_returns.append(total)
        arrivals.append(row_arrivals)
        returns.append(row_returns)
    return np.asarray(observations, np.float32), np.asarray(arrivals, bool), np.asarray(returns, np.float32)


first, table, _ = every_plan(range(5000, 5100))


def report(label: str) -> None:
    choices = model.predict(first, deterministic=True)[0].astype(int)
    chosen = table[np.arange(100), choices]
    gained, lost = int((chosen & ~table[:, 0]).sum()), int((~chosen & table[:, 0]).sum())
    print(f"held-out seeds 5000-5099: always FASTER {int(table[:, 0].sum())}, per hold {table.sum(0).tolist()}, "
          f"oracle {int(table.any(1).sum())}; {label}: greedy plan arrives {int(chosen.sum())} "
          f"(holds chosen {np.bincount(choices, minlength=MAX_HOLD + 1).tolist()}; against always FASTER "
          f"{gained} seeds gained, {lost} lost)", flush=True)


if WARM:
    x, arrivals, returns = every_plan(range(5, 5 + WARM))
    target = np.where(arrivals.any(1, keepdims=True), arrivals, True).astype(np.float32)
    target /= target.sum(1, keepdims=True)
    x, target, value = torch.as_tensor(x), torch.as_tensor(target), torch.as_tensor((target * returns).sum(1))
    optimiser = torch.optim.Adam(model.policy.parameters(), 1e-3)
    for epoch in range(60):
        for batch in torch.randperm(len(x)).split(64):
            pi_features, vf_features = model.policy.extract_features(x[batch])  # separate extractors
            latent_pi = model.policy.mlp_extractor.forward_actor(pi_features)
            latent_vf = model.policy.mlp_extractor.forward_critic(vf_features)
            log_probs = torch.log_softmax(model.policy.action_net(latent_pi), dim=1)
            loss = -(target[batch] * log_probs).sum(1).mean() + 0.5 * torch.nn.functional.mse_loss(
                model.policy.value_net(latent_vf).flatten(), value[batch])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
        if epoch % 20 == 19:
            report(f"supervised start, epoch {epoch + 1}")
model.learn(total_timesteps=decisions, callback=EpisodeLog(out / "episodes.csv", "plan bandit"))
report(f"after PPO, {model.num_timesteps} decisions")
model.save(out / "plan_bandit.zip")
