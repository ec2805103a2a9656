"""``road bench judge``: how fast the judge answers, alone and over DDS.

(1) ViT latency per collision frame: ``LiabilityClassifier.predict`` on BEV frames of real
collisions, one at a time (p50, p99). (2) End to end: the sim node and the judge node each in their
own process, a scripted aggressive driver and a listener in this process; latency from the
collision's ``bev_stamp`` (taken by the sim once the step is simulated, before it renders and
publishes the frame and the event) to the verdict's arrival here, over DDS. The simulator runs as it
does in training (``road policy train``): the vector core, impact frames only (``--frame-every 0``);
``--frame-every 1`` measures a graph that also streams a frame every step, as ``road demo`` does.
Goal (issue 14): p99 at most 15 ms end to end.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
from rclpy.node import Node

from msgs_json import topics
from msgs_json.vocabulary import SCENARIOS
from road_runtime.ros_support import MessageGate


GOAL_P99_MS = 15.0


def percentiles(values_ms: list[float]) -> str:
    values = np.asarray(values_ms)
    return (f"n={len(values)} p50={np.percentile(values, 50):.2f} ms p90={np.percentile(values, 90):.2f} ms "
            f"p99={np.percentile(values, 99):.2f} ms p99.9={np.percentile(values, 99.9):.2f} ms "
            f"max={values.max():.2f} ms (#{int(values.argmax())})")


def collision_frames(scenario: str, count: int, seed: int) -> list[np.ndarray]:
    from road_sim_node.scripted import ScriptedDriver
    from road_sim_node.session import SimConfig, SimSession

    # The frames are the judge's input; any core gives the same episodes (road bench equivalence).
    session = SimSession(SimConfig(scenario=scenario, seed=seed, density=1.5, core="vector"))
    driver = ScriptedDriver("aggressive", seed)
    frames, episode = [], 0
    while len(frames) < count:
        result = session.reset(episode)
        driver.start_episode()
        while not session.done:
            result = session.step(driver.act(result.observation), frame=False)
            if result.collision:
                frames.append(result.bev)
        episode += 1
    return frames


def bench_vit(scenario: str, frames: list[np.ndarray], test_time_turns: bool) -> list[float]:
    from road_judge_node.backends import default_model_path
    from road_judge_node.classifier import LiabilityClassifier

    classifier = LiabilityClassifier.load(default_model_path(scenario), test_time_turns=test_time_turns)
    classifier.predict(frames[0])  # first call allocates; not a steady-state figure
    latencies = []
    for frame in frames:
        start = time.perf_counter()
        classifier.predict(frame)
        latencies.append((time.perf_counter() - start) * 1000)
    return latencies


class VerdictTimer(Node):
    """Listens to collisions and verdicts; per verdict it keeps the time from the collision's BEV
    stamp to the verdict's arrival, and to the collision event's own arrival here (the simulator's
    rendering and publishing plus one DDS hop: what the judge cannot be faster than)."""

    def __init__(self, context):
        super().__init__("road_bench_verdicts", context=context)
        self.gate = MessageGate(self)
        self.latencies_ms: list[float] = []
        self.event_ms: list[float] = []
        self.backend_ms: list[float] = []
        self.errors = 0
        self.gate.subscribe(topics.VERDICT, self.on_verdict)
        self.events: dict[str, tuple[int, int]] = {}
        """collision id -> (BEV stamp, arrival time here), in ns since the epoch."""
        self.gate.subscribe(topics.COLLISION, self.on_collision)

    def on_collision(self, collision: dict) -> None:
        stamp = collision["bev_stamp"]
        self.events[collision["collision_id"]] = (stamp["sec"] * 1_000_000_000 + stamp["nanosec"], time.time_ns())

    def on_verdict(self, verdict: dict) -> None:
        now = time.time_ns()
        if verdict["error"]:
            self.errors += 1
            return
        event = self.events.pop(verdict["collision_id"], None)
        if event is None:
            return
        stamp, arrived = event
        self.latencies_ms.append((now - stamp) / 1e6)
        self.event_ms.append((arrived - stamp) / 1e6)
        self.backend_ms.append(verdict["latency_ms"])


def bench_end_to_end(scenario: str, count: int, seed: int, backend: str, core: str = "vector",
                     frame_every: int = 0) -> VerdictTimer:
    from road.graph import NodeSpec, parse_graph
    from road.launch import GraphRunner, freeze_startup_heap, start_node_process
    from road_runtime.processes import stop_children

    children = [
        start_node_process(NodeSpec("sim", "road_sim", "", {"scenario": scenario, "seed": seed, "density": 1.5,
                                                             "core": core, "frame_every": frame_every}),
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL),
        start_node_process(NodeSpec("judge", "road_judge", "", {"backend": backend, "scenarios": [scenario]}),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True),
    ]
    timers = []
    try:
        specs = parse_graph({"nodes": [{"kind": "driver", "parameters": {"driver": "aggressive", "seed": seed}}]})
        with GraphRunner(specs, extra_nodes=[lambda ctx: timers.append(VerdictTimer(ctx)) or timers[-1]]) as runner:
            timer = timers[0]
            freeze_startup_heap()
            reason = runner.spin(timeout_s=900, until=lambda: len(timer.latencies_ms) >= count
                                 or any(c.poll() is not None for c in children))
        if reason != "condition" or len(timer.latencies_ms) < count:
            judge_err = children[1].stderr.read()[-1500:] if children[1].poll() is not None else ""
            raise RuntimeError(f"end-to-end bench stopped early ({reason}); {len(timer.latencies_ms)} verdicts. {judge_err}")
        return timer
    finally:
        stop_children(children, grace_s=10)


def bench_judge(args) -> int:
    scenarios = list(SCENARIOS) if args.scenario == "both" else [args.scenario]
    for scenario in scenarios:
        print(f"[bench judge] {scenario}: ViT on {args.collisions} collision frames ...", file=sys.stderr, flush=True)
        frames = collision_frames(scenario, args.collisions, args.seed)
        print(f"{scenario:<13} ViT predict, one pass:            {percentiles(bench_vit(scenario, frames, False))}"
              "  (what the judge node runs)")
        print(f"{scenario:<13} ViT predict, test-time turns:     {percentiles(bench_vit(scenario, frames, True))}")
        print(f"[bench judge] {scenario}: end to end over DDS ({args.backend} judge; {args.core} core, frame_every "
              f"{args.frame_every}) ...", file=sys.stderr, flush=True)
        timer = bench_end_to_end(scenario, args.collisions, args.seed, args.backend, args.core, args.frame_every)
        print(f"{scenario:<13} stamp -> collision event here:   {percentiles(timer.event_ms)}  (sim render/publish, one hop)")
        print(f"{scenario:<13} judge node, receipt -> verdict:  {percentiles(timer.backend_ms)}")
        print(f"{scenario:<13} collision event -> verdict (DDS): {percentiles(timer.latencies_ms)}"
              f"  goal p99 <= {GOAL_P99_MS:g} ms: {'met' if np.percentile(timer.latencies_ms, 99) <= GOAL_P99_MS else 'NOT met'}")
    return 0
