"""Probe (not a product command): can the ego-attention network choose *when to go* from its first
observation, if it is taught with hindsight instead of by reinforcement?

For N seeds of `road experiment`'s training pool (seed 5 on) and the 100 held-out seeds 5000-5099,
plays each plan "hold SLOWER for k decisions, then FASTER" (k = 0..MAX_HOLD; k = 0 is always
FASTER; road_policy_node.hindsight.run_plan) and records which arrive. Fits the extractor plus a
head to predict, from the observation at decision 0 (today's observation), each plan's arrival
(one logistic output per plan) on the pool seeds. On the held-out seeds the chosen plan is the one
predicted most likely to arrive; prints its arrivals beside always FASTER, the best single plan
and the oracle (some plan arrives).

    python plan_choice.py N [MAX_HOLD]
    env: ROUTES=1 observes every vehicle's destination direction (cos_d, sin_d with
         observe_intentions, as crash_predictability.py)
"""
import os
import sys

import gymnasium as gym
import numpy as np
import torch

from road_policy_node.attention import EgoAttentionExtractor
from road_policy_node.hindsight import run_plan
from road_sim_node.session import SimConfig, SimSession

count = int(sys.argv[1])
max_hold = int(sys.argv[2]) if len(sys.argv) > 2 else 3
session = SimSession(SimConfig(scenario="intersection", core="vector", frame_every=0,
                               turn_signals=os.environ.get("ROUTES") == "1"))


features: list = []


def outcomes(seeds):
    tables, arrivals = [], []
    for index, seed in enumerate(seeds):
        first = session.reset(0, seed, frame=False).observation
        features[:] = first["features"]
        tables.append(np.asarray(first["observation"], np.float32).ravel())
        arrivals.append([run_plan(session, seed, "SLOWER", k) == "arrival" for k in range(max_hold + 1)])
        if index % 250 == 249:
            print(f"  {index + 1}/{len(seeds)} seeds played", flush=True)
    return torch.as_tensor(np.stack(tables)), torch.as_tensor(np.array(arrivals, np.float32))


x, y = outcomes(range(5, 5 + count))
held_x, held_y = outcomes(range(5000, 5100))
print(f"pool: arrival rate per hold k=0..{max_hold}: {np.round(y.mean(0).numpy(), 3)}; "
      f"some plan arrives {float(y.max(1).values.mean()):.3f}", flush=True)
print(f"held-out: per plan {held_y.sum(0).int().tolist()} of 100; oracle {int(held_y.max(1).values.sum())}", flush=True)
torch.manual_seed(0)
space = gym.spaces.Box(-np.inf, np.inf, (x.shape[1],), np.float32)
net = torch.nn.Sequential(EgoAttentionExtractor(space, 15, features), torch.nn.Linear(64, 64), torch.nn.ReLU(),
                          torch.nn.Linear(64, max_hold + 1))
optimiser = torch.optim.Adam(net.parameters(), 1e-3, weight_decay=1e-4)
for epoch in range(200):
    order = torch.randperm(count)
    for start in range(0, count, 64):
        batch = order[start:start + 64]
        optimiser.zero_grad()
        torch.nn.functional.binary_cross_entropy_with_logits(net(x[batch]), y[batch]).backward()
        optimiser.step()
    if epoch % 20 == 19:
        with torch.no_grad():
            choice = net(held_x).argmax(1)
        arrived = int(held_y[torch.arange(len(choice)), choice].sum())
        waits = np.bincount(choice.numpy(), minlength=max_hold + 1).tolist()
        print(f"epoch {epoch + 1}: held-out arrivals with the predicted plan {arrived}/100 (holds chosen {waits})",
              flush=True)
