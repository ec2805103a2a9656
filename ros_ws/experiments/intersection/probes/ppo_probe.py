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
import os
import sys
from pathlib import Path

variant, steps, seed, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), Path(sys.argv[4])
NSTEPS, LR, ENT = int(os.environ.get("NSTEPS", "4096")), float(os.environ.get("LR", "3e-4")), float(os.environ.get("ENT", "0"))
out.mkdir(parents=True, exist_ok=True)

import road_sim_node.envs as envs  # noqa: E402  (the observation is chosen before any env exists)

if variant in ("ego-route", "routes"):
    envs.KINEMATICS_OBSERVATION["features"] = [*envs.KINEMATICS_OBSERVATION["features"], "cos_d", "sin_d"]
    envs.KINEMATICS_OBSERVATION["observe_intentions"] = variant == "routes"

from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from probe_env import EpisodeLog, SessionEnv  # noqa: E402
from road_policy_node.attention import policy_kwargs  # noqa: E402
from road_policy_node.train import learner_settings  # noqa: E402


learner_settings()
env = SessionEnv(seed * 100)
print(variant, env.features, f"n_steps {NSTEPS} lr {LR} ent {ENT}", flush=True)
model = PPO("MlpPolicy", DummyVecEnv([lambda: env]), n_steps=NSTEPS, batch_size=64, n_epochs=10, gamma=0.99,
            learning_rate=LR, ent_coef=ENT, seed=seed, device="cpu", verbose=0,
            policy_kwargs=policy_kwargs("attention", [64, 64], env.rows, list(env.features), False))
model.learn(total_timesteps=steps, callback=EpisodeLog(out / "episodes.csv", variant))
