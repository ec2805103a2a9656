"""``road_driver``: drives the simulator with a scripted behaviour, episode after episode.

The lock-step counterpart of ``road_sim_node``: it resets, answers every observation with one
action naming that observation's step, and reports each episode's outcome. With ``episodes`` > 0
it marks itself finished afterwards, which ends a launched graph.
"""

from __future__ import annotations

from rcl_interfaces.msg import IntegerRange, ParameterDescriptor
from rclpy.node import Node

from msgs_json import topics
from road.ros_support import MessageGate
from road_policy_node.scripted import DRIVERS, ScriptedDriver


class DriverNode(Node):
    def __init__(self, node_name: str = "road_driver", **kwargs):
        super().__init__(node_name, **kwargs)
        behaviour = self.declare_parameter(
            "driver", "mixed", ParameterDescriptor(description=f"ego behaviour: one of {DRIVERS}", read_only=True)
        ).value
        self.episodes_wanted = self.declare_parameter(
            "episodes", 0, ParameterDescriptor(description="episodes to drive (0 = until stopped)",
                                               integer_range=[IntegerRange(from_value=0, to_value=10**9, step=1)])
        ).value
        seed = self.declare_parameter("seed", 0, ParameterDescriptor(description="seed of the behaviour's randomness")).value
        self.first_episode = self.declare_parameter(
            "first_episode", 0, ParameterDescriptor(description="number of the first episode to request")).value
        self.driver = ScriptedDriver(behaviour, seed)
        self.gate = MessageGate(self)
        self.action_pub = self.gate.publisher(topics.ACTION)
        self.gate.subscribe(topics.OBSERVATION, self.on_observation)
        self.gate.subscribe(topics.EPISODE, self.on_episode)
        self.episodes_done = 0
        self.outcomes: dict[str, int] = {}
        self.finished = False
        self.episode = self.first_episode
        self._started = False
        self._start_timer = self.create_timer(0.1, self._start_when_connected)

    def _start_when_connected(self) -> None:
        # Lock-step needs the simulator listening before the first reset, or it would be lost.
        if self._started or self.action_pub.get_subscription_count() == 0:
            return
        self._started = True
        self._start_timer.cancel()
        self._reset()

    def _reset(self) -> None:
        behaviour = self.driver.start_episode()
        self.get_logger().debug(f"episode {self.episode}: driving {behaviour}")
        self.gate.publish(self.action_pub, topics.ACTION, {"command": "reset", "episode": self.episode, "step": 0, "seed": None})

    def on_observation(self, observation: dict) -> None:
        if self.finished or observation["episode"] != self.episode:
            return
        if observation["outcome"] is None:
            action = self.driver.act(observation)
            self.gate.publish(self.action_pub, topics.ACTION, {
                "command": "step", "episode": self.episode, "step": observation["step"], "action": action})

    def on_episode(self, episode: dict) -> None:
        if self.finished or episode["episode"] != self.episode:
            return
        self.episodes_done += 1
        self.outcomes[episode["outcome"]] = self.outcomes.get(episode["outcome"], 0) + 1
        self.get_logger().info(
            f"episode {episode['episode']} ({self.driver.current}): {episode['outcome']} after {episode['steps']} steps")
        if self.episodes_wanted and self.episodes_done >= self.episodes_wanted:
            self.finished = True
            return
        self.episode += 1
        self._reset()
