"""Probe (not a product command): does PPO keep a per-seed wait that it is given to start from?

Every learner tried at the intersection converges to "always FASTER". This probe checks whether the
fault lies in finding a better policy or in keeping one. It runs four stages:

1. Plays each plan "hold SLOWER for k decisions, then FASTER" (k = 0..3) on N seeds of the
   training pool (seed 5 on) and keeps each seed's shortest wait that arrives (as `road policy
   hindsight`; always FASTER where none does). The highest undiscounted return would not do: the
   step terms pay a longer episode more, so a later arrival can sum to more than an earlier one.
2. Behaviour-clones those plans' steps into the actor of an ego-attention PPO (the experiment's
   network and settings), and fits the critic to the same steps' discounted returns. A few % of
   the steps are SLOWER, and unweighted the clone is always FASTER again: the cross-entropy
   weighs each action by (steps / (2 * its steps)) ** BALANCE (1: the two weigh equally).
3. Acts greedily on the held-out seeds 5000-5099, next to always FASTER and the best plan with
   hindsight.
4. Fine-tunes with PPO on the pool for STEPS steps and acts greedily again.

It runs in process, without the graph or a judge: the session env of probe_env.py with the baseline
reward. It writes OUT/episodes.csv during fine-tuning.

    python bc_warm_start.py N STEPS SEED OUT
    env: BALANCE (default 1), the label weights' exponent; ROUTES=1 observes every vehicle's
         destination direction (cos_d, sin_d with observe_intentions, as plan_choice.py);
         CLOCK=1 adds a column with the ego's decisions so far in the episode (/ 10), so that a
         policy can tell how long it has waited; EGO_ORIGIN as probe_env.py
"""
import os
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from probe_env import EpisodeLog, SessionEnv, discounted_returns, held_out_outcomes, play_plan
from road_policy_node.attention import policy_kwargs
from road_policy_node.train import learner_settings

count, steps, seed, out = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])
MAX_HOLD, GAMMA, EPOCHS = 3, 0.99, 30
BALANCE = float(os.environ.get("BALANCE", "1"))
out.mkdir(parents=True, exist_ok=True)


class ClockedEnv(SessionEnv):
    """The session env with a last column holding the decisions taken so far in the episode / 10."""

    def __init__(self, *args):
        super().__init__(*args)
        self.features = [*self.features, "decision"]
        self.columns += 1
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (self.rows * self.columns,), np.float32)
        self.decision = 0

    def _clocked(self, flat):
        table = flat.reshape(self.rows, self.columns - 1)
        column = np.full((self.rows, 1), self.decision / 10, np.float32)
        return np.concatenate([table, column], axis=1).ravel()

    def reset(self, *, seed=None, options=None):
        observation, info = super().reset(seed=seed, options=options)
        self.decision = 0
        return self._clocked(observation), info

    def step(self, action):
        observation, reward, terminated, truncated, info = super().step(action)
        self.decision += 1
        return self._clocked(observation), reward, terminated, truncated, info


Env = ClockedEnv if os.environ.get("CLOCK") == "1" else SessionEnv
learner_settings()
torch.manual_seed(seed)
by_seed = Env(0, 0)  # pool 0: each reset names its seed
FASTER = by_seed.session.action_names.index("FASTER")
SLOWER = by_seed.session.action_names.index("SLOWER")


def play(episode_seed: int, k: int) -> tuple[list, list, list, str]:
    """Observations, actions, rewards and outcome of "hold SLOWER for k, then FASTER" on a seed."""
    observations, actions, rewards, info = play_plan(by_seed, by_seed.reset(seed=episode_seed)[0], k)
    return observations, actions, rewards, info["outcome"]


# 1. The shortest arriving wait per pool seed.
xs, acts, targets, chosen = [], [], [], np.zeros(MAX_HOLD + 1, int)
for index, episode_seed in enumerate(range(5, 5 + count)):
    for k in range(MAX_HOLD + 1):
        observations, actions, rewards, outcome = play(episode_seed, k)
        if outcome == "arrival":
            break
    else:
        k = 0
        observations, actions, rewards, outcome = play(episode_seed, 0)
    chosen[k] += 1
    xs += observations
    acts += actions
    targets += discounted_returns(rewards, GAMMA)
    if index % 500 == 499:
        print(f"  {index + 1}/{count} pool seeds played", flush=True)
print(f"pool: shortest arriving wait, holds k=0..{MAX_HOLD}: {chosen.tolist()}; {len(xs)} steps to clone", flush=True)

# 2. Clone the actor, fit the critic.
train_env = Env(seed * 100, 2000)
model = PPO("MlpPolicy", DummyVecEnv([lambda: train_env]), n_steps=4096, batch_size=64, n_epochs=10, gamma=GAMMA,
            learning_rate=3e-4, seed=seed, device="cpu", verbose=0,
            policy_kwargs=policy_kwargs("attention", [64, 64], train_env.rows, list(train_env.features), False))
x, a, g = (torch.as_tensor(np.asarray(v), dtype=dtype) for v, dtype in
           ((xs, torch.float32), (acts, torch.long), (targets, torch.float32)))
optimiser = torch.optim.Adam(model.policy.parameters(), 1e-3)
label_counts = torch.bincount(a, minlength=train_env.action_space.n).float()
label_weight = torch.where(label_counts > 0, (len(a) / (2 * label_counts.clamp(min=1))) ** BALANCE,
                           torch.zeros_like(label_counts))
for epoch in range(EPOCHS):
    order, losses, hits = torch.randperm(len(x)), [], 0
    for start in range(0, len(x), 256):
        batch = order[start:start + 256]
        values, log_prob, _ = model.policy.evaluate_actions(x[batch], a[batch])
        weight = label_weight[a[batch]]
        critic = torch.nn.functional.mse_loss(values.flatten(), g[batch])
        loss = -(weight * log_prob).sum() / weight.sum() + 0.5 * critic
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        losses.append(float(loss.detach()))
        with torch.no_grad():
            hits += int((model.policy.get_distribution(x[batch]).distribution.probs.argmax(1) == a[batch]).sum())
    if epoch % 10 == 9:
        print(f"clone epoch {epoch + 1}: loss {np.mean(losses):.3f}, greedy matches the plan on "
              f"{hits / len(x):.1%} of the steps (SLOWER labels {float((a == SLOWER).float().mean()):.1%})", flush=True)


# 3-4. Greedy on the held-out seeds, before and after fine-tuning.
def greedy(observation):
    return int(model.predict(observation, deterministic=True)[0])


held_out_outcomes(by_seed, "always FASTER", lambda observation: FASTER)
oracle = sum(any(play(s, k)[3] == "arrival" for k in range(MAX_HOLD + 1)) for s in range(5000, 5100))
print(f"held-out seeds 5000-5099, some plan k=0..{MAX_HOLD} arrives (hindsight): {oracle}/100", flush=True)
held_out_outcomes(by_seed, "cloned, greedy", greedy)
model.learn(total_timesteps=steps, callback=EpisodeLog(out / "episodes.csv", "fine-tune"))
held_out_outcomes(by_seed, f"cloned then PPO {model.num_timesteps} steps, greedy", greedy)
