"""The graph's driving environment without the graph: a simulator session in this process.

:class:`SessionDriveEnv` gives what :class:`road_policy_node.graph_env.GraphDriveEnv` gives (the
flat observation, the reward of :mod:`road_policy_node.reward`, a crash's liability) with the
session stepped here and the rules judging a crash on its event here (the labels the ViT judge was
trained on). ``road bench train`` uses it as the limit a graph run is measured against, and the
plan learner's supervised start (:mod:`road_policy_node.plans`) replays seeds with it.
"""

from __future__ import annotations

import gymnasium as gym

from road_policy_node.graph_env import flat_observation, scenario_spaces
from road_policy_node.reward import RewardConfig, reward_terms
from road_sim_node.session import SimConfig, SimSession


class SessionDriveEnv(gym.Env):
    """One session as a gymnasium env. ``reset(seed=N)`` plays simulator seed N; without a seed the
    session's own sequence (its pool, when ``sim_config.seed_pool`` is set)."""

    metadata = {"render_modes": []}

    def __init__(self, sim_config: SimConfig, reward: RewardConfig):
        from kg.judge import in_memory_judge

        super().__init__()
        self.observation_space, self.action_space = scenario_spaces(sim_config.scenario, sim_config.turn_signals)
        self.session = SimSession(sim_config)
        self.reward = reward
        self.judge = in_memory_judge()
        self.episode = -1

    @property
    def action_names(self) -> list[str]:
        return self.session.action_names

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.episode += 1
        result = self.session.reset(self.episode, seed=seed, frame=False)
        return flat_observation(result.observation), {"observation": result.observation}

    def step(self, action):
        result = self.session.step(int(action), frame=False)
        observation = result.observation
        ratio, liability = None, None
        if observation["outcome"] == "crash":
            ratio, liability = self._liability(result.collision)
        terms = reward_terms(observation["reward_terms"], observation["outcome"],
                             ratio if self.reward.mode == "road" else None, self.reward)
        info = {"outcome": observation["outcome"], "sim_episode": observation["episode"],
                "sim_step": observation["step"], "liability_class": liability}
        return (flat_observation(observation), float(terms["total"]), bool(observation["terminated"]),
                bool(observation["truncated"]), info)

    def _liability(self, collision: dict | None) -> tuple[float, str | None]:
        """(ratio, class) of a crash; ratio 1 and no class where the rules decide nothing, as the
        graph's last fallback (the baseline penalty)."""
        if collision is None:
            return 1.0, None
        try:
            fields = self.judge.judge({"schema": "road/collision", "version": 1, **collision}).verdict_fields()
        except Exception:  # noqa: BLE001 - undetermined (AHP Art. 67): the graph's fallback is the baseline penalty
            return 1.0, None
        if fields["liability_ratio"] is None:
            return 1.0, None
        return float(fields["liability_ratio"]), fields["liability_class"]
