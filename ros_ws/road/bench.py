"""``road bench sim``: what the graph costs on top of highway-env, measured in one run.

The same work three ways: (1) the environment alone, (2) the ROS-free session (impact capture,
BEV rendering, JSON payloads), (3) the sim node in its own process driven over DDS by this process,
each action waiting for the observation, the BEV frame and, on a crash, the collision event. Same
seeds, same action sequence, episodes reset as they end; the first reset (map drawing, imports) is
not timed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

from road_sim_node.session import SimConfig, SimSession, episode_seed, make_env


def action_sequence(seed: int, count: int, action_count: int) -> list[int]:
    return [int(a) for a in np.random.default_rng(seed).integers(0, action_count, size=count)]


def measure_raw(config: SimConfig, steps: int) -> float:
    env = make_env(config)
    episode = 0
    env.reset(seed=episode_seed(config.seed, episode))
    actions = action_sequence(config.seed, steps, env.action_space.n)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            episode += 1
            env.reset(seed=episode_seed(config.seed, episode))
    return steps / (time.perf_counter() - start)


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
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    from road.graph import NodeSpec
    from road.launch import node_command

    from road.bench_driver import BenchDriver

    params = {"scenario": config.scenario, "seed": config.seed, "core": config.core, "run_id": "bench"}
    sim = subprocess.Popen(node_command(NodeSpec("sim", "road_bench_sim", "", params)), env=os.environ.copy(),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    driver = BenchDriver(context, config.seed, steps)
    executor = SingleThreadedExecutor(context=context)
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
        sim.terminate()
        try:
            sim.wait(timeout=10)
        except subprocess.TimeoutExpired:
            sim.kill()


def bench_sim(args) -> int:
    scenarios = ["intersection", "roundabout"] if args.scenario == "both" else [args.scenario]
    rows = []
    for scenario in scenarios:
        config = SimConfig(scenario=scenario, seed=args.seed, core=args.core)
        print(f"[bench sim] {scenario}: {args.steps} steps each, core {args.core} ...", file=sys.stderr, flush=True)
        raw = measure_raw(config, args.steps)
        session = measure_session(config, args.steps)
        graph = measure_graph(config, args.steps)
        rows.append((scenario, raw, session, graph))
    print(f"{'scenario':<13} {'core':<6} {'env steps/s':>12} {'session steps/s':>16} {'graph steps/s':>14} {'graph/env':>10}")
    for scenario, raw, session, graph in rows:
        print(f"{scenario:<13} {args.core:<6} {raw:>12.1f} {session:>16.1f} {graph:>14.1f} {graph / raw:>10.2f}")
    return 0
