"""The driving loop shared by every node that steers the simulator: scripted or learned."""

from __future__ import annotations

from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rclpy.node import Node

from msgs_json import topics
from road.ros_support import MessageGate


class LockStepDriver(Node):
    """Resets, answers every observation with one action naming its step, reports each episode.

    Subclasses choose actions (``choose_action``). With ``episodes`` > 0 the node marks itself
    finished afterwards, which ends a launched graph. Verdicts on the ego's collisions are kept
    so an episode line can say who was responsible.
    """

    def __init__(self, node_name: str, **kwargs):
        super().__init__(node_name, **kwargs)
        self.episodes_wanted = self.declare_parameter(
            "episodes", 0, ParameterDescriptor(description="episodes to drive (0 = until stopped)",
                                               integer_range=[IntegerRange(from_value=0, to_value=10**9, step=1)])
        ).value
        self.first_episode = self.declare_parameter(
            "first_episode", 0, ParameterDescriptor(description="number of the first episode to request")).value
        self.gate = MessageGate(self)
        self.action_pub = self.gate.publisher(topics.ACTION)
        self.gate.subscribe(topics.OBSERVATION, self.on_observation)
        self.gate.subscribe(topics.EPISODE, self.on_episode)
        self.gate.subscribe(topics.VERDICT, self.on_verdict)
        self.episodes_done = 0
        self.outcomes: dict[str, int] = {}
        self.episode_log: list[dict] = []
        self.verdicts: dict[str, dict] = {}
        self.finished = False
        self.episode = self.first_episode
        self._started = False
        self._start_timer = self.create_timer(0.1, self._start_when_connected)

    # --- what subclasses provide -----------------------------------------------------------
    def start_episode(self) -> str:
        """Called before each reset; returns a label for the log."""
        return ""

    def choose_action(self, observation: dict) -> int:
        raise NotImplementedError

    # --- the loop ------------------------------------------------------------------------
    def _start_when_connected(self) -> None:
        # Lock-step needs the simulator listening before the first reset, or it would be lost.
        if self._started or self.action_pub.get_subscription_count() == 0:
            return
        self._started = True
        self._start_timer.cancel()
        self._reset()

    def _reset(self) -> None:
        self.current_label = self.start_episode()
        self.gate.publish(self.action_pub, topics.ACTION, {"command": "reset", "episode": self.episode, "step": 0, "seed": None})

    def on_observation(self, observation: dict) -> None:
        if self.finished or observation["episode"] != self.episode or observation["outcome"] is not None:
            return
        self.gate.publish(self.action_pub, topics.ACTION, {
            "command": "step", "episode": self.episode, "step": observation["step"],
            "action": int(self.choose_action(observation))})

    def on_verdict(self, verdict: dict) -> None:
        self.verdicts[verdict["collision_id"]] = verdict

    def on_episode(self, episode: dict) -> None:
        if self.finished or episode["episode"] != self.episode:
            return
        self.episodes_done += 1
        self.outcomes[episode["outcome"]] = self.outcomes.get(episode["outcome"], 0) + 1
        self.episode_log.append(episode)
        label = f" ({self.current_label})" if self.current_label else ""
        self.get_logger().info(f"episode {episode['episode']}{label}: {episode['outcome']} after {episode['steps']} steps")
        if self.episodes_wanted and self.episodes_done >= self.episodes_wanted:
            self.finished = True
            return
        self.episode += 1
        self._reset()
