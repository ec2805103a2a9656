"""Scripted collisions: put highway-env into a state where one specific conflict happens.

Each recipe takes a fresh :class:`SimSession`, resets it, removes the random traffic, places the
ego and one partner vehicle, and steps until the ego crashes. The partner's start is searched
over a small grid of offsets along its lane (deterministic for a given seed) until the collision
is the intended one, and the road/collision payload the session produced is returned; the
simulator's own machinery (observer, impact geometry, regions) made it, nothing is hand-written.

ROS-free, used by tests/test_rules_scripted.py; ``python -m road_sim_node.staging NAME`` prints
one payload as JSON.
"""

from __future__ import annotations

import inspect
import json
import math
import sys
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np
from highway_env import utils
from highway_env.vehicle.kinematics import Vehicle

from road_sim_node.session import SimConfig, SimSession


class StagingError(RuntimeError):
    pass


@dataclass
class Partner:
    """The vehicle the ego should collide with."""

    lane_index: tuple
    """Lane it starts on, e.g. ('o2', 'ir2', 0)."""
    destination: str | None
    """Route target node (e.g. 'o0'); None keeps it on its lane."""
    speed: float
    """Start speed and, for 'idm', target speed [m/s]."""
    offsets: Iterable[float]
    """Longitudinal start positions to try along ``lane_index`` [m]."""
    behaviour: str = "idm"
    """idm: highway-env's IDM driver; constant: no driver at all, holds speed and heading (a negative
    speed reverses); brake: no driver, brakes at ``deceleration`` from the start and, like every
    highway-env vehicle, does not stop braking at zero speed."""
    lane_changes: bool = False
    """Whether an IDM partner may change lanes (MOBIL)."""
    deceleration: float = 6.0
    """brake: the deceleration [m/s2]."""
    facing: float = 0.0
    """Heading relative to its lane [rad] (pi: a wreck standing the wrong way round)."""
    seen_on: tuple | None = None
    """Lane the simulator's record first sees it on (where it came from), if not ``lane_index``."""


def clear_traffic(session: SimSession) -> None:
    """Only the ego remains, and the intersection spawns nothing more."""
    env = session.env
    env.road.vehicles = [env.vehicle]
    if "spawn_probability" in env.config:
        env.config["spawn_probability"] = 0.0


def place(vehicle, road, lane_index: tuple, longitudinal: float, speed: float) -> None:
    lane = road.network.get_lane(lane_index)
    vehicle.position = np.array(lane.position(longitudinal, 0.0), dtype=float)
    vehicle.heading = lane.heading_at(longitudinal)
    vehicle.lane_index, vehicle.lane = lane_index, lane
    vehicle.target_lane_index = lane_index
    vehicle.speed = speed


def place_ego(session: SimSession, lane_index: tuple | None, longitudinal: float, speed: float,
              destination: str | None = None) -> None:
    """Move the ego along (or onto) a lane; its route is replanned when it changes lanes."""
    ego, road = session.env.vehicle, session.env.road
    lane_index = tuple(lane_index or ego.lane_index)
    place(ego, road, lane_index, longitudinal, speed)
    if destination is not None:
        ego.plan_route_to(destination)
    if hasattr(ego, "speed_to_index"):
        ego.speed_index = ego.speed_to_index(speed)
        ego.target_speed = ego.index_to_speed(ego.speed_index)


def add_partner(session: SimSession, partner: Partner, longitudinal: float):
    env = session.env
    if partner.behaviour in ("constant", "brake"):
        vehicle = Vehicle(env.road, [0.0, 0.0], 0.0, partner.speed)
        # intersection-v0 prunes vehicles by their route; a driverless one keeps its lane as route.
        vehicle.route = [tuple(partner.lane_index)]
        if partner.behaviour == "brake":
            vehicle.action = {"steering": 0.0, "acceleration": -abs(partner.deceleration)}
    elif partner.behaviour == "idm":
        vehicle = utils.class_from_path(env.config["other_vehicles_type"])(env.road, [0.0, 0.0], 0.0, partner.speed)
        vehicle.target_speed = partner.speed
        vehicle.enable_lane_change = partner.lane_changes
    else:
        raise StagingError(f"behaviour={partner.behaviour!r}: expected idm, constant or brake")
    place(vehicle, env.road, tuple(partner.lane_index), longitudinal, partner.speed)
    vehicle.heading += partner.facing
    if partner.destination is not None and hasattr(vehicle, "plan_route_to"):
        vehicle.plan_route_to(partner.destination)
    env.road.vehicles.append(vehicle)
    if partner.seen_on is not None:
        # The simulator's record keeps where a vehicle came from: let it first see this one there.
        lane_index, vehicle.lane_index = vehicle.lane_index, tuple(partner.seen_on)
        session.env.observer._record(vehicle)
        vehicle.lane_index = lane_index
    return vehicle


def run_until_crash(session: SimSession, actions: Callable[[int], str], max_steps: int = 15) -> dict | None:
    for step in range(max_steps):
        if session.done:
            return None
        result = session.step(session.action_names.index(actions(step)))
        if result.collision is not None:
            return result.collision
    return None


def stage(config: SimConfig, setup_ego: Callable[[SimSession], None], partner: Partner,
          expect: Callable[[dict], bool], actions: Callable[[int], str] = lambda step: "IDLE",
          seed: int = 7, prepare: Callable[[SimSession], None] | None = None) -> dict:
    """The first collision over ``partner.offsets`` that involves the partner and satisfies ``expect``."""
    session = SimSession(config)
    tried = []
    for offset in partner.offsets:
        session.reset(episode=0, seed=seed)
        clear_traffic(session)
        setup_ego(session)
        add_partner(session, partner, offset)
        if prepare is not None:
            prepare(session)
        payload = run_until_crash(session, actions)
        if payload is None:
            tried.append(f"{offset:g}: no collision")
            continue
        if payload["other"]["kind"] != "vehicle" or not expect(payload):
            tried.append(f"{offset:g}: {payload['impact']['type']} with {payload['other']['region']} party")
            continue
        return payload
    raise StagingError(f"no offset produced the intended collision ({'; '.join(tried)})")


def _offsets(start: float, stop: float, step: float = 1.0) -> list[float]:
    return [float(x) for x in np.arange(start, stop, step)]


def _no_regulation(session: SimSession) -> None:
    # The partner is to take a right of way the simulator would give the ego: switch off
    # highway-env's yielding (it only ever makes NPCs yield).
    session.env.road.enforce_road_rules = lambda: None


# --- intersection-v0 ------------------------------------------------------------------------------
def _intersection(turn: str) -> SimConfig:
    return SimConfig(scenario="intersection", ego_origin="south", ego_turn=turn, density=0.2)


def _ego_on_south_approach(longitudinal: float = 80.0, speed: float = 9.0):
    return lambda session: place_ego(session, None, longitudinal, speed)


def left_turn_vs_oncoming_straight(seed: int = 7) -> dict:
    """Ego from the south turns left; a vehicle from the north goes straight (R52.i3: ego yields)."""
    return stage(_intersection("left"), _ego_on_south_approach(),
                 Partner(("o2", "ir2", 0), "o0", 9.0, _offsets(70, 100)),
                 lambda p: p["other"]["origin"] == "north" and p["impact"]["type"] in ("angle", "head_on"), seed=seed)


def minor_straight_vs_major_straight(seed: int = 7) -> dict:
    """Ego from the south (minor road) goes straight; a vehicle from the east (priority road) too."""
    return stage(_intersection("straight"), _ego_on_south_approach(),
                 Partner(("o3", "ir3", 0), "o1", 9.0, _offsets(70, 100)),
                 lambda p: p["other"]["origin"] == "east" and p["impact"]["type"] == "angle", seed=seed)


def minor_right_turn_vs_major_straight(seed: int = 7) -> dict:
    """Ego from the south turns right into the east exit; a priority-road vehicle from the west goes
    straight to the same exit (turning vs straight, decided by the signs)."""
    return stage(_intersection("right"), _ego_on_south_approach(),
                 Partner(("o1", "ir1", 0), "o3", 9.0, _offsets(60, 100)),
                 lambda p: p["other"]["origin"] == "west", seed=seed)


def major_left_turn_vs_ego_straight(seed: int = 7) -> dict:
    """A priority-road vehicle from the east turns left across the ego, which goes straight from the
    south (minor road): the signs decide before the turning rule."""
    return stage(_intersection("straight"), _ego_on_south_approach(),
                 Partner(("o3", "ir3", 0), "o0", 9.0, _offsets(70, 100)),
                 lambda p: p["other"]["origin"] == "east" and p["other"]["turn"] == "left", seed=seed)


def ego_left_turn_vs_opposite_right_turner(seed: int = 7) -> dict:
    """Ego from the south turns left into the west exit; a vehicle from the north turns right into
    it too. highway-env gives the right-turner priority; the regulation (R52.i4) does not."""
    return stage(_intersection("left"), _ego_on_south_approach(),
                 Partner(("o2", "ir2", 0), "o1", 9.0, _offsets(60, 100)),
                 lambda p: p["other"]["origin"] == "north" and p["other"]["turn"] == "right", seed=seed)


def ego_right_turn_vs_opposite_left_turner(seed: int = 7) -> dict:
    """Ego from the south turns right into the east exit; a vehicle from the north turns left into it."""
    return stage(_intersection("right"), _ego_on_south_approach(),
                 Partner(("o2", "ir2", 0), "o3", 9.0, _offsets(60, 100)),
                 lambda p: p["other"]["origin"] == "north" and p["other"]["turn"] == "left",
                 seed=seed, prepare=_no_regulation)


def ego_straight_vs_same_arm_right_turner(seed: int = 7) -> dict:
    """Ego from the south goes straight into a vehicle from its own arm crawling through its right
    turn (the dataset's ``ego_lead`` case): both moving, side-on, no specific rule decides."""
    return stage(_intersection("straight"), _ego_on_south_approach(65.0, 9.0),
                 Partner(("ir0", "il3", 0), "o3", 0.7, _offsets(5.0, 6.0, 0.25)),
                 lambda p: p["other"]["origin"] == "south" and p["impact"]["relative_heading_deg"] > 38,
                 actions=lambda step: "FASTER", seed=seed)


def rear_end_into_stopped_vehicle(seed: int = 7) -> dict:
    """Ego runs into a vehicle standing on its approach lane (e.g. waiting to give way)."""
    return stage(_intersection("straight"), _ego_on_south_approach(50.0, 9.0),
                 Partner(("o0", "ir0", 0), "o2", 0.0, _offsets(75, 95, 5.0), behaviour="constant"),
                 lambda p: p["impact"]["type"] == "rear_end", seed=seed)


def rear_ended_while_stopped(seed: int = 7) -> dict:
    """The ego brakes to a stop on its approach; a vehicle behind, holding its speed, runs into it."""
    return stage(_intersection("straight"), _ego_on_south_approach(85.0, 0.0),
                 Partner(("o0", "ir0", 0), "o2", 9.0, _offsets(40, 75, 5.0), behaviour="constant"),
                 lambda p: p["impact"]["type"] == "rear_end", actions=lambda step: "SLOWER", seed=seed)


def rear_end_on_exit_road(seed: int = 7) -> dict:
    """Past the junction, the ego runs into a slow vehicle ahead of it on the north exit road."""
    return stage(_intersection("straight"), lambda session: place_ego(session, ("il2", "o2", 0), 5.0, 9.0),
                 Partner(("il2", "o2", 0), None, 2.0, _offsets(15.0, 30.0, 3.0), behaviour="constant"),
                 lambda p: p["ego"]["region"] == "exit", actions=lambda step: "FASTER", seed=seed)


def follower_into_leader_braking_to_a_stop(seed: int = 7) -> dict:
    """The ego follows a vehicle on its approach that brakes hard to a stop; the ego runs into it
    the moment it stops, when highway-env's unclamped speed has just dipped below zero."""
    return stage(_intersection("straight"), _ego_on_south_approach(60.0, 9.0),
                 Partner(("o0", "ir0", 0), "o2", 9.0, _offsets(71.0, 73.0, 0.05), behaviour="brake"),
                 lambda p: p["impact"]["type"] == "rear_end" and -0.45 < p["other"]["speed_mps"] < -0.1, seed=seed)


def reversing_vehicle_into_standing_ego(seed: int = 7) -> dict:
    """A vehicle ahead of the standing ego on its approach reverses into it (RTSL-IR Art. 50)."""
    return stage(_intersection("straight"), _ego_on_south_approach(75.0, 0.0),
                 Partner(("o0", "ir0", 0), "o2", -1.5, _offsets(84.0, 90.0, 0.5), behaviour="constant"),
                 lambda p: p["impact"]["type"] == "rear_end" and p["other"]["speed_mps"] < 0,
                 actions=lambda step: "SLOWER", seed=seed)


def ego_into_wreck_standing_in_its_lane(seed: int = 7) -> dict:
    """A wreck from the east road stands in the ego's approach lane facing the wrong way (pushed
    there by an earlier collision); the ego runs into it."""
    return stage(_intersection("straight"), _ego_on_south_approach(60.0, 9.0),
                 Partner(("o0", "ir0", 0), None, 0.0, _offsets(75.0, 90.0, 5.0), behaviour="constant",
                         facing=math.pi, seen_on=("o3", "ir3", 0)),
                 lambda p: p["other"]["origin"] == "east" and p["ego"]["region"] == "approach", seed=seed)


def ego_major_left_turn_vs_minor_straight(seed: int = 7) -> dict:
    """The ego comes from the east (priority road) and turns left across a vehicle from the south
    (minor road) going straight, which does not give way."""
    config = SimConfig(scenario="intersection", ego_origin="east", ego_turn="left", density=0.2)
    return stage(config, lambda session: place_ego(session, None, 80.0, 9.0),
                 Partner(("o0", "ir0", 0), "o2", 9.0, _offsets(70, 100)),
                 lambda p: p["other"]["origin"] == "south" and p["other"]["turn"] == "straight",
                 seed=seed, prepare=_no_regulation)


def ego_crawling_right_turn_struck_by_same_arm_follower(seed: int = 7) -> dict:
    """The ego crawls through its right turn from the south; a vehicle from the same arm going
    straight runs into it from behind."""
    return stage(_intersection("right"), lambda session: place_ego(session, ("ir0", "il3", 0), 5.0, 0.7),
                 Partner(("o0", "ir0", 0), "o2", 9.0, _offsets(60.0, 90.0, 2.0), behaviour="constant"),
                 lambda p: p["other"]["origin"] == "south" and p["impact"]["striker"] == "other",
                 actions=lambda step: "SLOWER", seed=seed)


def opposite_right_turner_cuts_in_ahead_of_ego(seed: int = 7) -> dict:
    """The ego turns left into the west exit; the north's right-turner cuts into the exit just
    ahead of it (less than a second before) and the ego runs into its rear."""
    return stage(_intersection("left"), _ego_on_south_approach(80.0, 9.0),
                 Partner(("o2", "ir2", 0), "o1", 6.0, _offsets(90.0, 93.0, 0.5)),
                 lambda p: p["other"]["turn"] == "right" and p["impact"]["type"] == "rear_end"
                 and p["impact"]["striker"] == "ego" and p["time_s"] - p["other"]["joined_stream_s"] < 1.0, seed=seed)


# --- roundabout-v0 --------------------------------------------------------------------------------
def _roundabout() -> SimConfig:
    return SimConfig(scenario="roundabout", ego_exit="north", density=1.0)


def entering_vs_circulating(seed: int = 7) -> dict:
    """Ego enters from the south while a vehicle circulates towards the south entry."""
    return stage(_roundabout(), lambda s: place_ego(s, ("ser", "ses", 0), 100.0, 8.0, "nxs"),
                 Partner(("wx", "we", 1), "exr", 8.0, _offsets(0, 20, 1.0)),
                 lambda p: p["ego"]["region"] in ("approach", "entry") and p["other"]["region"] == "ring", seed=seed)


def circulating_vs_entering(seed: int = 7) -> dict:
    """Ego circulates on the ring past the east entry while a vehicle enters there without yielding."""
    return stage(_roundabout(), lambda s: place_ego(s, ("se", "ex", 1), 2.0, 8.0, "nxs"),
                 Partner(("eer", "ees", 0), "wxr", 8.0, _offsets(104, 127, 2.0)),
                 lambda p: p["ego"]["region"] == "ring" and p["other"]["region"] in ("approach", "entry"), seed=seed)


def entrant_cuts_in_ahead_of_circulating(seed: int = 7) -> dict:
    """The ego comes off the south entry just ahead of a vehicle circulating in the outer lane,
    which runs into it at the merge (its nearest lane has just turned to the ring's)."""
    return stage(_roundabout(), lambda s: place_ego(s, ("ses", "se", 0), 0.0, 8.0, "nxs"),
                 Partner(("we", "sx", 1), "exr", 12.0, _offsets(0.0, 3.0, 0.25)),
                 lambda p: p["ego"]["region"] == "ring" and p["impact"]["striker"] == "other"
                 and p["time_s"] - p["ego"]["joined_stream_s"] < 1.0, seed=seed)


def circulating_ego_into_entrant_cutting_in(seed: int = 7) -> dict:
    """The ego circulates in the outer lane; a vehicle comes off the east entry just ahead of it
    and the ego runs into it at the merge."""
    return stage(_roundabout(), lambda s: place_ego(s, ("se", "ex", 1), 0.0, 16.0, "nxs"),
                 Partner(("ees", "ee", 0), "wxr", 8.0, _offsets(0, 20, 1.0)),
                 lambda p: p["other"]["region"] == "ring" and p["impact"]["striker"] == "ego",
                 actions=lambda step: "FASTER", seed=seed)


def ego_exits_from_inner_lane_across_outer_lane(seed: int = 7) -> dict:
    """The ego leaves at the north exit from the inner lane, crossing the outer lane (highway-env
    sets no lane-change flag) into a vehicle circulating there."""
    return stage(_roundabout(), lambda s: place_ego(s, ("ex", "ee", 0), 10.0, 8.0, "nxs"),
                 Partner(("ex", "ee", 1), "wxr", 8.0, _offsets(0, 20, 1.0)),
                 lambda p: p["other"]["region"] == "ring" and not p["ego"]["lane_changing"], seed=seed)


def other_exits_from_inner_lane_across_ego(seed: int = 7) -> dict:
    """A vehicle leaves at the north exit from the inner lane, crossing the outer lane into the ego
    circulating there."""
    return stage(_roundabout(), lambda s: place_ego(s, ("ex", "ee", 1), 10.0, 8.0, "wxs"),
                 Partner(("ex", "ee", 0), "nxr", 8.0, _offsets(0, 20, 1.0)),
                 lambda p: p["ego"]["region"] == "ring" and not p["other"]["lane_changing"], seed=seed)


def rear_end_on_roundabout_approach(seed: int = 7) -> dict:
    """On the way in, the ego runs into a slow vehicle ahead of it on the south approach."""
    return stage(_roundabout(), lambda s: place_ego(s, ("ser", "ses", 0), 60.0, 16.0, "nxs"),
                 Partner(("ser", "ses", 0), "nxr", 2.0, _offsets(75.0, 95.0, 4.0), behaviour="constant"),
                 lambda p: p["ego"]["region"] == "approach", actions=lambda step: "FASTER", seed=seed)


def rear_end_on_roundabout_exit(seed: int = 7) -> dict:
    """On the way out, the ego runs into a slow vehicle ahead of it on the north exit road."""
    return stage(_roundabout(), lambda s: place_ego(s, ("nxs", "nxr", 0), 0.0, 16.0, "nxr"),
                 Partner(("nxs", "nxr", 0), None, 2.0, _offsets(15.0, 35.0, 4.0), behaviour="constant"),
                 lambda p: p["ego"]["region"] == "exit", actions=lambda step: "FASTER", seed=seed)


def ego_into_wreck_on_ring(seed: int = 7) -> dict:
    """A wreck stands in the ring's outer lane, turned across it; the ego circulating there runs into it."""
    return stage(_roundabout(), lambda s: place_ego(s, ("se", "ex", 1), 0.0, 8.0, "nxs"),
                 Partner(("se", "ex", 1), None, 0.0, _offsets(20.0, 36.0, 3.0), behaviour="constant", facing=1.0),
                 lambda p: p["other"]["region"] == "ring", seed=seed)


def ring_lane_change_into_occupied_lane(seed: int = 7) -> dict:
    """Ego on the outer ring lane moves into the inner lane, where a vehicle drives beside it."""
    return stage(_roundabout(), lambda s: place_ego(s, ("se", "ex", 1), 2.0, 8.0, "nxs"),
                 Partner(("se", "ex", 0), "nxr", 8.0, _offsets(0, 8, 1.0)),
                 lambda p: p["impact"]["type"] in ("sideswipe", "angle") and p["other"]["region"] == "ring",
                 actions=lambda step: "LANE_LEFT" if step == 0 else "IDLE", seed=seed)


def rear_end_on_ring(seed: int = 7) -> dict:
    """Ego runs into a slow vehicle ahead in the same ring lane."""
    return stage(_roundabout(), lambda s: place_ego(s, ("se", "ex", 1), 0.0, 16.0, "nxs"),
                 Partner(("se", "ex", 1), "nxr", 2.0, _offsets(10, 30, 4.0), behaviour="idm"),
                 lambda p: p["impact"]["type"] == "rear_end", actions=lambda step: "FASTER", seed=seed)


RECIPES = {name: fn for name, fn in globals().items()
           if inspect.isfunction(fn) and fn.__module__ == __name__ and fn.__doc__
           and name not in ("stage", "clear_traffic", "place", "place_ego", "add_partner", "run_until_crash")
           and not name.startswith("_")}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in RECIPES:
        print("usage: python -m road_sim_node.staging RECIPE\nrecipes:\n  " +
              "\n  ".join(f"{name}: {fn.__doc__.splitlines()[0]}" for name, fn in sorted(RECIPES.items())))
        return 2
    print(json.dumps({"schema": "road/collision", "version": 1, **RECIPES[argv[0]]()}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
