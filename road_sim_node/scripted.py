"""Scripted drivers: hand-written ego behaviours that need no training.

They drive the demo, the benchmarks and the collision-dataset generator (a mix of behaviours makes
every responsibility class occur). They read the ``road/observation`` payload only, like a policy.
"""

from __future__ import annotations

import numpy as np

DRIVERS = ("aggressive", "cautious", "random", "idle", "mixed")
MIXED_WEIGHTS = {"aggressive": 0.4, "random": 0.35, "cautious": 0.15, "idle": 0.1}


def _index(observation: dict, name: str) -> int:
    return observation["action_names"].index(name)


def _nearest_ahead_m(observation: dict) -> float:
    """Distance to the closest observed vehicle in front of the ego (inf if none)."""
    features = observation["features"]
    rows = np.asarray(observation["observation"], dtype=float)
    if rows.ndim != 2 or len(rows) < 2:
        return float("inf")
    x, y = features.index("x"), features.index("y")
    vx, vy = features.index("vx"), features.index("vy")
    # Kinematics observations are normalised to features_range: +-100 m, +-20 m/s.
    ego = rows[0]
    heading = np.array([ego[vx], ego[vy]])
    if np.linalg.norm(heading) < 1e-6:
        return float("inf")
    heading /= np.linalg.norm(heading)
    best = float("inf")
    for row in rows[1:]:
        if row[features.index("presence")] < 0.5:
            continue
        offset = (row[[x, y]] - ego[[x, y]]) * 100.0
        ahead = float(offset @ heading)
        lateral = abs(float(offset @ np.array([-heading[1], heading[0]])))
        if ahead > 0 and lateral < 6.0:
            best = min(best, ahead)
    return best


class ScriptedDriver:
    """One behaviour per episode; ``mixed`` draws one at each reset."""

    def __init__(self, behaviour: str, seed: int = 0):
        if behaviour not in DRIVERS:
            raise ValueError(f"driver must be one of {DRIVERS}, got {behaviour!r}")
        self.behaviour = behaviour
        self.rng = np.random.default_rng(seed)
        self.current = behaviour

    def start_episode(self) -> str:
        if self.behaviour == "mixed":
            names = list(MIXED_WEIGHTS)
            self.current = str(self.rng.choice(names, p=list(MIXED_WEIGHTS.values())))
        return self.current

    def act(self, observation: dict) -> int:
        names = observation["action_names"]
        if self.current == "idle":
            return _index(observation, "IDLE")
        if self.current == "random":
            return int(self.rng.integers(0, len(names)))
        if self.current == "aggressive":
            if "LANE_LEFT" in names and self.rng.uniform() < 0.15:
                return _index(observation, str(self.rng.choice(["LANE_LEFT", "LANE_RIGHT"])))
            return _index(observation, "FASTER")
        ahead = _nearest_ahead_m(observation)  # cautious
        if ahead < 15.0:
            return _index(observation, "SLOWER")
        return _index(observation, "IDLE" if ahead < 30.0 else "FASTER")
