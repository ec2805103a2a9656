"""A test node that records what it receives and publishes JSON commands (launch_testing_ros style)."""

from __future__ import annotations

import time
from collections import deque

from rclpy.node import Node
from std_msgs.msg import String

from msgs_json import codec, topics
from road_runtime.ros_support import MESSAGE_CLASSES, diagnostic_counts, qos


class Probe(Node):
    def __init__(self, context, watch=(topics.BEV, topics.OBSERVATION, topics.COLLISION, topics.EPISODE, topics.DIAGNOSTICS), namespace=None):
        super().__init__("road_test_probe", context=context, namespace=namespace)
        self.received = {t.name: deque(maxlen=500) for t in watch}
        """The last 500 messages per topic; count arrivals with ``arrivals``, which the cap does not stop."""
        self.arrivals = {t.name: 0 for t in watch}
        for topic in watch:
            self.create_subscription(MESSAGE_CLASSES[topic.msg_type], topic.name,
                                     lambda msg, name=topic.name: self._take(name, msg), qos(topic))
        self.action_pub = self.create_publisher(String, topics.ACTION.name, qos(topics.ACTION))

    def _take(self, name: str, msg) -> None:
        self.received[name].append(msg)
        self.arrivals[name] += 1

    def payloads(self, topic) -> list[dict]:
        return [codec.decode(m.data, topic.schema) for m in self.received[topic.name]]

    def diagnostics(self, node: str, topic: str) -> list[dict]:
        """The counts of ``node`` on ``topic`` in each /diagnostics array received that has them."""
        found = [diagnostic_counts(array).get((node, topic)) for array in self.received[topics.DIAGNOSTICS.name]]
        return [counts for counts in found if counts is not None]

    def send_raw(self, text: str) -> None:
        self.action_pub.publish(String(data=text))

    def send(self, **command) -> None:
        self.send_raw(codec.encode("road/action", {"seed": None, **command}))


def spin_until(executor, condition, timeout_s: float = 20.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
        if condition():
            return True
    return False
