"""``road policy train``'s learner: PPO on the vector env it is handed, resumable.

The env comes from the caller (``road.training_graph``: simulator processes and one judge node per
simulator namespace, in this process). Every ``checkpoint_every`` steps, and at the end, the
model, its optimizer and the step count are written atomically as one file; a killed run restarted
with the same ``--out`` resumes from the last checkpoint (at most one interval lost) and the
episode log is cut back to that point, so no episode is counted twice.
"""

from __future__ import annotations

import csv
import io
import json
import os
import sys
import time
from contextlib import ExitStack
from dataclasses import asdict, dataclass, field
from pathlib import Path

from road_runtime import atomic

EPISODE_FIELDS = ["timesteps", "env", "episode", "steps", "outcome", "return", "liability_class", "verdict_source"]
MEMORY_FIELDS = ["timesteps", "unix_time", "pid", "process", "resident_mb"]
"""memory.csv: the resident memory of the trainer and each of its child processes at every checkpoint."""


@dataclass
class TrainConfig:
    """A training run; defaults follow the paper's Table 3 where it has a value."""

    scenario: str = "intersection"
    """intersection | roundabout."""
    reward: str = "road"
    """road (liability-scaled crash penalty) | baseline (uniform crash penalty)."""
    responsibility_weight: float = 1.0
    """lambda of ROAD's crash penalty ``lambda * P_baseline * ratio`` (RewardConfig; the baseline
    ignores it). Above 1 a primary crash costs ROAD more than the baseline's uniform penalty."""
    arrival_reward: float = 40.0
    """Reward on reaching the destination (RewardConfig.arrival; Table 3's is 40). Both rewards
    get it, so a crash forfeits it alike under both: an ablation knob for that."""
    total_steps: int = 20_000
    """Environment steps to train for, across all simulators."""
    seed: int = 0
    """Seed of the learner; simulator i uses seed * 100 + i."""
    seed_pool: int = 0
    """Training scenarios: when > 0 the simulators draw every episode from this many seeds,
    ``seed_pool_start`` onwards (Table 3: 2000 from seed 5); 0: a fresh seed per episode."""
    seed_pool_start: int = 5
    """First seed of the pool."""
    sims: int = 2
    """Simulator processes feeding the learner."""
    envs_per_sim: int = 1
    """Environments each simulator process steps (its ``envs``): the learner's vector env has sims x
    envs_per_sim of them, and the commands to one simulator's go out as one message per step."""
    backend: str = "auto"
    """Judge backend: vit | rules | auto (vit when the shipped checkpoints exist, else rules)."""
    core: str = "stock"
    """Simulation core of the simulator nodes (stock | fast | vector)."""
    n_steps: int = 4096
    """Rollout length per update, across all simulators (Table 3)."""
    learning_rate: float = 3e-4
    """Adam learning rate (Table 3)."""
    batch_size: int = 64
    """Minibatch size."""
    n_epochs: int = 10
    """PPO epochs per update."""
    gamma: float = 0.99
    """Discount."""
    ent_coef: float = 0.0
    """Entropy bonus of PPO's loss (SB3's default 0)."""
    policy_net: str = "attention"
    """attention: ego-attention over the vehicles' rows (road_policy_node.attention) | mlp: SB3's MLP on
    the flat table."""
    share_extractor: bool = False
    """Attention: one extractor for the policy and one for the value head (default), or one shared
    (SB3's default). Shared, the value loss reshaped the features the policy reads: seed 0 on the
    roundabout reached 55-70 % training success in 100k steps shared, 80-90 % by 20k separate
    (docs/policy.md)."""
    net_arch: list = field(default_factory=lambda: [64, 64])
    """Hidden layers of the policy and value heads (after the attention extractor, if any)."""
    checkpoint_every: int = 10_000
    """Steps between checkpoints (Table 3)."""
    verdict_timeout_s: float = 2.0
    """How long a crash step waits for the judge before falling back to the rules."""
    density: float = 1.0
    """Traffic density of the simulators."""
    duration: float = 0.0
    """Episode length [s] of the simulators; 0: the scenario's own (SimConfig.duration)."""
    ego_origin: str = "south"
    """Intersection: the arm the ego starts on, or random per episode (SimConfig.ego_origin)."""
    turn_signals: bool = False
    """Observe every vehicle's destination direction: the ego's route, the others' turn signals
    (SimConfig.turn_signals); recorded in the policy, which then needs them to act."""
    action: str = "step"
    """step: one of the map's actions at every decision | plan: "hold SLOWER for k decisions, then
    FASTER", k chosen from the episode's first observation (road_policy_node.plans). With plan, a
    step of total_steps, n_steps and checkpoint_every is one plan, that is one episode."""
    max_hold: int = 3
    """plan: the longest hold; the plans are k = 0..max_hold."""
    plan_start_seeds: int = 0
    """plan: before PPO, fit the policy to every plan's outcome replayed on the pool's first this
    many seeds (the supervised start; the probe's was 2000); 0: PPO from scratch."""
    plan_start_targets: str = "arrivals"
    """What the supervised start fits (plans.start_targets): arrivals (any plan that arrived on the
    seed, whatever the reward: ROAD and the baseline start alike) | returns (each plan's return
    under the run's reward: the start weighs crash penalties as the reward does)."""
    kg_uri: str = ""
    """Rule backend's knowledge graph: '' embedded FalkorDB, bolt://..., or 'memory' (no server; for
    several training processes at once, since the embedded server's directory has one owner)."""

    def validate(self) -> None:
        """ValueError naming the first field out of its range."""
        from msgs_json.vocabulary import CORES, JUDGE_BACKENDS, SCENARIOS
        from road_policy_node.attention import POLICY_NETS
        from road_policy_node.plans import ACTIONS, START_TARGETS
        from road_policy_node.reward import REWARD_MODES
        from road_sim_node.session import check_fields, duration_check, ego_origin_check

        checks = [
            (self.scenario in SCENARIOS, "scenario", f"one of {SCENARIOS}"),
            (self.reward in REWARD_MODES, "reward", f"one of {REWARD_MODES}"),
            (0.0 < self.responsibility_weight <= 10.0, "responsibility_weight", "in (0, 10]"),
            (0.0 <= self.arrival_reward <= 1000.0, "arrival_reward", "in [0, 1000]"),
            (self.policy_net in POLICY_NETS, "policy_net", f"one of {POLICY_NETS}"),
            (self.backend in ("auto", *JUDGE_BACKENDS), "backend", f"one of {('auto', *JUDGE_BACKENDS)}"),
            (self.core in CORES, "core", f"one of {CORES}"),
            (self.total_steps >= 1, "total_steps", ">= 1"),
            (1 <= self.sims <= 16, "sims", "in [1, 16]"),
            (1 <= self.envs_per_sim <= 16, "envs_per_sim", "in [1, 16]"),
            (self.n_steps >= 2 and self.n_steps % max(self.envs, 1) == 0, "n_steps",
             f">= 2 and divisible by sims x envs_per_sim ({self.envs})"),
            (1 <= self.batch_size, "batch_size", ">= 1"),
            (self.n_epochs >= 1, "n_epochs", ">= 1"),
            (0.0 < self.learning_rate < 1.0, "learning_rate", "in (0, 1)"),
            (0.0 < self.gamma <= 1.0, "gamma", "in (0, 1]"),
            (0.0 <= self.ent_coef <= 1.0, "ent_coef", "in [0, 1]"),
            (self.checkpoint_every >= 1, "checkpoint_every", ">= 1"),
            (self.verdict_timeout_s > 0, "verdict_timeout_s", "> 0"),
            (0.0 < self.density <= 3.0, "density", "in (0, 3]"),
            duration_check(self),
            ego_origin_check(self),
            (isinstance(self.turn_signals, bool), "turn_signals", "true or false"),
            (self.seed >= 0 and self.seed_pool >= 0 and self.seed_pool_start >= 0, "seed", "seed, seed_pool and seed_pool_start >= 0"),
            (all(isinstance(width, int) and width >= 1 for width in self.net_arch), "net_arch", "positive layer widths"),
            (self.action in ACTIONS, "action", f"one of {ACTIONS}"),
            (1 <= self.max_hold <= 10, "max_hold", "in [1, 10]"),
            (self.plan_start_seeds == 0 or self.action == "plan", "plan_start_seeds", "0 unless action is plan"),
            (self.plan_start_targets in START_TARGETS and (self.plan_start_targets == "arrivals" or self.plan_start_seeds > 0),
             "plan_start_targets", f"one of {START_TARGETS} (returns only with plan_start_seeds > 0)"),
            (0 <= self.plan_start_seeds <= (self.seed_pool or 100_000), "plan_start_seeds",
             f">= 0 and at most the seed pool ({self.seed_pool})" if self.seed_pool else "in [0, 100000]"),
        ]
        check_fields(self, checks)

    @property
    def envs(self) -> int:
        """Environments the learner steps: sims x envs_per_sim."""
        return self.sims * self.envs_per_sim

    def reward_config(self, mode: str | None = None):
        """The reward this run learns from (``mode`` overrides ``reward``: evaluation always asks the judge)."""
        from road_policy_node.reward import RewardConfig

        return RewardConfig(mode=mode or self.reward, responsibility_weight=self.responsibility_weight,
                            arrival=self.arrival_reward)


FIELDS_BEFORE_THEY_EXISTED = {"policy_net": "mlp", "share_extractor": True}
"""How runs written before a TrainConfig field existed behaved, where that differs from its default."""
CHANGEABLE_ON_RESUME = {
    "total_steps": "a run is extended (or its budget cut) by resuming it",
    "core": "the simulation cores play the same episodes, only faster (road bench equivalence)",
}
"""Fields a resumed run may change, and why that leaves it the same run; any other change is refused."""


def _truncate_episode_log(path: Path, timesteps: int, envs: int) -> list[int]:
    """Drop episodes logged after the checkpoint we resume from (they will be run again); returns
    the episode number each simulator continues with, so resumed episodes get new seeds."""
    from road_policy_node.curves import episode_rows

    if not path.exists():
        return [0] * envs
    rows = [row for row in episode_rows(path) if int(row["timesteps"]) <= timesteps]
    following = [0] * envs
    for row in rows:
        env = int(row["env"])
        if env < envs:
            following[env] = max(following[env], int(row["episode"]) + 1)
    text = io.StringIO(newline="")
    writer = csv.DictWriter(text, fieldnames=EPISODE_FIELDS)
    writer.writeheader()
    writer.writerows(rows)
    atomic.write_bytes(path, text.getvalue().encode())
    return following


def _lock_run_directory(out: Path):
    """One trainer per run directory: two would interleave checkpoints and episode logs."""
    import fcntl

    handle = open(out / ".trainer.lock", "w")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        handle.close()
        raise ValueError(f"another trainer is using {out}; wait for it to finish or stop it first") from None
    return handle


def checkpoint_timesteps(path: Path) -> int:
    """The step count stored inside an SB3 checkpoint archive (its ``data`` JSON).

    Weights, optimizer and step count are then one file written atomically: a run killed between
    two writes cannot resume the new weights at the old step count. The JSON is read as text; the
    pickled entries in it are never loaded.
    """
    import zipfile

    try:
        with zipfile.ZipFile(path) as archive:
            return int(json.loads(archive.read("data"))["num_timesteps"])
    except (zipfile.BadZipFile, KeyError, ValueError, TypeError) as exc:
        raise ValueError(f"checkpoint {path} is unreadable ({exc}); move it away to restart the run from scratch") from exc


def make_callbacks(out: Path, config: TrainConfig, start_timesteps: int):
    from stable_baselines3.common.callbacks import BaseCallback

    from road_runtime.progress import Progress

    class TrainingProgress(BaseCallback):
        """Progress bar, episode log and atomic checkpoints."""

        def __init__(self):
            super().__init__()
            self.bar = None
            self.returns = None
            self.next_checkpoint = (start_timesteps // config.checkpoint_every + 1) * config.checkpoint_every
            self.log_path = out / "episodes.csv"

        def _on_training_start(self) -> None:
            # PPO finishes the rollout it is in: the run ends on a multiple of the rollout length.
            total = -(-config.total_steps // config.n_steps) * config.n_steps
            # Into a log file (road experiment's trainers) a line every 30 s or 10% rather than a bar:
            # a 300k-step run's log stays kilobytes, small enough to commit with the run.
            self.bar = Progress(total=total, initial=self.model.num_timesteps, unit="step",
                                desc=f"PPO {config.scenario}/{config.reward}/seed{config.seed}")
            self.returns = [0.0] * self.training_env.num_envs
            self.counted = self.model.num_timesteps
            new = not self.log_path.exists()
            self.log = self.log_path.open("a", newline="")
            self.writer = csv.DictWriter(self.log, fieldnames=EPISODE_FIELDS)
            if new:
                self.writer.writeheader()

        def _on_step(self) -> bool:
            # By the step count, not one per call: PerSimulatorPPO calls once per simulator's step.
            self.bar.update(self.model.num_timesteps - self.counted)
            self.counted = self.model.num_timesteps
            for index, (reward, done, info) in enumerate(zip(self.locals["rewards"], self.locals["dones"], self.locals["infos"])):
                self.returns[index] += float(reward)
                if done:
                    verdict = info.get("verdict") or {}
                    self.writer.writerow({
                        "timesteps": self.model.num_timesteps, "env": index, "episode": info["sim_episode"],
                        "steps": info["sim_step"], "outcome": info["outcome"], "return": round(self.returns[index], 4),
                        "liability_class": verdict.get("liability_class") or "", "verdict_source": info.get("verdict_source", ""),
                    })
                    self.returns[index] = 0.0
            self.log.flush()
            if self.model.num_timesteps >= self.next_checkpoint:
                self.save_checkpoint()
                self.next_checkpoint += config.checkpoint_every
            return True

        def save_checkpoint(self) -> None:
            archive = io.BytesIO()
            self.model.save(archive)
            atomic.write_bytes(out / "checkpoint.zip", archive.getvalue())
            # For people reading the run directory; resuming reads the step count inside the zip.
            atomic.write_json(out / "checkpoint.json", {"num_timesteps": self.model.num_timesteps,
                                                          "saved_at": time.strftime("%Y-%m-%dT%H:%M:%S")})
            log_memory(out / "memory.csv", self.model.num_timesteps)

        def _on_training_end(self) -> None:
            self.bar.close()
            self.log.close()

    return TrainingProgress()


def log_memory(path: Path, timesteps: int) -> None:
    """Append the resident memory of this process and of each child (the simulators) to ``path``.

    Appended, not rewritten: a row is a few dozen bytes, and a line lost to a crash costs one sample.
    Growth is read per pid (a resumed run's processes are new ones), see ``curves.memory_growth``.
    """
    from road_runtime.processes import child_processes, resident_mb

    processes = {os.getpid(): "trainer (learner, judges)", **child_processes()}
    new = not path.exists()
    with path.open("a", newline="") as log:
        writer = csv.DictWriter(log, fieldnames=MEMORY_FIELDS)
        if new:
            writer.writeheader()
        for pid, name in processes.items():
            memory = resident_mb(pid)
            if memory is not None:
                writer.writerow({"timesteps": timesteps, "unix_time": round(time.time(), 1), "pid": pid,
                                 "process": name, "resident_mb": round(memory, 1)})


def learner_settings() -> None:
    """Torch as a trainer process wants it: one thread (the simulators need the other core; for
    networks this small more threads only add synchronisation), and no argument validation in the
    action distributions (a quarter of a policy step's inference at batch 1; SB3 builds valid ones)."""
    import torch

    torch.set_num_threads(1)
    torch.distributions.Distribution.set_default_validate_args(False)


PLAN_START_TABLE = "plan_start.npz"
"""Every plan's outcome on the supervised start's seeds (TrainConfig.plan_start_seeds)."""


def plan_start_outcomes(config: TrainConfig, out: Path, progress: bool = True):
    """Every plan replayed on the pool's first ``plan_start_seeds`` seeds, in this process, under the
    run's reward (a crash's liability from the rules, the labels the ViT judge learned). Cached in
    the run directory: a run stopped before its first checkpoint starts again without replaying."""
    from road_policy_node.plans import load_outcomes, replay_plans, save_outcomes
    from road_policy_node.session_env import SessionDriveEnv
    from road_sim_node.session import SimConfig

    path = out / PLAN_START_TABLE
    seeds = list(range(config.seed_pool_start, config.seed_pool_start + config.plan_start_seeds))
    # What the returns depend on: a table replayed for other settings is replayed again, not reused
    # (without a checkpoint a run directory may be started again with another configuration).
    settings = {name: getattr(config, name) for name in ("scenario", "reward", "responsibility_weight", "arrival_reward", "gamma", "max_hold",
                                                         "density", "duration", "ego_origin", "turn_signals")}
    if path.exists():
        outcomes = load_outcomes(path)
        if outcomes.seeds == seeds and outcomes.settings == settings:
            return outcomes
    sim = SimConfig(scenario=config.scenario, core=config.core, density=config.density, duration=config.duration,
                    ego_origin=config.ego_origin, turn_signals=config.turn_signals, frame_every=0,
                    run_id=f"plan_start.seed{config.seed}")
    outcomes = replay_plans(SessionDriveEnv(sim, config.reward_config()), seeds, config.max_hold, config.gamma, progress)
    outcomes.settings = settings
    save_outcomes(outcomes, path)
    return outcomes


def start_from_plan_outcomes(model, outcomes, config: TrainConfig, out: Path) -> dict:
    """Fit ``model``'s policy to the replayed outcomes (plans.fit_plan_start); the record goes to
    ``plan_start.json`` and the manifest."""
    from road_policy_node.plans import fit_plan_start, start_targets

    targets, values = start_targets(outcomes, config.plan_start_targets)
    returns = outcomes.returns if config.plan_start_targets == "returns" else None
    record = {**outcomes.summary(), "targets": config.plan_start_targets,
              **fit_plan_start(model.policy, outcomes.observations, targets, values, seed=config.seed, returns=returns)}
    atomic.write_json(out / "plan_start.json", record)
    fit = (f"greedy plan allowed by the target on {record['greedy_plan_allowed']:.1%}" if returns is None
           else f"greedy plan's mean regret {record['greedy_regret']:.2f} (return units)")
    print(f"[road policy train] supervised start ({config.plan_start_targets}) on {record['seeds']} replayed seeds: "
          f"arrivals per hold {record['arrivals_per_hold']}, some plan arrives on {record['some_plan_arrives']}; {fit}",
          file=sys.stderr)
    return record


def train(config: TrainConfig, out: Path, open_env, command: str = "") -> Path:
    """Train (or resume) into ``out``; returns the path of the final policy file.

    ``open_env(config, stack, first_episodes)`` gives the vector env to learn on and the judge
    backend behind it, closing what it started on ``stack``; ``first_episodes`` are the episode
    numbers each simulator continues with (None: from 0). The graph behind it (simulator processes,
    judges) is the caller's: ``road.training_graph.open_graph_env`` for ``road policy train``.
    """
    from road_policy_node.attention import policy_kwargs
    from road_policy_node.graph_env import SimulatorDied, observation_layout, scenario_action_names
    from road_policy_node.per_simulator_ppo import PerSimulatorPPO
    from road_policy_node.plans import PlanVecEnv
    from road_policy_node.policy_io import save_policy

    config.validate()
    out.mkdir(parents=True, exist_ok=True)
    lock = _lock_run_directory(out)  # held until this process ends
    checkpoint_path = out / "checkpoint.zip"
    config_path = out / "config.json"
    if config_path.exists() and json.loads(config_path.read_text()) != asdict(config) and checkpoint_path.exists():
        # A field the run's config.json lacks did not exist when the run started: it ran as that
        # field's default then (MLP for policy_net, which came later than its default).
        previous = {**asdict(TrainConfig()), **FIELDS_BEFORE_THEY_EXISTED, **json.loads(config_path.read_text())}
        changed = {k: (previous.get(k), v) for k, v in asdict(config).items() if previous.get(k) != v}
        refused = {k: change for k, change in changed.items() if k not in CHANGEABLE_ON_RESUME}
        if refused:
            raise ValueError(f"{out} holds a run with a different configuration {refused}; use another --out "
                             f"(only {sorted(CHANGEABLE_ON_RESUME)} may change on resume)")
        if "core" in changed:
            old_core, new_core = changed["core"]
            print(f"[road policy train] {out}: the simulation core changes from {old_core} to {new_core} on resume; "
                  f"{CHANGEABLE_ON_RESUME['core']}", file=sys.stderr)
    atomic.write_json(config_path, asdict(config))
    learner_settings()
    start, first_episodes = 0, None
    resuming = checkpoint_path.exists()
    if resuming:
        start = checkpoint_timesteps(checkpoint_path)
        first_episodes = _truncate_episode_log(out / "episodes.csv", start, config.envs)
        print(f"[road policy train] resuming {out} from step {start}", file=sys.stderr)
    elif (out / "episodes.csv").exists():
        # An attempt stopped before its first checkpoint: its episodes are not this run's (which
        # starts again from step 0), and kept they would be counted twice in curves and convergence.
        _truncate_episode_log(out / "episodes.csv", 0, config.envs)
    start_outcomes = plan_start_outcomes(config, out) if config.plan_start_seeds and not resuming else None
    plan_start = json.loads((out / "plan_start.json").read_text()) if (out / "plan_start.json").exists() else None
    with ExitStack() as stack:
        env, backend = open_env(config, stack, first_episodes)
        if config.action == "plan":
            env = PlanVecEnv(env, config.max_hold, config.gamma, scenario_action_names(config.scenario))
        vehicles, features = observation_layout(config.scenario, config.turn_signals)
        model = PerSimulatorPPO("MlpPolicy", env, n_steps=config.n_steps // config.envs,
                                learning_rate=config.learning_rate, batch_size=config.batch_size,
                                n_epochs=config.n_epochs, gamma=config.gamma, ent_coef=config.ent_coef, seed=config.seed,
                                policy_kwargs=policy_kwargs(config.policy_net, config.net_arch, vehicles, list(features),
                                                            config.share_extractor),
                                tensorboard_log=str(out / "tensorboard"), device="cpu", verbose=0)
        if resuming:
            model.set_parameters(str(checkpoint_path), device="cpu")  # weights + optimizer, no pickles
            model.num_timesteps = start
        elif start_outcomes is not None:
            plan_start = start_from_plan_outcomes(model, start_outcomes, config, out)
        remaining = max(0, config.total_steps - start)
        if remaining:
            progress = make_callbacks(out, config, start)
            try:
                model.learn(total_timesteps=remaining, callback=progress, reset_num_timesteps=start == 0,
                            tb_log_name="ppo")
            except SimulatorDied as exc:
                if progress.bar is not None:
                    progress.bar.close()  # ends the bar's line, so the error gets one of its own
                kept = checkpoint_timesteps(checkpoint_path) if checkpoint_path.exists() else 0
                raise SimulatorDied(f"{exc}; training stopped at step {model.num_timesteps}, the checkpoint of step "
                                    f"{kept} in {out} is intact: run the same command again to resume") from None
            # The run's end is a checkpoint too: a run extended later (road experiment's rounds
            # towards convergence) continues from here rather than from the last interval.
            progress.save_checkpoint()
            # The start's replay table (about 1 MB) matters only until a checkpoint holds the start;
            # plan_start.json keeps its summary, and a committed run directory stays small.
            (out / PLAN_START_TABLE).unlink(missing_ok=True)
            from road_policy_node.curves import memory_growth

            for process in memory_growth(out / "memory.csv", since_pid_of=os.getpid()):
                print(f"[road policy train] resident memory of {process['process']} (pid {process['pid']}): "
                      f"{process['first_mb']:.0f} MB at step {process['first_timesteps']} -> {process['last_mb']:.0f} MB "
                      f"at step {process['last_timesteps']} ({100 * process['growth']:+.1f} % over "
                      f"{process['minutes']:.0f} min)", file=sys.stderr)
        fallbacks = sum(link.fallbacks for link in env.links)
    policy_path = out / "policy.pt"
    digest = save_policy(model, policy_path, {
        "scenario": config.scenario, "reward": config.reward, "seed": config.seed,
        "timesteps": int(model.num_timesteps), "judge_backend": backend, "judge_fallbacks": fallbacks,
        "command": command, "duration": config.duration, "ego_origin": config.ego_origin,
        "responsibility_weight": config.responsibility_weight, "arrival_reward": config.arrival_reward,
        "turn_signals": config.turn_signals,
        "action": config.action, "max_hold": config.max_hold,
    })
    atomic.write_json(out / "manifest.json", {"policy": policy_path.name, "sha256": digest, "command": command,
                                               "config": asdict(config),
                                               "timesteps": int(model.num_timesteps), "judge_backend": backend,
                                               "judge_fallbacks": fallbacks,
                                               **({"plan_start": plan_start} if plan_start else {})})
    lock.close()
    return policy_path
