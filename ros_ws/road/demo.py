"""``road demo``: the whole graph on both scenarios.

With the shipped checkpoints (``ros_ws/models``, package data of the node packages) it launches sim + judge (ViT, explained by the
knowledge-graph rules) + policy (act) per scenario, prints one line per episode — for a crash the
verdict and the cited articles —, the Table 6 columns over the demo's episodes, and writes a strip
of key frames of one collision with its verdict drawn on it, and records the run's traffic to
``<out>/demo.mcap`` (every ROAD topic, /clock and /diagnostics: ``road judge replay`` judges it
again). Missing checkpoints are named, with
the command that makes them; ``--driver`` replaces the policy by a scripted driver.
"""

from __future__ import annotations

import json
import sys
import time
from collections import deque
from pathlib import Path

import cv2
import numpy as np
from rclpy.node import Node
from sensor_msgs.msg import Image

from msgs_json import topics
from msgs_json.vocabulary import SCENARIOS
from road.bag_tools import BagRecorder
from road.graph import load_graph, parse_graph
from road.launch import GraphRunner
from road_judge_node.backends import default_model_path
from road_judge_node.judging import describe_verdict
from road_policy_node.lockstep import VerdictWait
from road_runtime import atomic
from road_runtime.bag import BagWriter
from road_runtime.resources import package_path
from road_runtime.ros_support import MessageGate, image_array, qos, stamp_key, steady_timer

DEMO_GRAPH = package_path("road", "launch", "demo.yaml")
STRIP_FRAMES = 4
BAG_NAME = "demo.mcap"
"""The demo's record of every ROAD topic of its run, in ``--out``."""


def describe_party(party: dict) -> str:
    return (f"{party['kind']} #{party['id']} from {party['origin'] or '?'} going {party['turn']} "
            f"({party['region']}, {party['speed_mps']:.1f} m/s, lane priority {party['lane_priority']})")


def describe_collision(collision: dict) -> str:
    impact = collision["impact"]
    return (f"{describe_party(collision['ego'])}  x  {describe_party(collision['other'])}; "
            f"{impact['type'].replace('_', '-')}, striker {impact['striker']}")


class DemoMonitor(Node):
    """Collects episodes, collisions, verdicts and recent frames; prints a line per episode."""

    def __init__(self, context, scenario: str, verdict_wait_s: float = 3.0):
        super().__init__("road_demo_monitor", context=context)
        self.scenario = scenario
        self.verdict_wait_s = verdict_wait_s
        self.gate = MessageGate(self)
        self.frames: deque = deque(maxlen=STRIP_FRAMES + 2)
        self.collisions: dict[str, dict] = {}
        self.verdicts = VerdictWait(verdict_wait_s)
        self.strip_frames: dict[str, list] = {}
        self.waiting: list[dict] = []
        """Episodes not printed yet: each waits for its crash's verdict (up to ``verdict_wait_s``)."""
        self.episodes: list[dict] = []
        self.printed = 0
        self.gate.subscribe(topics.BEV, self.on_frame)
        self.gate.subscribe(topics.COLLISION, self.on_collision)
        self.gate.subscribe(topics.VERDICT, self.verdicts.add)
        self.gate.subscribe(topics.EPISODE, self.on_episode)
        steady_timer(self, 0.05, self.flush)

    def on_frame(self, msg: Image) -> None:
        self.frames.append((stamp_key(msg.header.stamp), image_array(msg).copy()))
        for collision_id, collision in self.collisions.items():
            if collision_id not in self.strip_frames:
                self._keep_strip(collision)

    def on_episode(self, episode: dict) -> None:
        self.waiting.append(episode)
        if episode["collision_id"]:
            self.verdicts.start(episode["collision_id"])

    def on_collision(self, collision: dict) -> None:
        self.collisions[collision["collision_id"]] = collision
        self._keep_strip(collision)

    def _keep_strip(self, collision: dict) -> None:
        stamps = [stamp for stamp, _ in self.frames]
        key = stamp_key(collision["bev_stamp"])
        if key in stamps:
            end = stamps.index(key) + 1
            self.strip_frames[collision["collision_id"]] = [frame for _, frame in list(self.frames)[max(0, end - STRIP_FRAMES):end]]

    def flush(self) -> None:
        still = []
        for episode in self.waiting:
            collision_id = episode["collision_id"]
            if not self.verdicts.settled(collision_id):
                still.append(episode)
                continue
            self.episodes.append(episode)
            line = f"[{self.scenario}] episode {episode['episode']}: {episode['outcome']} after {episode['steps']} steps"
            if collision_id:
                collision = self.collisions.get(collision_id)
                line += f"\n    {describe_collision(collision) if collision else 'collision event missing'}"
                line += f"\n    verdict: {describe_verdict(self.verdicts.get(collision_id))}"
            print(line, flush=True)
        self.waiting = still


def draw_strip(frames: list[np.ndarray], collision: dict, verdict: dict | None, path: Path) -> Path:
    """Key frames side by side, oldest first, with the verdict written under them; the last is the
    frame the collision names, drawn at the impact instant."""
    tiles = [cv2.cvtColor(f, cv2.COLOR_RGB2BGR) for f in frames]
    for index, tile in enumerate(tiles):
        label = "impact" if index == len(tiles) - 1 else f"t-{len(tiles) - 1 - index}"
        cv2.putText(tile, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    strip = np.hstack(tiles)
    lines = [f"{collision['scenario']} {collision['collision_id']}: {collision['impact']['type'].replace('_', '-')}, striker {collision['impact']['striker']}",
             describe_verdict(verdict)]
    wrapped = []
    width_chars = max(40, strip.shape[1] // 9)  # about 8.5 px per character at this font scale
    for line in lines:
        while len(line) > width_chars:
            cut = line.rfind(" ", 0, width_chars)
            cut = cut if cut > 0 else width_chars
            wrapped.append(line[:cut])
            line = line[cut:].lstrip()
        wrapped.append(line)
    panel = np.full((18 * len(wrapped) + 12, strip.shape[1], 3), 30, np.uint8)
    for row, text in enumerate(wrapped):
        cv2.putText(panel, text, (8, 20 + 18 * row), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (235, 235, 235), 1, cv2.LINE_AA)
    image = np.vstack([strip, panel])
    return atomic.write_image(path, image)


def sim_settings_of(policy: Path) -> list[str]:
    """``road_sim.NAME=VALUE`` overrides that give the simulator the observation and episodes the
    policy was trained on (a policy trained with turn signals stops on a table without them)."""
    from road_policy_node.policy_io import load_policy

    metadata = load_policy(policy).metadata
    settings = {"turn_signals": bool(metadata.get("turn_signals", False)),
                "ego_origin": str(metadata.get("ego_origin", "south")), "duration": float(metadata.get("duration", 0.0))}
    return [f"road_sim.{name}={json.dumps(value)}" for name, value in settings.items()]


def demo_specs(scenario: str, args) -> tuple[list, str]:
    """The demo graph: the shipped policy (or a scripted driver) and the ViT judge (or the rules)."""
    policy = package_path("road_policy_node", "models", f"policy_{scenario}_road.pt")
    judge_model = Path(default_model_path(scenario))
    for path, instead in ((policy, "a scripted 'mixed' driver"), (judge_model, "the rule judge")):
        if not path.is_file():
            print(f"[demo] {path} is missing (ros_ws/models/README.md says how to make it); "
                  f"using {instead} instead", file=sys.stderr)
    vit = judge_model.is_file()
    judge = {"kind": "judge", "name": "road_judge", "parameters": {
        "backend": "vit" if vit else "rules", "scenarios": [scenario], "explain_with_rules": vit, "kg_uri": args.kg_uri}}
    sim = {"kind": "sim", "name": "road_sim", "parameters": {"scenario": scenario, "seed": args.seed}}
    if args.driver or not policy.is_file():
        behaviour = args.driver or "mixed"
        driver = {"kind": "driver", "name": "road_driver", "exit_when_finished": True,
                  "parameters": {"driver": behaviour, "episodes": args.episodes, "seed": args.seed}}
        return parse_graph({"nodes": [sim, judge, driver]}, "demo"), f"scripted {behaviour} driver"
    overrides = [f"road_sim.seed={args.seed}", f"road_judge.scenarios=[{scenario}]",
                 f"road_judge.backend={judge['parameters']['backend']}", f"road_judge.explain_with_rules={str(vit).lower()}",
                 f"road_judge.kg_uri={json.dumps(args.kg_uri)}"]  # JSON is YAML: any text stays a string
    overrides += sim_settings_of(policy)
    arguments = {"scenario": scenario, "episodes": str(args.episodes)}  # the policy file follows the scenario
    return load_graph(DEMO_GRAPH, overrides, arguments), f"policy {policy.name}"


def run_demo(args) -> int:
    scenarios = list(SCENARIOS) if args.scenario == "both" else [args.scenario]
    out = Path(args.out)
    bag = BagWriter(out / BAG_NAME)
    try:
        return _run_scenarios(args, scenarios, out, bag)
    finally:
        bag.close()
        print(f"the run's traffic ({bag.messages} messages): {bag.path} (road bag info / play, road judge replay)")


def _run_scenarios(args, scenarios: list[str], out: Path, bag: BagWriter) -> int:
    from road.evaluate import TABLE_HEADER, EvaluationResult, table_row

    rows, strip_written = [], None
    recorded = [topic.name for topic in topics.ALL]
    for scenario in scenarios:
        specs, driver = demo_specs(scenario, args)
        print(f"== {scenario}: sim + judge + {driver}, {args.episodes} episodes ==", flush=True)
        monitors = []
        extra = [lambda ctx: monitors.append(DemoMonitor(ctx, scenario)) or monitors[-1],
                 lambda ctx: BagRecorder(bag, recorded, context=ctx)]
        with GraphRunner(specs, extra_nodes=extra) as runner:
            reason = runner.spin(timeout_s=900, drain_s=0.5)
            monitor = monitors[0]
            end = time.monotonic() + monitor.verdict_wait_s + 0.5
            while monitor.waiting and time.monotonic() < end:
                runner.executor.spin_once(timeout_sec=0.05)
            monitor.flush()
        if reason != "finished":
            print(f"[demo] {scenario} stopped: {reason}", file=sys.stderr)
            return 1
        result = EvaluationResult(scenario, driver)
        for episode in monitor.episodes:
            result.record({"outcome": episode["outcome"], "verdict": monitor.verdicts.get(episode["collision_id"])})
        rows.append(result)
        if strip_written is None:
            for collision_id, frames in monitor.strip_frames.items():
                strip_written = draw_strip(frames, monitor.collisions[collision_id], monitor.verdicts.get(collision_id),
                                           out / f"collision_{scenario}.png")
                break
    print("\nTable 6 columns over the demo's episodes (CR TO SU OR over episodes, PR SH SE over judged crashes):")
    print(TABLE_HEADER.replace("| policy |", "| scenario / driver |"))
    for result in rows:
        print(table_row(result).replace(f"| {result.policy} |", f"| {result.scenario} / {result.policy} |", 1))
    if strip_written:
        print(f"\nkey frames of one collision with its verdict: {strip_written}")
    else:
        print("\nno collision happened, so no key-frame strip was written")
    return 0
