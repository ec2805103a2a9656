"""The one place where ROAD's topic names, message types, schemas and QoS live.

Names are relative (no leading namespace; ROS's own /diagnostics and /clock excepted), so a node started in namespace ``/car1`` publishes
``/car1/road/sim/bev``; several simulators can then feed one learner. QoS is a decision per topic:
every topic is reliable, the BEV frames with a short queue (the judge needs the exact frame a
collision names, and Fast DDS drops large best-effort frames), events with a deep one.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Topic:
    name: str
    """Topic name relative to the node's namespace."""
    msg_type: str
    """ROS interface as 'package/msg/Type'."""
    schema: str | None
    """JSON Schema id of the payload (std_msgs/String topics only)."""
    reliable: bool
    """RELIABLE (events) or BEST_EFFORT (frames)."""
    depth: int
    """History depth of the QoS profile."""
    max_bytes: int = 0
    """Largest payload a receiver parses (JSON topics; bigger ones are rejected unread). Sized at
    about 20x the largest message ROAD itself sends on the topic."""


KIB = 1024
ACTION = Topic("road/policy/action", "std_msgs/msg/String", "road/action", True, 10, 4 * KIB)
ACTION_BATCH = Topic("road/policy/action_batch", "std_msgs/msg/String", "road/action_batch", True, 10, 64 * KIB)
"""Commands to several of a simulator's environments in one message (the learner's transport)."""
BEV = Topic("road/sim/bev", "sensor_msgs/msg/Image", None, True, 4)
OBSERVATION = Topic("road/sim/observation", "std_msgs/msg/String", "road/observation", True, 10, 64 * KIB)
OBSERVATION_BATCH = Topic("road/sim/observation_batch", "std_msgs/msg/String", "road/observation_batch", True, 10,
                          512 * KIB)
"""The answer to an action batch: one observation per command applied."""
COLLISION = Topic("road/sim/collision", "std_msgs/msg/String", "road/collision", True, 50, 256 * KIB)
EPISODE = Topic("road/sim/episode", "std_msgs/msg/String", "road/episode", True, 50, 16 * KIB)
LIABILITY = Topic("road/judge/liability", "std_msgs/msg/Float32", None, True, 50)
VERDICT = Topic("road/judge/verdict", "std_msgs/msg/String", "road/verdict", True, 50, 256 * KIB)
DIAGNOSTICS = Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray", None, True, 100)
"""Every node's message counts (accepted, rejected by kind, last rejection), where ROS's
diagnostic tools (rqt_runtime_monitor, diagnostic_aggregator) look for them: absolute, shared by
all namespaces, each status named by its node."""
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock", None, True, 10)
"""Simulated time, published by the simulator; nodes started with use_sim_time=true follow it.
Absolute, as ROS's time source expects."""

ALL = (ACTION, ACTION_BATCH, BEV, OBSERVATION, OBSERVATION_BATCH, COLLISION, EPISODE, LIABILITY, VERDICT, DIAGNOSTICS, CLOCK)


def topic_named(name: str, among=ALL) -> Topic | None:
    """The ROAD topic (of ``among``) a resolved name is: a relative one in any namespace
    ('/car1/road/sim/bev'), an absolute one only as itself; None for any other name."""
    for topic in among:
        if topic.name.startswith("/"):
            if name == topic.name:
                return topic
        elif name == "/" + topic.name or name.endswith("/" + topic.name):
            return topic
    return None
