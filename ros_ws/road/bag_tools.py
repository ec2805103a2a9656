"""``road bag record|info|play``: rosbag2's verbs for a machine without ros2cli, on MCAP files.

The recorder takes each topic's messages serialized: it writes the CDR bytes as they came over DDS, with
the time it received them (its clock: the wall clock, or simulated time with use_sim_time) and the
publisher's source timestamp, so nothing is decoded and re-encoded on the way. The player
publishes those bytes again, each message when its log time comes (``--rate`` scales the gaps).
The file format is ``road_runtime.bag``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from msgs_json import topics
from road.topic_tools import message_class
from road_runtime.bag import BagError, BagWriter, bag_info, message_definition, read_bag
from road_runtime.publisher_identity import subscribe_with_sender
from road_runtime.ros_support import qos, steady_timer

SKIPPED = ("/rosout", "/parameter_events")
"""What ``road bag record`` without topics leaves out (each node's logs and parameter changes)."""
RECORD_DEPTH = 100
"""Queue of each recorder subscription: deeper than any ROAD publisher's, so a burst is kept."""


def topic_qos(name: str) -> QoSProfile:
    """A ROAD topic's own QoS (at least :data:`RECORD_DEPTH` deep), else reliable, depth 10."""
    known = topics.topic_named(name)
    if known is None:
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
    profile = qos(known)
    profile.depth = max(profile.depth, RECORD_DEPTH)
    return profile


class BagRecorder(Node):
    """Writes the messages of ``topic_names`` (every topic of the graph but :data:`SKIPPED` when
    empty) to ``writer``. ROAD topics are subscribed at once with their known types, before any
    publisher exists; other topics when discovery shows their type (checked twice a second)."""

    def __init__(self, writer: BagWriter, topic_names=(), node_name: str = "road_bag_recorder", **kwargs):
        super().__init__(node_name, **kwargs)
        self.writer = writer
        self.record_all = not topic_names
        self.wanted = {self.resolve_topic_name(name) for name in topic_names}
        self.subscribed: dict[str, str] = {}
        for name in sorted(self.wanted):
            known = topics.topic_named(name)
            if known is not None:
                self._subscribe(name, known.msg_type)
        self._discover()
        steady_timer(self, 0.5, self._discover)

    def offered_qos(self, name: str) -> list[dict]:
        """The QoS of ``name``'s publishers, for the bag's ``offered_qos_profiles``."""
        profiles = []
        for info in self.get_publishers_info_by_topic(name):
            qos = info.qos_profile
            profiles.append({
                "history": qos.history.short_key, "depth": qos.depth, "reliability": qos.reliability.short_key,
                "durability": qos.durability.short_key, "deadline": qos.deadline.nanoseconds,
                "lifespan": qos.lifespan.nanoseconds, "liveliness": qos.liveliness.short_key,
                "liveliness_lease_duration": qos.liveliness_lease_duration.nanoseconds,
                "avoid_ros_namespace_conventions": qos.avoid_ros_namespace_conventions})
        return profiles

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self.subscribed or not types or (self.record_all and name in SKIPPED):
                continue
            if self.record_all or name in self.wanted:
                self._subscribe(name, types[0])

    def _subscribe(self, name: str, type_name: str) -> None:
        try:
            cls = message_class(type_name)
            message_definition(type_name)  # refused now, not at the first message, if it cannot be recorded
        except (LookupError, BagError) as exc:
            self.get_logger().warning(f"not recording {name}: {exc}")
            self.subscribed[name] = type_name  # not asked again
            return

        def record(data: bytes, _gid: bytes, source_time_ns: int) -> None:
            if not self.writer.has_topic(name):
                # The channel is made at the first message: by then the publishers, whose QoS it keeps, exist.
                self.writer.add_topic(name, type_name, offered_qos=self.offered_qos(name))
            self.writer.write(name, type_name, data, self.get_clock().now().nanoseconds, source_time_ns or None)
        # Not rclpy's raw subscription: its message info fails under the EventsExecutor (see publisher_identity).
        subscribe_with_sender(self, cls, name, topic_qos(name), record, with_source_time=True)
        self.subscribed[name] = type_name


def cmd_record(topic_names: list[str], output: str, duration_s: float, use_sim_time: bool = False) -> int:
    from rclpy.parameter import Parameter

    from road.launch import stop_on_signals
    from road.topic_tools import TopicTool

    writer = BagWriter(output)
    topics_recorded = 0
    try:
        with TopicTool("road_bag_record") as tool:
            # use_sim_time: messages are logged at the graph's /clock (0 until the first /clock
            # message), as `ros2 bag record --use-sim-time` logs them; --duration stays wall-clock.
            recorder = BagRecorder(writer, topic_names, context=tool.context,
                                   parameter_overrides=[Parameter("use_sim_time", value=use_sim_time)])
            tool.executor.add_node(recorder)
            print(f"road bag record: recording {'every topic' if not topic_names else ', '.join(sorted(recorder.wanted))} "
                  f"to {output} (Ctrl-C stops)", file=sys.stderr, flush=True)
            start = time.monotonic()
            with stop_on_signals() as state:
                while not state["stop"] and (duration_s <= 0 or time.monotonic() - start < duration_s):
                    tool.executor.spin_once(timeout_sec=0.05)
            topics_recorded = len(recorder.subscribed)
            tool.executor.remove_node(recorder)
            recorder.destroy_node()
    finally:
        path = writer.close()
    print(f"road bag record: {writer.messages} message(s) on {topics_recorded} topic(s) in {path}", file=sys.stderr)
    return 0


def info_text(info: dict) -> str:
    lines = [f"Files:             {info['file']}",
             f"Bag size:          {info['bytes'] / 1024 / 1024:.2f} MiB",
             f"Storage id:        mcap ({info['profile']} profile, {', '.join(info['compression'])} chunks)",
             f"Duration:          {info['duration_s']:.3f}s",
             f"Start:             {info['start_ns'] / 1e9:.9f}",
             f"End:               {info['end_ns'] / 1e9:.9f}",
             f"Messages:          {info['messages']}",
             "Topic information:"]
    width = max((len(name) for name in info["topics"]), default=0)
    for name, topic in info["topics"].items():
        lines.append(f"  {name:<{width}}  {topic['type']:<36}  {topic['messages']:>7} msgs  {topic['encoding']}")
    return "\n".join(lines)


def cmd_info(path: str) -> int:
    print(info_text(bag_info(path)))
    return 0


def cmd_play(path: str, rate: float, topic_names: list[str], wait_s: float) -> int:
    """Publish the bag's messages with their recorded gaps divided by ``rate``; first wait up to
    ``wait_s`` for a subscriber on every topic (the first messages would be lost to late discovery)."""
    if not rate > 0:
        raise ValueError(f"--rate {rate}: expected a positive factor (1 = recorded speed)")
    info = bag_info(path)
    chosen = list(info["topics"]) if not topic_names else [name if name.startswith("/") else "/" + name for name in topic_names]
    missing = [name for name in chosen if name not in info["topics"]]
    if missing:
        raise BagError(f"bag file {path} has no topic {', '.join(missing)}; it has {', '.join(info['topics'])}")
    from road.launch import stop_on_signals
    from road.topic_tools import TopicTool

    sent = 0
    with TopicTool("road_bag_play") as tool:
        publishers = {name: tool.node.create_publisher(message_class(info["topics"][name]["type"]), name, topic_qos(name))
                      for name in chosen}
        tool.spin_for(wait_s, until=lambda: all(p.get_subscription_count() > 0 for p in publishers.values()))
        print(f"road bag play: {path} at {rate:g}x, {sum(info['topics'][n]['messages'] for n in chosen)} message(s) "
              f"over {info['duration_s'] / rate:.1f}s", file=sys.stderr, flush=True)
        with stop_on_signals() as state:
            start, first = time.monotonic(), None
            for message in read_bag(path, topics=chosen):
                first = message.log_time_ns if first is None else first
                due = start + (message.log_time_ns - first) / 1e9 / rate
                while not state["stop"] and time.monotonic() < due:
                    tool.executor.spin_once(timeout_sec=min(0.05, max(0.0, due - time.monotonic())))
                if state["stop"]:
                    break
                publishers[message.topic].publish(message.data)
                sent += 1
            tool.spin_for(0.5)  # reliable delivery of the last messages before the publishers go
    print(f"road bag play: published {sent} message(s)", file=sys.stderr)
    return 0


def register(sub) -> None:
    bag = sub.add_parser("bag", help="record, inspect and play ROS 2 bags (MCAP, rosbag2's format)")
    verbs = bag.add_subparsers(dest="verb", required=True, metavar="VERB")
    record = verbs.add_parser("record", help="record topics to an MCAP bag until Ctrl-C",
                              description="Records the CDR messages of the topics named (all but /rosout and "
                                          "/parameter_events when none is) to an MCAP file that ros2 bag and Foxglove read.")
    record.add_argument("topics", nargs="*", help="topics to record (default: every topic, as they appear)")
    record.add_argument("-o", "--output", required=True, help="bag file to write, e.g. runs/graph.mcap")
    record.add_argument("--duration", type=float, default=0, help="stop after this many seconds (default: Ctrl-C)")
    record.add_argument("--use-sim-time", action="store_true",
                        help="log each message at the simulated time of /clock (the simulator's) instead of the "
                             "wall clock, so the bag replays in simulated time")
    record.set_defaults(func=lambda args: cmd_record(args.topics, args.output, args.duration, args.use_sim_time))
    info = verbs.add_parser("info", help="what a bag holds: duration, topics, types, message counts")
    info.add_argument("file")
    info.set_defaults(func=lambda args: cmd_info(args.file))
    play = verbs.add_parser("play", help="publish a bag's messages again with their recorded timing")
    play.add_argument("file")
    play.add_argument("--rate", type=float, default=1.0, help="speed factor (default 1: recorded timing)")
    play.add_argument("--topics", nargs="+", default=[], help="only these topics")
    play.add_argument("--wait", type=float, default=2.0,
                      help="seconds to wait for subscribers before the first message (default 2)")
    play.set_defaults(func=lambda args: cmd_play(args.file, args.rate, args.topics, args.wait))
