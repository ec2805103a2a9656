"""``road experiment``: ours vs the baseline over seeds, trained in parallel, evaluated, tabulated.

For each seed and each reward (road, baseline) a ``road policy train`` process trains into
``OUT/runs/<reward>_s<seed>`` (resumable: re-running the command continues unfinished runs), at most
``--parallel`` at a time, each in its own ROS domain. Every finished policy is evaluated on the same
held-out simulator seeds. The table gives mean and 95% interval over seeds (Student t) of the
paper's Table 6 columns, as markdown and CSV; the convergence plot (paper Fig. 7) shows the
success rate along training, per reward, mean over seeds.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

from road_policy_node.reward import REWARD_MODES, RewardConfig

COLUMNS = ("CR", "TO", "SU", "OR", "PR", "SH", "SE")
# Two-sided 95% Student t quantiles by degrees of freedom.
T_95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def mean_interval(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of its 95% interval (0 for a single value)."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, 0.0
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return mean, T_95.get(n - 1, 1.96) * std / math.sqrt(n)


EXPERIMENT_LINE_INTERVAL_S = 300.0
"""How often a log of ``road experiment`` itself says how many runs are done [s]: a run takes tens of
minutes, and each trainer's own log (``train.log``) has its step count every 30 s."""


def _run_parallel(commands: list[tuple[str, list[str], Path]], parallel: int, phase: str) -> None:
    """Run (label, argv, log) commands, ``parallel`` at a time, each in its own ROS domain."""
    from road_runtime.processes import start_child, stop_children
    from road_runtime.progress import Progress

    if not commands:
        return
    progress = Progress(total=len(commands), desc=f"[experiment] {phase}", unit="run",
                        interval_s=EXPERIMENT_LINE_INTERVAL_S)
    pending = list(commands)
    running: list[tuple[str, subprocess.Popen, Path]] = []
    failures = []
    domain = 150 + os.getpid() % 50
    try:
        while pending or running:
            while pending and len(running) < parallel:
                label, argv, log = pending.pop(0)
                domain += 1
                env = {**os.environ, "ROS_DOMAIN_ID": str(domain % 230), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
                log.parent.mkdir(parents=True, exist_ok=True)
                progress.write(f"[experiment] start {label} (log {log})")
                # Tied to the experiment: a killed experiment takes its trainers along (each trainer
                # takes its simulators), so a rerun never finds a second trainer on a run directory.
                with log.open("a") as handle:
                    running.append((label, start_child(argv, env=env, stdout=handle, stderr=subprocess.STDOUT), log))
            time.sleep(1.0)
            progress.heartbeat()
            for item in list(running):
                label, proc, log = item
                if proc.poll() is not None:
                    running.remove(item)
                    status = "done" if proc.returncode == 0 else f"FAILED ({proc.returncode})"
                    progress.write(f"[experiment] {status} {label}")
                    progress.update(1)
                    if proc.returncode:
                        failures.append(f"{label}: see {log}")
    finally:  # interrupted (Ctrl-C, an error here): the trainers stop with the experiment
        progress.close()
        stop_children((proc for _, proc, _ in running), grace_s=10)
    if failures:
        raise RuntimeError(f"{len(failures)} of the runs failed: " + "; ".join(failures))


@dataclass
class ExperimentConfig:
    """The paper's experiment (Table 3 where it has a value) for one scenario."""

    scenario: str = "intersection"
    seeds: int = 5
    """Training seeds per reward (the paper: five runs per reward and scenario)."""
    steps: int = 100_000
    """First training budget per run; a run that has not converged gets ``step_increment`` more."""
    max_steps: int = 500_000
    """No run trains beyond this, converged or not (the table says which did not)."""
    step_increment: int = 50_000
    episodes: int = 100
    """Evaluation episodes per policy, on simulator seeds outside the training pool."""
    parallel: int = 2
    """Training processes at a time (one per core)."""
    sims: int = 1
    envs_per_sim: int = 1
    """Environments each training simulator steps, commanded in batches (TrainConfig.envs_per_sim)."""
    core: str = "fast"
    backend: str = "auto"
    """Judge in training and evaluation: vit (the paper), rules (ablation), auto (vit when shipped)."""
    n_steps: int = 4096
    """PPO rollout (Table 3)."""
    seed_pool: int = 2000
    """Training scenarios (Table 3: 2000 from seed 5)."""
    seed_pool_start: int = 5
    policy_net: str = "attention"
    share_extractor: bool = False
    """Attention: one extractor for policy and value (SB3's default) instead of one each."""
    duration: float = 0.0
    """Episode length [s] in training and evaluation; 0: the scenario's own (an ablation knob)."""
    responsibility_weight: float = 1.0
    """lambda of ROAD's crash penalty (TrainConfig.responsibility_weight; the paper's is 1)."""
    arrival_reward: float = RewardConfig.arrival
    """Reward on arrival under both rewards (TrainConfig.arrival_reward; the paper's is 40)."""
    turn_signals: bool = False
    """Observe every vehicle's destination direction (TrainConfig.turn_signals)."""
    action: str = "step"
    """step | plan (TrainConfig.action; with plan, steps count plans, one per episode)."""
    max_hold: int = 3
    """plan: the longest hold (TrainConfig.max_hold)."""
    plan_start_seeds: int = 0
    """plan: the supervised start's replayed pool seeds (TrainConfig.plan_start_seeds)."""
    plan_start_targets: str = "arrivals"
    """plan: what the supervised start fits (TrainConfig.plan_start_targets)."""
    ego_origin: str = "south"
    """Intersection: the ego's arm in training and evaluation, or random per episode (an ablation:
    from the major road the ego has the right of way, so more of its crashes are another's fault)."""
    eval_seed: int = 5000
    """Base seed of the evaluation's episodes (32-bit seeds; outside the pool, see SimConfig.seed_pool)."""
    validation_seed: int = 7000
    """Base seed of the validation episodes that pick the shipped seed (apart from the evaluation's)."""

    def validate(self) -> None:
        """ValueError naming the first field out of its range: the experiment's own fields here,
        the ones it hands every run through ``TrainConfig.validate`` (one place for those)."""
        from road_sim_node.session import check_fields

        checks = [
            (self.seeds >= 1, "seeds", ">= 1"), (self.steps >= 1, "steps", ">= 1"),
            (self.max_steps >= self.steps, "max_steps", f">= steps ({self.steps})"),
            (self.step_increment >= 1, "step_increment", ">= 1"), (self.episodes >= 1, "episodes", ">= 1"),
            (self.parallel >= 1, "parallel", ">= 1"),
            (self.eval_seed >= 0 and self.validation_seed >= 0, "eval_seed", "eval_seed and validation_seed >= 0"),
        ]
        check_fields(self, checks)
        self.train_config("road", seed=0).validate()

    def train_config(self, reward: str, seed: int):
        """The TrainConfig of one run of this experiment (round one's budget)."""
        from road_policy_node.train import TrainConfig

        names = {f.name for f in fields(TrainConfig)} & {f.name for f in fields(ExperimentConfig)}
        return TrainConfig(**{name: getattr(self, name) for name in names}, reward=reward, seed=seed,
                           total_steps=self.steps)


def _kg_uri(config: ExperimentConfig) -> str:
    # Parallel processes cannot share the embedded server's directory: rules from the KG files then.
    return "memory" if config.parallel > 1 else ""


def _train_command(config: ExperimentConfig, reward: str, seed: int, steps: int, run_dir: Path) -> list[str]:
    return [sys.executable, "-m", "road.cli", "policy", "train", "--scenario", config.scenario, "--reward", reward,
            "--seed", str(seed), "--total-steps", str(steps), "--sims", str(config.sims), "--core", config.core,
            "--backend", config.backend, "--n-steps", str(config.n_steps), "--policy-net", config.policy_net,
            "--seed-pool", str(config.seed_pool), "--seed-pool-start", str(config.seed_pool_start),
            "--duration", str(config.duration), "--ego-origin", config.ego_origin, "--out", str(run_dir),
            # lambda only where it acts: a baseline run stays the same run whatever the experiment's lambda
            *(["--lambda", str(config.responsibility_weight)] if reward == "road" else []),
            # Only where it is not the paper's: the runs of earlier experiments keep their commands.
            *(["--arrival-reward", str(config.arrival_reward)] if config.arrival_reward != RewardConfig.arrival else []),
            *(["--turn-signals"] if config.turn_signals else []), *(["--shared-extractor"] if config.share_extractor else []),
            # Only where it is not the default: a step run's command (and run) stays what it was.
            *(["--action", "plan", "--max-hold", str(config.max_hold), "--plan-start-seeds", str(config.plan_start_seeds)]
              if config.action == "plan" else []),
            *(["--plan-start-targets", config.plan_start_targets] if config.plan_start_targets != "arrivals" else []),
            *(["--envs-per-sim", str(config.envs_per_sim)] if config.envs_per_sim != 1 else []),
            "--kg-uri", _kg_uri(config)]


def _trained_steps(run_dir: Path) -> int:
    manifest = run_dir / "manifest.json"
    return int(json.loads(manifest.read_text())["timesteps"]) if manifest.exists() else 0


def _resume_target(run_dir: Path, first_round_steps: int) -> int:
    """The step count a run trains to when the experiment (re)starts.

    At least round one's budget and what the run's final policy holds; and when a later round was
    interrupted (its ``config.json`` asks for more steps than the final policy has), that round's
    target, so the rerun finishes the extension instead of judging convergence on a half-trained
    episode log while evaluating the previous round's policy.
    """
    target = max(first_round_steps, _trained_steps(run_dir))
    config_path = run_dir / "config.json"
    if config_path.exists():
        target = max(target, int(json.loads(config_path.read_text()).get("total_steps", 0)))
    return target


def train_to_convergence(config: ExperimentConfig, out: Path) -> dict:
    """Train every (reward, seed) run in rounds until its success rate has settled (or max_steps).

    Round one trains each run to ``steps``; after each round a run whose success over the last 20 %
    of training moved by more than 2 points gets ``step_increment`` more steps. Resumable: a rerun
    starts from what the run directories hold. Returns each run's convergence record (also written
    to ``<run>/convergence.json``).
    """
    from road_runtime import atomic
    from road_policy_node.curves import convergence

    runs = [(reward, seed) for seed in range(config.seeds) for reward in REWARD_MODES]
    target = {run: _resume_target(out / "runs" / f"{run[0]}_s{run[1]}", config.steps) for run in runs}
    records = {}
    while True:
        commands = []
        for reward, seed in runs:
            run_dir = out / "runs" / f"{reward}_s{seed}"
            if _trained_steps(run_dir) < target[(reward, seed)]:
                commands.append((f"train {reward} seed {seed} to {target[(reward, seed)]} steps",
                                 _train_command(config, reward, seed, target[(reward, seed)], run_dir), run_dir / "train.log"))
        _run_parallel(commands, config.parallel, "training")
        extended = False
        for reward, seed in runs:
            run_dir = out / "runs" / f"{reward}_s{seed}"
            state = convergence(run_dir / "episodes.csv")
            if state is not None:
                record = {**state.as_dict(), "max_steps": config.max_steps}
            else:  # too few episodes in the last fifth of training to compare its halves
                record = {"timesteps": _trained_steps(run_dir), "converged": False, "max_steps": config.max_steps,
                          "note": "too few episodes in the last 20 % of training to tell"}
            if not record["converged"] and target[(reward, seed)] < config.max_steps:
                target[(reward, seed)] = min(target[(reward, seed)] + config.step_increment, config.max_steps)
                extended = True
            atomic.write_json(run_dir / "convergence.json", record)
            records[(reward, seed)] = record
        if not extended:
            return records


def _evaluate_command(config: ExperimentConfig, run_dir: Path, seed: int, episodes: int, output: Path) -> list[str]:
    return [sys.executable, "-m", "road.cli", "evaluate", "--policy", str(run_dir / "policy.pt"),
            "--scenario", config.scenario, "--episodes", str(episodes), "--seed", str(seed), "--sims", str(config.sims),
            "--core", config.core, "--backend", config.backend, "--duration", str(config.duration), "--ego-origin", config.ego_origin, "--json",
            "--kg-uri", _kg_uri(config), "--output", str(output)]


def run_experiment(config: ExperimentConfig, out: Path) -> Path:
    config.validate()
    records = train_to_convergence(config, out)
    commands = []
    for reward, seed in records:
        run_dir = out / "runs" / f"{reward}_s{seed}"
        # Test episodes for the table; validation episodes (other seeds) only choose what ships.
        for name, base, episodes in (("evaluation", config.eval_seed, config.episodes),
                                     ("validation", config.validation_seed, max(1, config.episodes // 2))):
            result = run_dir / f"{name}.json"
            if result.exists() and json.loads(result.read_text()).get("policy_timesteps") == _trained_steps(run_dir):
                continue
            commands.append((f"{name} {reward} seed {seed}", _evaluate_command(config, run_dir, base, episodes, result),
                             run_dir / f"{name}.log"))
    _run_parallel(commands, config.parallel, "evaluation")
    return write_table(config, out, records)


def best_seed(out: Path, reward: str) -> int:
    """The seed whose policy did best on the validation episodes: most arrivals, then the smaller
    primary-responsibility share, then the lower seed."""
    scores = []
    for run_dir in sorted((out / "runs").glob(f"{reward}_s*")):
        validation = run_dir / "validation.json"
        if validation.exists():
            rates = json.loads(validation.read_text())["rates"]
            scores.append((-rates["SU"], rates["PR"], int(run_dir.name.rsplit("_s", 1)[1])))
    if not scores:
        raise ValueError(f"no validated {reward} runs in {out / 'runs'}: run the experiment first")
    return min(scores)[2]


def ship(scenario: str, out: Path, models: Path, command: str) -> list[Path]:
    """Copy each reward's best policy by validation, the table, CSV and plot of an experiment into
    ``models`` with manifests (how made, which seed and why, sha256, validation and evaluation)."""
    from road_runtime import atomic

    written = []
    for reward in REWARD_MODES:
        seed = best_seed(out, reward)
        run = out / "runs" / f"{reward}_s{seed}"
        target = models / f"policy_{scenario}_{reward}.pt"
        atomic.copy_file(run / "policy.pt", target)
        manifest = json.loads((run / "manifest.json").read_text())
        atomic.write_json(target.with_suffix(".json"), {
            "file": target.name, "sha256": atomic.sha256(target), "size_bytes": target.stat().st_size,
            "made_by": command, "seed": seed, "chosen_by": "most arrivals on the validation episodes, then the "
            "smaller primary share", "training": manifest,
            "validation": json.loads((run / "validation.json").read_text()),
            "evaluation": json.loads((run / "evaluation.json").read_text()),
        })
        written += [target, target.with_suffix(".json")]
    results = models / f"experiment_{scenario}"
    results.mkdir(parents=True, exist_ok=True)
    for name in ("table.md", "table.csv", "convergence.png"):
        atomic.copy_file(out / name, results / name)
        written.append(results / name)
    atomic.write_bytes(results / "COMMAND", (command + "\n").encode())
    written.append(results / "COMMAND")
    return written


def _regularized_beta(x: float, a: float, b: float) -> float:
    """I_x(a, b) by its continued fraction (Lentz), for Student t tail probabilities."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    if x > (a + 1.0) / (a + b + 2.0):  # the fraction converges fast on this side only
        return 1.0 - _regularized_beta(1.0 - x, b, a)
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)) / a
    tiny = 1e-300
    c, d = 1.0, 1.0 - (a + b) * x / (a + 1.0)
    d = 1.0 / (d if abs(d) > tiny else tiny)
    result = d
    for m in range(1, 300):
        for numerator in (m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
                          -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            result *= c * d
        if abs(c * d - 1.0) < 1e-12:
            break
    return front * result


def welch_test(a: list[float], b: list[float]) -> tuple[float, float, float]:
    """Welch's unequal-variance t test: (t, degrees of freedom, two-sided p). NaN where undefined
    (fewer than two values a side, or no spread on either side)."""
    if len(a) < 2 or len(b) < 2 or (len(set(a)) == 1 and len(set(b)) == 1):
        # No spread: tested before the variances, whose float rounding can leave a few 1e-34 of
        # "spread" between identical rates (5/21 three times gave p = 1.000 beside n/a columns).
        return math.nan, math.nan, math.nan
    mean_a, mean_b = sum(a) / len(a), sum(b) / len(b)
    var_a = sum((v - mean_a) ** 2 for v in a) / (len(a) - 1) / len(a)
    var_b = sum((v - mean_b) ** 2 for v in b) / (len(b) - 1) / len(b)
    if var_a + var_b == 0:
        return math.nan, math.nan, math.nan
    t = (mean_a - mean_b) / math.sqrt(var_a + var_b)
    df = (var_a + var_b) ** 2 / (var_a ** 2 / (len(a) - 1) + var_b ** 2 / (len(b) - 1))
    return t, df, _regularized_beta(df / (df + t * t), df / 2.0, 0.5)


def write_table(config: ExperimentConfig, out: Path, records: dict) -> Path:
    """table.md / table.csv: per reward mean and 95 % interval over seeds of Table 6's columns,
    the training steps each reached (and how many converged), and Welch's p per column."""
    from road_runtime import atomic

    rows, per_seed = [], {}
    for reward in REWARD_MODES:
        seeds = [seed for r, seed in records if r == reward]
        results = [json.loads((out / "runs" / f"{reward}_s{seed}" / "evaluation.json").read_text()) for seed in seeds]
        per_seed[reward] = {column: [r["rates"][column] for r in results] for column in COLUMNS}
        summary = {"reward": "ours (ROAD)" if reward == "road" else "baseline", "seeds": len(seeds)}
        for column in COLUMNS:
            summary[column] = mean_interval(per_seed[reward][column])
        steps = [records[(reward, seed)].get("timesteps", 0) for seed in seeds]
        summary["steps"] = f"{min(steps)}-{max(steps)}" if min(steps) != max(steps) else str(steps[0])
        summary["converged"] = sum(bool(records[(reward, seed)]["converged"]) for seed in seeds)
        summary["judged_crashes"] = sum(sum(r["liability"].values()) for r in results)
        summary["judge_backend"] = ",".join(sorted({r["judge_backend"] for r in results}))
        rows.append(summary)
    tests = {column: welch_test(per_seed["road"][column], per_seed["baseline"][column]) for column in COLUMNS}
    seeds_used = (f"seeds outside the {config.seed_pool}-scenario training pool" if config.seed_pool
                  else "fresh simulator seeds in training and evaluation")
    settings = "".join([f", lambda {config.responsibility_weight:g}" if config.responsibility_weight != 1.0 else "",
                        f", arrival reward {config.arrival_reward:g}" if config.arrival_reward != RewardConfig.arrival else "",
                        f", ego from {config.ego_origin}" if config.ego_origin != "south" else "",
                        ", turn signals observed" if config.turn_signals else "",
                        (f", plan action (hold 0-{config.max_hold}, supervised start on {config.plan_start_seeds} "
                         f"replayed seeds{', fit to the returns' if config.plan_start_targets == 'returns' else ''}; "
                         f"steps count plans)" if config.action == "plan" else "")])
    lines = [f"# {config.scenario}: ROAD vs baseline ({config.seeds} seed(s) per reward, {config.episodes} evaluation "
             f"episodes each, {seeds_used}{settings})",
             "", "Mean and 95% interval over seeds. CR/TO/SU/OR over episodes; PR/SH/SE over crashes, as judged by the "
             f"{rows[0]['judge_backend']} backend. Steps: training steps reached; converged: runs whose success over "
             f"the last 20 % of training moved by at most 2 points (cap {config.max_steps}).", "",
             "| reward | seeds | " + " | ".join(COLUMNS) + " | steps | converged | judged crashes |",
             "|---|---|" + "---|" * len(COLUMNS) + "---|---|---|"]
    for row in rows:
        cells = [f"{row[c][0]:.1%} ± {row[c][1]:.1%}" for c in COLUMNS]
        lines.append(f"| {row['reward']} | {row['seeds']} | " + " | ".join(cells)
                     + f" | {row['steps']} | {row['converged']}/{row['seeds']} | {row['judged_crashes']} |")
    lines.append("| Welch p (ROAD vs baseline) | | " + " | ".join(
        "n/a" if math.isnan(tests[c][2]) else f"{tests[c][2]:.3f}" for c in COLUMNS) + " | | | |")
    table = out / "table.md"
    atomic.write_bytes(table, ("\n".join(lines) + "\n").encode())
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(["reward", "seeds"] + [f"{c}_{k}" for c in COLUMNS for k in ("mean", "ci95")]
                    + ["steps", "converged", "judged_crashes"])
    for row in rows:
        writer.writerow([row["reward"], row["seeds"]] + [f"{row[c][i]:.4f}" for c in COLUMNS for i in (0, 1)]
                        + [row["steps"], row["converged"], row["judged_crashes"]])
    writer.writerow(["welch_p", ""] + [x for c in COLUMNS for x in (f"{tests[c][2]:.4f}", "")] + ["", "", ""])
    atomic.write_bytes(out / "table.csv", text.getvalue().encode())
    plot_convergence(config.scenario, out, config.seeds,
                     steps_are="training plans (one per episode)" if config.action == "plan" else "training steps")
    return table


def plot_convergence(scenario: str, out: Path, seeds: int, window: int = 50, steps_are: str = "training steps") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from road_policy_node.curves import read_curve
    from road_runtime import atomic

    figure, axis = plt.subplots(figsize=(7, 4))
    for reward, colour in (("road", "tab:green"), ("baseline", "tab:grey")):
        curves = []
        grid = None
        for seed in range(seeds):
            curve = read_curve(out / "runs" / f"{reward}_s{seed}" / "episodes.csv", window)
            if curve is None:
                continue
            grid = np.linspace(curve.steps.min(), curve.steps.max(), 100) if grid is None else grid
            curves.append(np.interp(grid, curve.steps, curve.success))
            axis.plot(curve.steps, curve.success, color=colour, alpha=0.25, linewidth=0.8)
        if curves:
            axis.plot(grid, np.mean(curves, axis=0), color=colour, linewidth=2, label=f"{'ours (ROAD)' if reward == 'road' else 'baseline'} (mean of {len(curves)})")
    axis.set_xlabel(steps_are)
    axis.set_ylabel(f"success rate (rolling {window} episodes)")
    axis.set_title(f"{scenario}: convergence")
    axis.grid(alpha=0.3)
    axis.legend()
    figure.tight_layout()
    path = atomic.write_figure(figure, out / "convergence.png", dpi=110)
    plt.close(figure)
    return path
