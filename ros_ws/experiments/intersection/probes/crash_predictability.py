"""Probe (not a product command): is an always-FASTER crash at the intersection foreseeable from
the ego's first observation?

Plays always-FASTER on N seeds of `road experiment`'s training pool (seed 5 on, vector core) with
the routes observation (every vehicle's destination direction), labels each seed by its outcome
(crash or not), and fits the ego-attention extractor plus a small head to predict the crash from
the observation at decision 0, on 80 % of the seeds; prints the held-out AUC (the last epoch's and
the best of the evaluated epochs, the latter chosen on the held-out seeds, so optimistic).

    python crash_predictability.py N
"""
import sys

import numpy as np
import torch

import road_sim_node.envs as envs

envs.KINEMATICS_OBSERVATION["features"] = [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"]
envs.KINEMATICS_OBSERVATION["observe_intentions"] = True

import gymnasium as gym  # noqa: E402

from road_policy_node.attention import EgoAttentionExtractor  # noqa: E402
from road_sim_node.session import SimConfig, SimSession  # noqa: E402

count = int(sys.argv[1])
session = SimSession(SimConfig(scenario="intersection", core="vector", frame_every=0))
faster = None
first_tables, crashed = [], []
for seed in range(5, 5 + count):
    result = session.reset(0, seed, frame=False)
    faster = result.observation["action_names"].index("FASTER")
    first_tables.append(np.asarray(result.observation["observation"], np.float32).ravel())
    while result.episode_end is None:
        result = session.step(faster, frame=False)
    crashed.append(result.episode_end["outcome"] == "crash")
x, y = torch.as_tensor(np.stack(first_tables)), torch.as_tensor(np.array(crashed, np.float32))
print(f"always FASTER crashes on {y.mean():.3f} of {count} seeds", flush=True)
torch.manual_seed(0)
features = list(envs.KINEMATICS_OBSERVATION["features"])
space = gym.spaces.Box(-np.inf, np.inf, (x.shape[1],), np.float32)
net = torch.nn.Sequential(EgoAttentionExtractor(space, 15, features), torch.nn.Linear(64, 64), torch.nn.ReLU(),
                          torch.nn.Linear(64, 1))
optimiser = torch.optim.Adam(net.parameters(), 1e-3, weight_decay=1e-4)
split = int(0.8 * count)
best = auc = 0.0
for epoch in range(150):
    order = torch.randperm(split)
    for start in range(0, split, 64):
        batch = order[start:start + 64]
        optimiser.zero_grad()
        torch.nn.functional.binary_cross_entropy_with_logits(net(x[batch]).squeeze(-1), y[batch]).backward()
        optimiser.step()
    if epoch % 10 == 9:
        with torch.no_grad():
            scores = net(x[split:]).squeeze(-1).numpy()
        held = y[split:].numpy()
        positive, negative = scores[held == 1], scores[held == 0]
        auc = float((positive[:, None] > negative[None, :]).mean() + 0.5 * (positive[:, None] == negative[None, :]).mean())
        best = max(best, auc)
print(f"decision 0: held-out AUC last {auc:.3f}, best {best:.3f} ({count - split} seeds)")
