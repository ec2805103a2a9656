"""``road_judge_node``: publishes a liability verdict for every collision event.

On each ``road/sim/collision`` it takes the BEV frame the event names (``bev_stamp``; topics are
independent streams, so the frame may arrive just after the event and is waited for up to
``frame_wait_s``), runs the backend, and publishes ``road/judge/liability`` (Float32 ratio) and
``road/judge/verdict`` (JSON). A frame of the wrong size or encoding, a missing frame or a backend
failure gives an error verdict naming the problem; the node stays up. A missing or corrupt model
file stops start-up with a message naming the file.
"""

from __future__ import annotations

import time
from collections import OrderedDict

from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from sensor_msgs.msg import Image
from std_msgs.msg import Float32

from msgs_json import topics
from msgs_json.vocabulary import SCENARIOS
from road_runtime.ros_support import (WARN_EVERY_S, MessageGate, check_image, declare_seconds, image_array, qos, quote,
                                       stamp_key, steady_timer)
from road_judge_node.backends import BackendError, RulesBackend, VitBackend, default_model_path
from road_judge_node.judging import error_verdict, failure_reason, judge_collision

FRAMES_KEPT = 16
"""BEV frames remembered for late collision events (the sim publishes one per policy step)."""


class JudgeNode(Node):
    def __init__(self, node_name: str = "road_judge", **kwargs):
        super().__init__(node_name, **kwargs)
        read_only = dict(read_only=True)
        backend = self.declare_parameter("backend", "vit", ParameterDescriptor(
            description="vit (the ViT on the BEV frame) or rules (the knowledge graph on the event's facts)", **read_only)).value
        model_paths = {
            scenario: self.declare_parameter(f"model_{scenario}", default_model_path(scenario), ParameterDescriptor(
                description=f"ViT checkpoint for the {scenario} scenario", **read_only)).value
            for scenario in SCENARIOS
        }
        scenarios = self.declare_parameter("scenarios", list(SCENARIOS), ParameterDescriptor(
            description="scenarios to load ViT models for", **read_only)).value
        device = self.declare_parameter("device", "cpu", ParameterDescriptor(description="torch device of the ViT", **read_only)).value
        test_time_turns = self.declare_parameter("test_time_turns", False, ParameterDescriptor(
            description="vit backend: average the ViT over the map's label-preserving quarter turns (2 passes at the "
                        "intersection, 4 on the roundabout, one batch; a few ms slower, and no more accurate for the "
                        "shipped models)", **read_only)).value
        kg_uri = self.declare_parameter("kg_uri", "", ParameterDescriptor(
            description="rules backend: bolt:// URI of a Neo4j/FalkorDB server ('' = start the embedded FalkorDB, "
                        "'memory' = the KG files without a server)", **read_only)).value
        explain = self.declare_parameter("explain_with_rules", False, ParameterDescriptor(
            description="vit backend: also run the rules on the event's facts and attach their grade and cited "
                        "articles as the verdict's explanation (the ViT alone decides the ratio)", **read_only)).value
        self.frame_wait_s = declare_seconds(
            self, "frame_wait_s", 1.0, "how long a collision waits for its BEV frame before an error verdict", 10.0)
        kg_timeout_s = declare_seconds(
            self, "kg_timeout_s", 1.0, "rules over Bolt: longest a judgement or explanation waits for the graph "
            "server before an error verdict (or a verdict without explanation); keep it below the drivers' "
            "verdict_wait_s (2 s)", 30.0)
        self.explainer = None
        if backend == "vit":
            self.backend = VitBackend({s: model_paths[s] for s in scenarios}, device=device,
                                      test_time_turns=test_time_turns)
            if explain:
                self.explainer = RulesBackend(kg_uri or None, kg_timeout_s)
        elif backend == "rules":
            self.backend = RulesBackend(kg_uri or None, kg_timeout_s)
        else:
            raise BackendError(f"backend must be 'vit' or 'rules', got {backend!r}")
        self.gate = MessageGate(self)
        self.frames: OrderedDict = OrderedDict()
        self.rejected_frames: OrderedDict = OrderedDict()
        """stamp -> why the frame was rejected, for the last FRAMES_KEPT bad frames."""
        self.pending: list[tuple[float, dict]] = []
        self.verdicts = 0
        self.errors = 0
        self._last_error_log = -WARN_EVERY_S
        self.gate.subscribe(topics.BEV, self.on_frame)
        self.gate.subscribe(topics.COLLISION, self.on_collision)
        # Publishers after the subscriptions: a driver waits for verdicts once it sees this node's verdict
        # publisher, and a collision it sends from then on must find the subscription already there.
        self.verdict_pub = self.gate.publisher(topics.VERDICT)
        self.liability_pub = self.gate.publisher(topics.LIABILITY)
        steady_timer(self, 0.02, self._expire_pending)
        self.get_logger().info(f"judge ready: backend {backend}")

    def on_frame(self, msg: Image) -> None:
        key = stamp_key(msg.header.stamp)
        try:
            check_image(msg)  # a frame no collision could be judged on is rejected now, not kept
        except ValueError as exc:
            self.rejected_frames[key] = str(exc)  # a collision naming it gets this reason at once
            while len(self.rejected_frames) > FRAMES_KEPT:
                self.rejected_frames.popitem(last=False)
            if self.pending:
                self._judge_ready()
            raise
        self.frames[key] = msg
        while len(self.frames) > FRAMES_KEPT:
            self.frames.popitem(last=False)
        if self.pending:
            self._judge_ready()

    def on_collision(self, collision: dict) -> None:
        self.pending.append((time.perf_counter(), collision))
        self._judge_ready()

    def _judge_ready(self) -> None:
        waiting = []
        for received, collision in self.pending:
            key = stamp_key(collision["bev_stamp"])
            frame = self.frames.get(key)
            if frame is None and self.backend.needs_frame and key in self.rejected_frames:
                self._publish_error(received, collision, f"its BEV frame was rejected: {self.rejected_frames[key]}")
            elif frame is None and self.backend.needs_frame:
                waiting.append((received, collision))
            else:
                self._judge(received, collision, frame)
        self.pending = waiting

    def _expire_pending(self) -> None:
        now = time.perf_counter()
        still = []
        for received, collision in self.pending:
            if now - received > self.frame_wait_s:
                stamp = collision["bev_stamp"]
                self._publish_error(received, collision,
                                    f"no BEV frame with stamp {stamp['sec']}.{stamp['nanosec']:09d} arrived within {self.frame_wait_s}s")
            else:
                still.append((received, collision))
        self.pending = still

    def _judge(self, received: float, collision: dict, frame_msg) -> None:
        try:
            frame = None if frame_msg is None else image_array(frame_msg)
            verdict = judge_collision(self.backend, collision, frame, received, self.explainer, self._explain_failed)
        except Exception as exc:  # a bad frame or a backend failure must not take the judge down
            self._publish_error(received, collision, failure_reason(exc))
            return
        self.gate.publish(self.verdict_pub, topics.VERDICT, verdict)
        self.liability_pub.publish(Float32(data=float(verdict["liability_ratio"])))
        self.verdicts += 1

    def _explain_failed(self, collision: dict, exc: Exception) -> None:
        self.get_logger().warning(f"no rule explanation for {collision['collision_id']}: {exc}")

    def _publish_error(self, received: float, collision: dict, reason: str) -> None:
        self.errors += 1
        now = time.monotonic()
        if now - self._last_error_log >= WARN_EVERY_S:  # a flood of bad events must not fill the disk
            self._last_error_log = now
            self.get_logger().error(f"no verdict for {quote(collision['collision_id'], 80)}: {quote(reason, 400)} "
                                    f"(error verdicts so far: {self.errors})")
        verdict = error_verdict(self.backend.name, collision, reason, received)
        self.gate.publish(self.verdict_pub, topics.VERDICT, verdict)

    def destroy_node(self):
        for backend in (getattr(self, "backend", None), getattr(self, "explainer", None)):
            close = getattr(backend, "close", None)
            if close:
                close()
        return super().destroy_node()


def main(args=None) -> int:
    """``ros2 run road_judge_node judge``."""
    from road_runtime.node_main import run_node_main

    return run_node_main(JudgeNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
