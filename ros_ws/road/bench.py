"""``road bench sim``: what the fast core gains and what the graph costs, measured in one run.

The same work four ways: (1) the environment alone on the stock core and (2) on the fast core,
(3) the ROS-free session on the chosen core (impact capture, BEV rendering, JSON payloads), (4) the
sim node on the chosen core in its own process driven over DDS by this process,
each action waiting for the observation, the BEV frame and, on a crash, the collision event. Same
seeds, same action sequence, episodes reset as they end; the first reset (map drawing, imports) is
not timed.
"""

from __future__ import annotations

import subprocess
import sys
import time

from msgs_json.vocabulary import SCENARIOS
from road_sim_node.equivalence import action_sequence, speed
from road_sim_node.session import SimConfig, SimSession


def measure_session(config: SimConfig, steps: int) -> float:
    from msgs_json import codec

    session = SimSession(config)
    episode = 0
    session.reset(episode)
    actions = action_sequence(config.seed, steps, session.action_count)
    start = time.perf_counter()
    for action in actions:
        result = session.step(action)
        codec.encode("road/observation", result.observation)
        if result.collision:
            codec.encode("road/collision", result.collision)
        if session.done:
            episode += 1
            session.reset(episode)
    return steps / (time.perf_counter() - start)


def measure_graph(config: SimConfig, steps: int, timeout_s: float = 600) -> float:
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from road.bench_driver import BenchDriver
    from road.graph import NodeSpec
    from road.launch import start_node_process
    from road_runtime.executor import make_executor
    from road_runtime.processes import stop_children

    params = {"scenario": config.scenario, "seed": config.seed, "core": config.core, "run_id": "bench"}
    sim = start_node_process(NodeSpec("sim", "road_bench_sim", "", params), stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    driver = BenchDriver(context, config.seed, steps)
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
        return driver.steps_per_s()
    finally:
        executor.shutdown()
        driver.destroy_node()
        rclpy.try_shutdown(context=context)
        stop_children([sim], grace_s=10)


def bench_sim(args) -> int:
    scenarios = list(SCENARIOS) if args.scenario == "both" else [args.scenario]
    rows = []
    for scenario in scenarios:
        config = SimConfig(scenario=scenario, seed=args.seed, core=args.core)
        print(f"[bench sim] {scenario}: {args.steps} steps each, graph on the {args.core} core ...", file=sys.stderr, flush=True)
        stock = speed(scenario, "stock", args.steps, args.seed)
        fast = speed(scenario, "fast", args.steps, args.seed)
        session = measure_session(config, args.steps)
        graph = measure_graph(config, args.steps)
        rows.append((scenario, stock, fast, session, graph, fast if args.core == "fast" else stock))
    print(f"{'scenario':<13} {'env stock':>10} {'env fast':>9} {'fast/stock':>10} | {'core':<5} {'session':>8} "
          f"{'graph':>7} {'graph/env':>9}   (steps/s)")
    for scenario, stock, fast, session, graph, env in rows:
        print(f"{scenario:<13} {stock:>10.1f} {fast:>9.1f} {fast / stock:>10.2f} | {args.core:<5} {session:>8.1f} "
              f"{graph:>7.1f} {graph / env:>9.2f}")
    return 0
