"""``road bench sim``: what each simulation core gains and what the session and the graph cost, in one run.

The same work in three ways, same seeds, same action sequence, episodes reset as they end (the first
reset, with map drawing, imports and kernel loading, is not timed):

1. the environment alone on every core (stock, fast, vector), played in alternating rounds so that
   a machine whose load changes slows all cores alike; steps/s by the wall clock and by this
   process's CPU time (the ratio that a loaded machine disturbs least);
2. the ROS-free session on ``--core``, the way the sim node drives it (frames wanted, as when the
   frame topic has a subscriber), each message encoded and published to a subscriber in this
   process: the time per step split into environment, impact capture (the observer's per-frame
   bookkeeping and the collision payload), rendering, payloads, encoding and publishing; once with
   a frame every step (``frame_every`` 1, a viewer attached) and once with impact frames only
   (``frame_every`` 0, as ``road policy train`` runs its simulators);
3. the sim node on ``--core`` in its own process driven over DDS by this process, each action waiting
   for the observation, the BEV frame (when one is due) and, on a crash, the collision event.
"""

from __future__ import annotations

import subprocess
import sys
import time

from msgs_json.vocabulary import CORES, SCENARIOS
from road_runtime.processes import resident_mb
from road_sim_node.equivalence import action_sequence, interleaved_speeds
from road_sim_node.session import SimConfig, SimSession, StepCosts

SESSION_GOAL = 0.10
"""Session overhead (everything but the environment) per step, as a share of the environment's time."""


def measure_session(config: SimConfig, steps: int) -> tuple[float, StepCosts]:
    """Steps/s of the session driven as the sim node drives it, and its cost split per step."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import Image
    from std_msgs.msg import String

    from msgs_json import codec, topics
    from road_runtime.ros_support import image_message, qos

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("road_bench_session", context=context)
    listener = rclpy.create_node("road_bench_listener", context=context)
    try:
        publishers = {topic.name: node.create_publisher(Image if topic is topics.BEV else String, topic.name, qos(topic))
                      for topic in (topics.BEV, topics.OBSERVATION, topics.COLLISION, topics.EPISODE)}
        for topic in (topics.BEV, topics.OBSERVATION, topics.COLLISION, topics.EPISODE):
            listener.create_subscription(Image if topic is topics.BEV else String, topic.name, lambda msg: None, qos(topic))
        session = SimSession(config)
        costs = session.costs

        def send(result) -> None:
            started = time.perf_counter()
            messages = []
            if result.collision is not None:
                messages.append((topics.COLLISION, codec.encode(topics.COLLISION.schema, result.collision)))
            messages.append((topics.OBSERVATION, codec.encode(topics.OBSERVATION.schema, result.observation)))
            if result.episode_end is not None:
                messages.append((topics.EPISODE, codec.encode(topics.EPISODE.schema, result.episode_end)))
            encoded = time.perf_counter()
            if result.bev is not None:
                publishers[topics.BEV.name].publish(image_message(result.bev, result.observation["bev_stamp"]))
            for topic, text in messages:
                publishers[topic.name].publish(String(data=text))
            costs.add("encoding", encoded - started)
            costs.add("publishing", time.perf_counter() - encoded)

        episode = 0
        session.reset(episode)
        actions = action_sequence(config.seed, steps, session.action_count)
        session.costs = costs = StepCosts()  # the first reset is not timed
        start = time.perf_counter()
        for action in actions:
            send(session.step(action, frame=True))
            if session.done:
                episode += 1
                send(session.reset(episode, frame=True))
        return steps / (time.perf_counter() - start), costs
    finally:
        listener.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def measure_graph(config: SimConfig, steps: int, timeout_s: float = 600) -> tuple[float, float]:
    """Steps/s of the sim node in its own process driven over DDS, and its resident memory [MB]."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from road.bench_driver import BenchDriver
    from road.graph import NodeSpec
    from road.launch import start_node_process
    from road_runtime.executor import make_executor
    from road_runtime.processes import stop_children

    params = {"scenario": config.scenario, "seed": config.seed, "core": config.core, "run_id": "bench",
              "frame_every": config.frame_every}
    sim = start_node_process(NodeSpec("sim", "road_bench_sim", "", params), stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    driver = BenchDriver(context, config.seed, steps, config.frame_every)
    executor = make_executor(context)
    executor.add_node(driver)
    deadline = time.monotonic() + timeout_s
    try:
        while not driver.done:
            executor.spin_once(timeout_sec=0.05)
            if sim.poll() is not None:
                raise RuntimeError(f"sim node exited with code {sim.returncode}: {sim.stderr.read()[-2000:]}")
            if time.monotonic() > deadline:
                raise TimeoutError(f"graph bench did not finish {steps} steps in {timeout_s}s")
        return driver.steps_per_s(), resident_mb(sim.pid)
    finally:
        executor.shutdown()
        driver.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_children([sim], grace_s=10)


def _split_row(label: str, costs: StepCosts) -> str:
    split = costs.per_step_ms()
    overhead = sum(value for phase, value in split.items() if phase != "environment")
    share = overhead / max(split["environment"], 1e-9)
    verdict = "ok" if share <= SESSION_GOAL else "over"
    cells = " ".join(f"{split[phase]:>{max(len(phase), 7)}.3f}" for phase in StepCosts.PHASES)
    return f"  {label:<20} {cells} {100 * share:>8.1f} % {verdict}"


def bench_sim(args) -> int:
    scenarios = list(SCENARIOS) if args.scenario == "both" else [args.scenario]
    env_rows, split_rows, graph_rows = [], [], []
    for scenario in scenarios:
        print(f"[bench sim] {scenario}: {args.steps} steps on each core ({', '.join(CORES)}), session and graph on "
              f"the {args.core} core ...", file=sys.stderr, flush=True)
        runs = interleaved_speeds(scenario, dict.fromkeys(CORES, args.steps), rounds=args.rounds, seed=args.seed)
        env_rows.append((scenario, runs))
        for frame_every in (1, 0):
            config = SimConfig(scenario=scenario, seed=args.seed, core=args.core, frame_every=frame_every)
            _, costs = measure_session(config, args.steps)
            split_rows.append((scenario, frame_every, costs))
        config = SimConfig(scenario=scenario, seed=args.seed, core=args.core, frame_every=args.frame_every)
        graph, memory = measure_graph(config, args.steps)
        graph_rows.append((scenario, graph, runs[args.core].steps_per_s, memory))

    stock = "stock"
    print("environment alone, steps/s (wall clock | CPU time of this process); ratios to stock")
    header = " ".join(f"{core:>15}" for core in CORES) + " " + " ".join(f"{core + '/stock':>17}" for core in CORES[1:])
    print(f"  {'scenario':<13} {header}")
    for scenario, runs in env_rows:
        speeds = " ".join(f"{runs[core].steps_per_s:>6.1f} | {runs[core].cpu_steps_per_s:>6.1f}" for core in CORES)
        ratios = " ".join(f"{runs[core].steps_per_s / runs[stock].steps_per_s:>7.1f}x |"
                          f"{runs[core].cpu_steps_per_s / runs[stock].cpu_steps_per_s:>6.1f}x" for core in CORES[1:])
        print(f"  {scenario:<13} {speeds} {ratios}")
    print(f"session on the {args.core} core, ms per step "
          f"(goal: all but the environment <= {100 * SESSION_GOAL:.0f} % of it)")
    phases = " ".join(f"{phase:>{max(len(phase), 7)}}" for phase in StepCosts.PHASES)
    print(f"  {'':<20} {phases} {'overhead':>10}")
    for scenario, frame_every, costs in split_rows:
        print(_split_row(f"{scenario} every {frame_every}" if frame_every else f"{scenario} impact", costs))
    print(f"graph (sim node in its own process over DDS, {args.core} core, frame_every {args.frame_every}), steps/s")
    for scenario, graph, env, memory in graph_rows:
        print(f"  {scenario:<13} graph {graph:>7.1f}  env {env:>7.1f}  graph/env {graph / env:>5.2f} (goal >= 0.9)"
              f"  sim node resident {memory:.0f} MB, this process {resident_mb():.0f} MB")
    return 0
