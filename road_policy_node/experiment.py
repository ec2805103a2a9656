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
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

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


def _run_parallel(commands: list[tuple[str, list[str], Path]], parallel: int) -> None:
    """Run (label, argv, log) commands, ``parallel`` at a time, each in its own ROS domain."""
    pending = list(commands)
    running: list[tuple[str, subprocess.Popen, Path]] = []
    failures = []
    domain = 150 + os.getpid() % 50
    while pending or running:
        while pending and len(running) < parallel:
            label, argv, log = pending.pop(0)
            domain += 1
            env = {**os.environ, "ROS_DOMAIN_ID": str(domain % 230), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}
            log.parent.mkdir(parents=True, exist_ok=True)
            handle = log.open("a")
            print(f"[experiment] start {label} (log {log})", file=sys.stderr, flush=True)
            running.append((label, subprocess.Popen(argv, env=env, stdout=handle, stderr=subprocess.STDOUT), log))
        time.sleep(1.0)
        for item in list(running):
            label, proc, log = item
            if proc.poll() is not None:
                running.remove(item)
                status = "done" if proc.returncode == 0 else f"FAILED ({proc.returncode})"
                print(f"[experiment] {status} {label}", file=sys.stderr, flush=True)
                if proc.returncode:
                    failures.append(f"{label}: see {log}")
    if failures:
        raise RuntimeError("some runs failed:\n  " + "\n  ".join(failures))


def run_experiment(scenario: str, seeds: int, steps: int, out: Path, parallel: int = 2, episodes: int = 50,
                   sims: int = 1, core: str = "stock", backend: str = "auto", n_steps: int = 4096) -> Path:
    road = [sys.executable, "-m", "road.cli"]
    runs = [(reward, seed) for seed in range(seeds) for reward in ("road", "baseline")]
    train_commands = []
    for reward, seed in runs:
        run_dir = out / "runs" / f"{reward}_s{seed}"
        if (run_dir / "manifest.json").exists() and json.loads((run_dir / "manifest.json").read_text())["timesteps"] >= steps:
            continue
        train_commands.append((f"train {reward} seed {seed}", road + [
            "policy", "train", "--scenario", scenario, "--reward", reward, "--seed", str(seed), "--total-steps", str(steps),
            "--sims", str(sims), "--core", core, "--backend", backend, "--n-steps", str(n_steps), "--out", str(run_dir),
            # parallel processes cannot share the embedded server's directory: rules from the KG files
            "--kg-uri", "memory" if parallel > 1 else ""],
            run_dir / "train.log"))
    _run_parallel(train_commands, parallel)
    eval_commands = []
    for reward, seed in runs:
        run_dir = out / "runs" / f"{reward}_s{seed}"
        if not (run_dir / "evaluation.json").exists():
            eval_commands.append((f"evaluate {reward} seed {seed}", road + [
                "evaluate", "--policy", str(run_dir / "policy.pt"), "--scenario", scenario, "--episodes", str(episodes),
                "--seed", "5000", "--sims", str(sims), "--core", core, "--backend", backend, "--json",
                "--kg-uri", "memory" if parallel > 1 else "",
                "--output", str(run_dir / "evaluation.json")], run_dir / "evaluate.log"))
    _run_parallel(eval_commands, parallel)
    return write_table(scenario, out, seeds, steps, episodes)


def ship(scenario: str, out: Path, models: Path, command: str) -> list[Path]:
    """Copy the seed-0 policies, the table, CSV and plot of an experiment into ``models`` with
    manifests (how made, sha256, evaluation)."""
    import shutil

    from road import atomic

    written = []
    for reward in ("road", "baseline"):
        run = out / "runs" / f"{reward}_s0"
        target = models / f"policy_{scenario}_{reward}.pt"
        shutil.copyfile(run / "policy.pt", target)
        manifest = json.loads((run / "manifest.json").read_text())
        atomic.write_json(target.with_suffix(".json"), {
            "file": target.name, "sha256": atomic.sha256(target), "size_bytes": target.stat().st_size,
            "made_by": command, "training": manifest,
            "evaluation": json.loads((run / "evaluation.json").read_text()),
        })
        written += [target, target.with_suffix(".json")]
    results = models / f"experiment_{scenario}"
    results.mkdir(parents=True, exist_ok=True)
    for name in ("table.md", "table.csv", "convergence.png"):
        shutil.copyfile(out / name, results / name)
        written.append(results / name)
    (results / "COMMAND").write_text(command + "\n")
    return written


def write_table(scenario: str, out: Path, seeds: int, steps: int, episodes: int) -> Path:
    rows = []
    for reward in ("road", "baseline"):
        results = [json.loads((out / "runs" / f"{reward}_s{seed}" / "evaluation.json").read_text()) for seed in range(seeds)]
        summary = {"reward": "ours (ROAD)" if reward == "road" else "baseline", "seeds": seeds}
        for column in COLUMNS:
            summary[column] = mean_interval([r["rates"][column] for r in results])
        summary["judged_crashes"] = sum(sum(r["liability"].values()) for r in results)
        summary["judge_backend"] = ",".join(sorted({r["judge_backend"] for r in results}))
        rows.append(summary)
    lines = [f"# {scenario}: ROAD vs baseline ({seeds} seeds x {steps} training steps, {episodes} evaluation episodes each)",
             "", "Mean and 95% interval over seeds. CR/TO/SU/OR over episodes; PR/SH/SE over crashes, as judged by the "
             f"{rows[0]['judge_backend']} backend.", "",
             "| reward | seeds | " + " | ".join(COLUMNS) + " | judged crashes |",
             "|---|---|" + "---|" * len(COLUMNS) + "---|"]
    for row in rows:
        cells = [f"{row[c][0]:.1%} ± {row[c][1]:.1%}" for c in COLUMNS]
        lines.append(f"| {row['reward']} | {row['seeds']} | " + " | ".join(cells) + f" | {row['judged_crashes']} |")
    table = out / "table.md"
    table.write_text("\n".join(lines) + "\n")
    with (out / "table.csv").open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["reward", "seeds"] + [f"{c}_{k}" for c in COLUMNS for k in ("mean", "ci95")] + ["judged_crashes"])
        for row in rows:
            writer.writerow([row["reward"], row["seeds"]] + [f"{row[c][i]:.4f}" for c in COLUMNS for i in (0, 1)] + [row["judged_crashes"]])
    plot_convergence(scenario, out, seeds)
    return table


def plot_convergence(scenario: str, out: Path, seeds: int, window: int = 50) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    figure, axis = plt.subplots(figsize=(7, 4))
    for reward, colour in (("road", "tab:green"), ("baseline", "tab:grey")):
        curves = []
        grid = None
        for seed in range(seeds):
            log = out / "runs" / f"{reward}_s{seed}" / "episodes.csv"
            if not log.exists():
                continue
            with log.open() as handle:
                rows = list(csv.DictReader(handle))
            if len(rows) < 2:
                continue
            steps = np.array([int(r["timesteps"]) for r in rows])
            success = np.array([r["outcome"] == "arrival" for r in rows], dtype=float)
            rolling = np.convolve(success, np.ones(window) / window, mode="valid") if len(rows) >= window else np.cumsum(success) / np.arange(1, len(rows) + 1)
            x = steps[len(steps) - len(rolling):]
            grid = np.linspace(x.min(), x.max(), 100) if grid is None else grid
            curves.append(np.interp(grid, x, rolling))
            axis.plot(x, rolling, color=colour, alpha=0.25, linewidth=0.8)
        if curves:
            axis.plot(grid, np.mean(curves, axis=0), color=colour, linewidth=2, label=f"{'ours (ROAD)' if reward == 'road' else 'baseline'} (mean of {len(curves)})")
    axis.set_xlabel("training steps")
    axis.set_ylabel(f"success rate (rolling {window} episodes)")
    axis.set_title(f"{scenario}: convergence")
    axis.grid(alpha=0.3)
    axis.legend()
    figure.tight_layout()
    path = out / "convergence.png"
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
