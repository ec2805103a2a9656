"""What every ROAD node shares: QoS per topic, JSON publish/receive through the one codec, images.

A received message that fails validation is logged with its field path and reason, counted, and
announced on ``/road/diagnostics``; the callback that asked for it gets ``None`` and the node keeps
running.
"""

from __future__ import annotations

import numpy as np
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Image
from std_msgs.msg import Float32, String

from msgs_json import codec, topics
from msgs_json.codec import MessageError

MESSAGE_CLASSES = {"std_msgs/msg/String": String, "std_msgs/msg/Float32": Float32, "sensor_msgs/msg/Image": Image}


def qos(topic: topics.Topic) -> QoSProfile:
    reliability = ReliabilityPolicy.RELIABLE if topic.reliable else ReliabilityPolicy.BEST_EFFORT
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=topic.depth, reliability=reliability)


class MessageGate:
    """Validates JSON payloads in and out of one node, and accounts for rejections."""

    def __init__(self, node: Node):
        self.node = node
        self.rejected: dict[str, int] = {}
        self._diagnostics = node.create_publisher(String, topics.DIAGNOSTICS.name, qos(topics.DIAGNOSTICS))

    def publisher(self, topic: topics.Topic):
        return self.node.create_publisher(MESSAGE_CLASSES[topic.msg_type], topic.name, qos(topic))

    def subscribe(self, topic: topics.Topic, callback):
        """Subscribe ``callback(payload: dict)`` to a JSON topic; invalid messages never reach it."""
        def receive(msg: String) -> None:
            payload = self.decode(topic, msg.data)
            if payload is not None:
                callback(payload)
        return self.node.create_subscription(String, topic.name, receive, qos(topic))

    def decode(self, topic: topics.Topic, text: str) -> dict | None:
        try:
            return codec.decode(text, topic.schema)
        except MessageError as error:
            self.reject(topic.name, error.field, error.reason)
            return None

    def reject(self, topic_name: str, field: str, reason: str) -> None:
        """Log, count and announce one rejected message."""
        resolved = self.node.resolve_topic_name(topic_name)
        total = self.rejected[resolved] = self.rejected.get(resolved, 0) + 1
        self.node.get_logger().warning(f"rejected message on {resolved}: {field}: {reason} (rejected so far: {total})")
        diagnostic = {"node": self.node.get_fully_qualified_name(), "topic": resolved, "field": field,
                      "reason": reason[:500], "rejected_total": total}
        self._diagnostics.publish(String(data=codec.encode(topics.DIAGNOSTICS.schema, diagnostic)))

    @staticmethod
    def publish(publisher, topic: topics.Topic, payload: dict) -> None:
        publisher.publish(String(data=codec.encode(topic.schema, payload)))


def image_message(frame: np.ndarray, stamp: dict, frame_id: str = "road_bev") -> Image:
    """rgb8 ``sensor_msgs/Image`` of an H x W x 3 uint8 array."""
    if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
        raise ValueError(f"expected an HxWx3 uint8 frame, got {frame.dtype} {frame.shape}")
    msg = Image()
    msg.header.stamp.sec = int(stamp["sec"])
    msg.header.stamp.nanosec = int(stamp["nanosec"])
    msg.header.frame_id = frame_id
    msg.height, msg.width = int(frame.shape[0]), int(frame.shape[1])
    msg.encoding = "rgb8"
    msg.is_bigendian = 0
    msg.step = msg.width * 3
    msg.data = frame.tobytes()
    return msg


def image_array(msg: Image) -> np.ndarray:
    """The H x W x 3 array of an rgb8 image; ValueError naming what is wrong otherwise."""
    if msg.encoding != "rgb8":
        raise ValueError(f"image encoding is {msg.encoding!r}, expected 'rgb8'")
    expected = msg.height * msg.width * 3
    if msg.step != msg.width * 3 or len(msg.data) != expected:
        raise ValueError(f"image data is {len(msg.data)} bytes with step {msg.step}, expected {expected} for {msg.width}x{msg.height} rgb8")
    return np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(msg.height, msg.width, 3)


def stamp_key(stamp) -> tuple:
    """Comparable key of a builtin_interfaces/Time or a {'sec', 'nanosec'} dict."""
    if isinstance(stamp, dict):
        return int(stamp["sec"]), int(stamp["nanosec"])
    return int(stamp.sec), int(stamp.nanosec)


def declare_seconds(node, name: str, default: float, description: str, maximum: float) -> float:
    """A read-only duration parameter in [0, maximum] seconds; an integer (a YAML ``5``) is taken as 5.0.

    rclpy refuses an INTEGER for a DOUBLE parameter, so the parameter is declared with dynamic typing
    and cast here; a value that is not a number or out of range is a ValueError naming the parameter.
    """
    from rcl_interfaces.msg import ParameterDescriptor

    value = node.declare_parameter(name, float(default), ParameterDescriptor(
        description=f"{description} [s, 0 to {maximum:g}]", read_only=True, dynamic_typing=True)).value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= float(value) <= maximum:
        raise ValueError(f"parameter {name}={value!r} is invalid: expected seconds in [0, {maximum:g}]")
    return float(value)
