"""Probe (not a product command): the outcomes of one fixed plan on every seed: hold SLOWER or IDLE
for k decisions, then FASTER (road_policy_node.hindsight.run_plan), on the held-out seeds that
`road policy behaviour` and `road policy hindsight` use (5000 on).

    python constant_plans.py [EPISODES] [MAX_HOLD]
"""
import collections
import sys

from road_policy_node.hindsight import plan_actions, run_plan
from road_sim_node.session import SimConfig, SimSession

episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 100
max_hold = int(sys.argv[2]) if len(sys.argv) > 2 else 3
session = SimSession(SimConfig(scenario="intersection", core="vector", frame_every=0))
for hold, decisions in plan_actions(max_hold):
    outcomes = collections.Counter(run_plan(session, seed, hold, decisions) for seed in range(5000, 5000 + episodes))
    print(f"{hold} x{decisions}: {dict(sorted(outcomes.items()))}", flush=True)
