"""Learning curves from training runs' episode logs (``episodes.csv`` of ``road policy train``).

One reading of a log for every figure that shows training progress: the experiment's convergence
plot (paper Fig. 7) and ``road policy curves``, which sets runs side by side (for example MLP
against attention at one budget).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from road_runtime import atomic


@dataclass
class Curve:
    steps: np.ndarray
    """Training step at which each window ends."""
    success: np.ndarray
    """Share of arrivals among the window's episodes."""
    crash: np.ndarray
    """Share of crashes among the window's episodes."""
    episodes: int


def episode_rows(log: Path) -> list[dict]:
    """The rows of a run's ``episodes.csv`` (``road_policy_node.train.EPISODE_FIELDS``); [] if absent."""
    if not log.exists():
        return []
    with log.open() as handle:
        return list(csv.DictReader(handle))


def read_curve(log: Path, window: int = 100) -> Curve | None:
    """Rolling success and crash rates over ``window`` episodes (fewer at the start); None if empty."""
    rows = episode_rows(log)
    if len(rows) < 2:
        return None
    steps = np.array([int(r["timesteps"]) for r in rows])
    order = np.argsort(steps, kind="stable")  # several simulators log out of order
    steps = steps[order]
    outcomes = np.array([rows[k]["outcome"] for k in order])

    def rolling(values):
        sums = np.concatenate([[0.0], np.cumsum(values)])
        end = np.arange(1, len(values) + 1)
        start = np.maximum(end - window, 0)
        return (sums[end] - sums[start]) / (end - start)

    return Curve(steps, rolling((outcomes == "arrival").astype(float)), rolling((outcomes == "crash").astype(float)), len(rows))


def plot_learning_curves(runs: dict[str, Path], out: Path, title: str, window: int = 100) -> Path:
    """Success and crash rate along training for each labelled run directory, on one figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (success_axis, crash_axis) = plt.subplots(1, 2, figsize=(11, 4))
    for label, run in runs.items():
        curve = read_curve(Path(run) / "episodes.csv", window)
        if curve is None:
            raise ValueError(f"{run} has no episode log with at least two episodes (episodes.csv)")
        line, = success_axis.plot(curve.steps, curve.success, linewidth=1.5, label=f"{label} ({curve.episodes} episodes)")
        crash_axis.plot(curve.steps, curve.crash, linewidth=1.5, color=line.get_color(), label=label)
    for axis, name in ((success_axis, "success"), (crash_axis, "crash")):
        axis.set_xlabel("training steps")
        axis.set_ylabel(f"{name} rate (rolling {window} episodes)")
        axis.set_ylim(0, 1)
        axis.grid(alpha=0.3)
    success_axis.legend(fontsize=8)
    figure.suptitle(title)
    figure.tight_layout()
    atomic.write_figure(figure, out, dpi=110)
    plt.close(figure)
    return out


CONVERGED_POINTS = 0.02
"""Issue's criterion: success over the last 20 % of training moves by at most 2 points."""


@dataclass
class Convergence:
    timesteps: int
    """Training steps the log reaches."""
    earlier: float
    """Success rate of the episodes that ended in the first half of the last ``fraction`` of training."""
    later: float
    """... in the second half."""
    episodes: int
    """Episodes in the last ``fraction`` of training."""

    @property
    def moved(self) -> float:
        return abs(self.later - self.earlier)

    @property
    def converged(self) -> bool:
        return self.moved <= CONVERGED_POINTS

    def as_dict(self) -> dict:
        return {"timesteps": self.timesteps, "earlier": round(self.earlier, 4), "later": round(self.later, 4),
                "moved": round(self.moved, 4), "episodes": self.episodes, "converged": self.converged}


def convergence(log: Path, fraction: float = 0.2) -> Convergence | None:
    """How far the success rate moved over the last ``fraction`` of training.

    The two halves of that stretch are compared as wholes (each about a thousand episodes in a
    100k-step run), not a rolling curve's extremes: a 100-episode window swings by +-5 points on
    binomial noise alone at a 50 % success rate, so its range would never settle within 2 points.
    """
    rows = [(int(r["timesteps"]), r["outcome"] == "arrival") for r in episode_rows(log)]
    if not rows:
        return None
    end = max(step for step, _ in rows)
    start = end * (1.0 - fraction)
    middle = end * (1.0 - fraction / 2)
    earlier = [ok for step, ok in rows if start < step <= middle]
    later = [ok for step, ok in rows if step > middle]
    if not earlier or not later:
        return None
    return Convergence(end, sum(earlier) / len(earlier), sum(later) / len(later), len(earlier) + len(later))


def memory_growth(log: Path, since_pid_of: int | None = None) -> list[dict]:
    """Per process of a run's ``memory.csv`` (see ``train.log_memory``): its first and last resident
    memory, the steps and minutes between them, and the growth as a fraction of the first.

    ``since_pid_of``: only the trainer of that pid and its children (one resumed stretch of a run);
    None: every process the log holds, in the order they first appear.
    """
    if not log.exists():
        return []
    with log.open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    if since_pid_of is not None:
        start = next((i for i, row in enumerate(rows) if int(row["pid"]) == since_pid_of), len(rows))
        rows = rows[start:]
    processes: dict[int, list[dict]] = {}
    for row in rows:
        processes.setdefault(int(row["pid"]), []).append(row)
    summary = []
    for pid, samples in processes.items():
        first, last = samples[0], samples[-1]
        first_mb, last_mb = float(first["resident_mb"]), float(last["resident_mb"])
        summary.append({"pid": pid, "process": first["process"], "samples": len(samples),
                        "first_timesteps": int(first["timesteps"]), "last_timesteps": int(last["timesteps"]),
                        "first_mb": first_mb, "last_mb": last_mb, "growth": (last_mb - first_mb) / first_mb,
                        "minutes": (float(last["unix_time"]) - float(first["unix_time"])) / 60.0})
    return summary
