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
         ROUTES=1 (observe every vehicle's destination direction, as plan_choice.py),
         EGO_ORIGIN=random (the ego on any arm, as `road experiment --ego-origin random`)
"""
import os
import sys
from pathlib import Path

from stable_baselines3 import DQN

from probe_env import EpisodeLog, SessionEnv, held_out_outcomes
from road_policy_node.attention import EgoAttentionExtractor
from road_policy_node.train import learner_settings

steps, seed, out = int(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
GAMMA, LR = float(os.environ.get("GAMMA", "0.95")), float(os.environ.get("LR", "5e-4"))
BUFFER, TARGET, EXPLORE = int(os.environ.get("BUFFER", "15000")), int(os.environ.get("TARGET", "512")), int(os.environ.get("EXPLORE", "6000"))
out.mkdir(parents=True, exist_ok=True)


learner_settings()
env = SessionEnv(seed * 100, 2000)
print(f"DQN gamma {GAMMA} lr {LR} buffer {BUFFER} target {TARGET} explore {EXPLORE}", env.features, flush=True)
model = DQN("MlpPolicy", env, learning_rate=LR, buffer_size=BUFFER, learning_starts=1000, batch_size=64,
            gamma=GAMMA, train_freq=1, gradient_steps=1, target_update_interval=TARGET,
            exploration_fraction=EXPLORE / steps, exploration_final_eps=0.05, seed=seed, device="cpu", verbose=0,
            policy_kwargs={"net_arch": [64, 64], "features_extractor_class": EgoAttentionExtractor,
                           "features_extractor_kwargs": {"vehicles": env.rows, "features": list(env.features)}})
model.learn(total_timesteps=steps, callback=EpisodeLog(out / "episodes.csv", "dqn"))
model.save(out / "dqn.zip")

held_out = SessionEnv(0, 0)
FASTER = held_out.session.action_names.index("FASTER")
held_out_outcomes(held_out, "greedy", lambda observation: model.predict(observation, deterministic=True)[0])
held_out_outcomes(held_out, "always FASTER", lambda observation: FASTER)
