"""``road demo``: the graph on both scenarios, one line per collision and per episode."""

from __future__ import annotations

import sys
import time

from rclpy.node import Node

from msgs_json import topics
from road.graph import load_graph
from road.launch import GraphRunner
from road.ros_support import MessageGate

DEMO_GRAPH = "sim_demo.yaml"


def describe_party(party: dict) -> str:
    return (f"{party['kind']} #{party['id']} from {party['origin'] or '?'} going {party['turn']} "
            f"({party['region']}, {party['speed_mps']:.1f} m/s, lane priority {party['lane_priority']})")


def describe_collision(collision: dict) -> str:
    impact = collision["impact"]
    return (f"COLLISION {collision['collision_id']} at t={collision['time_s']:.2f}s: "
            f"{describe_party(collision['ego'])}  x  {describe_party(collision['other'])}; "
            f"{impact['type'].replace('_', '-')}, striker {impact['striker']}, "
            f"{impact['relative_heading_deg']:.0f} deg between headings")


class DemoPrinter(Node):
    """Prints each collision event and episode end as it arrives on the graph."""

    def __init__(self, context, scenario: str):
        super().__init__("road_demo_printer", context=context)
        self.scenario = scenario
        self.gate = MessageGate(self)
        self.collisions = []
        self.episodes = []
        self.gate.subscribe(topics.COLLISION, self.on_collision)
        self.gate.subscribe(topics.EPISODE, self.on_episode)

    def on_collision(self, collision: dict) -> None:
        self.collisions.append(collision)
        print(f"[{self.scenario}] {describe_collision(collision)}", flush=True)

    def on_episode(self, episode: dict) -> None:
        self.episodes.append(episode)
        start = episode["ego_start"]
        print(f"[{self.scenario}] episode {episode['episode']}: {episode['outcome']} after {episode['steps']} steps "
              f"(ego from {start['origin']} going {start['turn']})", flush=True)


def run_demo(args) -> int:
    from road.cli import LAUNCH_DIR

    scenarios = ["intersection", "roundabout"] if args.scenario == "both" else [args.scenario]
    total_collisions = 0
    for scenario in scenarios:
        specs = load_graph(LAUNCH_DIR / DEMO_GRAPH, [
            f"road_sim.scenario={scenario}", f"road_sim.seed={args.seed}", f"road_driver.episodes={args.episodes}",
        ])
        print(f"== {scenario}: sim + scripted driver, {args.episodes} episodes ==", flush=True)
        printers = []
        started = time.monotonic()
        with GraphRunner(specs, extra_nodes=[lambda ctx: printers.append(DemoPrinter(ctx, scenario)) or printers[-1]]) as runner:
            reason = runner.spin(timeout_s=600)
        printer = printers[0]
        total_collisions += len(printer.collisions)
        print(f"== {scenario}: {len(printer.episodes)} episodes, {len(printer.collisions)} collisions "
              f"in {time.monotonic() - started:.1f}s ({reason}) ==", flush=True)
        if reason not in ("finished",):
            return 1
    return 0
