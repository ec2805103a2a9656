"""The responsibility-oriented reward (paper Sec. 3.3, Table 3), ROS-free.

Step terms reward progress along the route, staying near the lane centre and speed; terminal terms
reward arrival and punish leaving the road. A crash costs ``lambda * P_baseline * liability_ratio``
in ROAD mode (ratio from the judge: 1 primary, 0.5 shared, 0 secondary), and ``P_baseline``
whatever the responsibility in the baseline. Every term is returned separately so a reviewer can
audit each step.
"""

from __future__ import annotations

from dataclasses import dataclass

REWARD_MODES = ("road", "baseline")


@dataclass
class RewardConfig:
    """Coefficients of the reward; defaults are the paper's values."""

    mode: str = "road"
    """road: crash penalty scaled by the ego's liability ratio; baseline: uniform crash penalty."""
    alpha_distance: float = 0.1
    """Per metre advanced along the route (alpha_d)."""
    alpha_centre: float = 0.01
    """Per step, times (1 - lateral deviation / road width) (alpha_c)."""
    alpha_speed: float = 0.1
    """Per step, times speed / maximum speed (alpha_s)."""
    arrival: float = 40.0
    """On reaching the destination."""
    crash_baseline: float = -20.0
    """P_baseline: the crash penalty of the baseline, scaled by lambda * ratio in ROAD mode."""
    responsibility_weight: float = 1.0
    """lambda."""
    early_termination: float = -20.0
    """On leaving the road or the route, which ends the episode (charged once)."""

    def __post_init__(self):
        if self.mode not in REWARD_MODES:
            raise ValueError(f"reward mode must be one of {REWARD_MODES}, got {self.mode!r}")


TERM_NAMES = ("distance", "centre", "speed", "arrival", "crash", "early_termination")


def reward_terms(terms: dict, outcome: str | None, liability_ratio: float | None, config: RewardConfig) -> dict:
    """Reward terms of one step.

    ``terms``: the observation's ``reward_terms`` (road/observation schema); ``outcome``: the
    observation's outcome; ``liability_ratio``: the judge's ratio for a crash step (required in
    ROAD mode when the outcome is a crash).
    """
    width = max(terms["road_width_m"], 1e-6)
    result = {
        "distance": config.alpha_distance * terms["progress_m"],
        "centre": config.alpha_centre * (1.0 - min(terms["lateral_deviation_m"] / width, 1.0)),
        "speed": config.alpha_speed * max(0.0, terms["speed_mps"]) / terms["speed_max_mps"],
        "arrival": config.arrival if outcome == "arrival" else 0.0,
        "crash": 0.0,
        "early_termination": config.early_termination if outcome in ("off_road", "off_route") else 0.0,
    }
    if outcome == "crash":
        if config.mode == "baseline":
            result["crash"] = config.crash_baseline
        else:
            if liability_ratio is None:
                raise ValueError("a crash step in ROAD mode needs the judge's liability ratio")
            result["crash"] = config.responsibility_weight * config.crash_baseline * float(liability_ratio)
    result["total"] = sum(result[name] for name in TERM_NAMES)
    return result

