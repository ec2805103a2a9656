"""highway-env intersection and roundabout, extended with what responsibility judging needs.

The stock environments only set ``crashed`` flags; they do not say who hit whom. These subclasses
observe every simulation frame (through a ``Road`` subclass whose ``step`` calls back the env), so
the impact is captured at the frame it happens, with the partner identified and both parties'
states before post-crash braking changes them. They also let the ego start on any arm with a
chosen turn, and make the roundabout end on arrival at the ego's exit like the intersection does.

Nothing of the installed highway-env package is modified; hot-path replacements (the fast core)
subclass these classes.
"""

from __future__ import annotations

import copy

import numpy as np
from highway_env import utils
from highway_env.envs.intersection_env import IntersectionEnv
from highway_env.envs.roundabout_env import RoundaboutEnv
from highway_env.road.regulation import RegulatedRoad
from highway_env.road.road import Road
from highway_env.vehicle.behavior import IDMVehicle

from msgs_json.vocabulary import DESTINATION_FEATURES, INTERSECTION_ARMS, ROUTE_TURNS
from road_sim_node import geometry
from road_sim_node.impact import FrameObserver

TRACK_FRAMES = 45
"""Frames of per-vehicle history kept for trails and collision tracks (3 s at 15 Hz)."""
KINEMATICS_OBSERVATION = {
    "type": "Kinematics",
    "vehicles_count": 15,
    "features": ["presence", "x", "y", "vx", "vy", "cos_h", "sin_h"],
    "features_range": {"x": [-100, 100], "y": [-100, 100], "vx": [-20, 20], "vy": [-20, 20]},
    "absolute": True,
    "flatten": False,
    "observe_intentions": False,
}
"""The policy's observation on both maps: highway-env's intersection table (15 vehicles, heading
as cos/sin, absolute coordinates). The stock roundabout observes 5 vehicles without heading, too
few to see the circulating traffic an entering ego must yield to, and not enough to tell an
entering car from one leaving; one table for both maps also keeps one policy network."""
def kinematics_observation(turn_signals: bool = False) -> dict:
    """The observation config; ``turn_signals`` adds every vehicle's destination direction
    (``cos_d``, ``sin_d`` with ``observe_intentions``): the ego's own route and the turn signals
    the law asks the other drivers to give. Without it both columns are absent."""
    observation = copy.deepcopy(KINEMATICS_OBSERVATION)
    if turn_signals:
        observation["features"] = [*observation["features"], *DESTINATION_FEATURES]
        observation["observe_intentions"] = True
    return observation


LEAD_INTO_TURN_M = (4.0, 7.0)
"""Intersection ``ego_lead``: how far the leader starts along its right turn [m]; with the speed
below, an ego arriving at the limit meets it side-on, rear-on or not at all in comparable shares."""
LEAD_SPEED_MPS = (0.5, 1.0)
"""Intersection ``ego_lead``: the leader's start and target speed [m/s] (the ego starts at 10 m/s)."""


class ObservedRoad(Road):
    """A Road that reports every simulation frame to its environment."""

    frame_callback = None

    def step(self, dt: float) -> None:
        super().step(dt)
        if self.frame_callback is not None:
            self.frame_callback()


class ObservedRegulatedRoad(RegulatedRoad):
    """A RegulatedRoad that reports every simulation frame to its environment."""

    frame_callback = None

    def step(self, dt: float) -> None:
        super().step(dt)
        if self.frame_callback is not None:
            self.frame_callback()


OBSERVED_ROAD_CLASS = {Road: ObservedRoad, RegulatedRoad: ObservedRegulatedRoad}


class ObservedEnvMixin:
    """Frame observation and per-episode bookkeeping shared by both scenarios."""

    SCENARIO = ""

    def _make_road(self) -> None:
        super()._make_road()
        observed = OBSERVED_ROAD_CLASS.get(type(self.road))
        if observed is not None:
            # Same class layout, one overridden method: re-classing keeps highway-env's own road
            # construction (no copy of its network code) while adding the frame hook.
            self.road.__class__ = observed
        self.observer = FrameObserver(self, track_frames=TRACK_FRAMES)
        self.road.frame_callback = self.observer.on_frame

    def _reset(self) -> None:
        super()._reset()
        self.observer.start_episode()

    @property
    def frames_per_step(self) -> int:
        return int(self.config["simulation_frequency"] // self.config["policy_frequency"])


class IntersectionTraffic(IDMVehicle):
    """The intersection's traffic class. highway-env tunes intersection traffic by assigning class
    attributes (DISTANCE_WANTED, COMFORT_ACC_*) to ``other_vehicles_type``, which lasts for the whole
    process: on IDMVehicle itself that would change every roundabout run after an intersection run.
    A class of its own keeps each scenario the same whatever ran before it in the process."""


class RoadIntersectionEnv(ObservedEnvMixin, IntersectionEnv):
    SCENARIO = "intersection"

    @classmethod
    def default_config(cls) -> dict:
        config = super().default_config()
        config.update(
            {
                "other_vehicles_type": utils.get_class_path(IntersectionTraffic),
                "ego_origin": "south",  # arm the ego starts on: south | west | north | east
                "ego_turn": "random",  # left | straight | right | random
                "ego_lead": False,  # a slow right-turner from the ego's arm inside the junction ahead of it
                "offroad_terminal": True,
                "observation": copy.deepcopy(KINEMATICS_OBSERVATION),
            }
        )
        return config

    def _make_vehicles(self, n_vehicles: int = 10) -> None:
        super()._make_vehicles(n_vehicles)
        origin, turn = self._place_ego(self.config["ego_origin"], self.config["ego_turn"])
        if self.config["ego_lead"]:
            self._place_lead(origin, turn)

    def _place_lead(self, origin: str, ego_turn: str) -> None:
        """Put a crawling right-turner just inside the junction ahead of an ego going straight or left.

        Why: in stock traffic two moving vehicles from the same arm almost never meet inside the
        junction (17 in 6000 collisions), so the judge would never see the ego run into a leader
        of its own stream that has begun to turn (the follower's fault, RTSL Art. 43, whatever the
        angle between them). Met earlier it is an ordinary rear-end, met later the ego passes. An ego turning
        right shares the leader's path: it gets no leader. Like any vehicle there, the leader may
        stop to give way and then drive off at the lane's speed; the rules read its state as it is.
        """
        if ego_turn == "right":
            return
        ego = self.controlled_vehicles[0]
        destination = geometry.intersection_destination_node(origin, "right")
        arm = INTERSECTION_ARMS.index(origin)
        # Already on its turn and crawling (e.g. just moving off after giving way): the ego,
        # arriving at the speed limit, meets it while it turns.
        turn_lane = (f"ir{arm}", f"il{destination[1:]}", 0)
        lead = utils.class_from_path(self.config["other_vehicles_type"]).make_on_lane(
            self.road, turn_lane, longitudinal=float(self.np_random.uniform(*LEAD_INTO_TURN_M)),
            speed=float(self.np_random.uniform(*LEAD_SPEED_MPS)))
        lead.plan_route_to(destination)
        lead.randomize_behavior()
        # Room around the leader, as highway-env clears it around the ego.
        self.road.vehicles = [v for v in self.road.vehicles
                              if v is ego or np.linalg.norm(v.position - lead.position) >= 12]
        self.road.vehicles.append(lead)

    def _place_ego(self, origin: str, turn: str) -> tuple[str, str]:
        """Move the ego highway-env put on the south arm to ``origin`` and route it for ``turn``;
        returns the (origin, turn) it got, each drawn from the episode's generator when "random"."""
        if origin == "random":  # on the major road (west, east) the ego has the right of way over the minor
            origin = INTERSECTION_ARMS[int(self.np_random.integers(0, len(INTERSECTION_ARMS)))]
        elif origin not in INTERSECTION_ARMS:
            raise ValueError(f"ego_origin must be one of {INTERSECTION_ARMS} or random, got {origin!r}")
        if turn == "random":
            turn = ROUTE_TURNS[int(self.np_random.integers(0, len(ROUTE_TURNS)))]
        elif turn not in ROUTE_TURNS:
            raise ValueError(f"ego_turn must be {', '.join(ROUTE_TURNS)} or random, got {turn!r}")
        ego = self.controlled_vehicles[0]
        arm = INTERSECTION_ARMS.index(origin)
        if arm != 0:
            south_lane = ego.lane
            longitudinal, _ = south_lane.local_coordinates(ego.position)
            lane_index = (f"o{arm}", f"ir{arm}", 0)
            lane = self.road.network.get_lane(lane_index)
            ego.position = lane.position(longitudinal, 0.0)
            ego.heading = lane.heading_at(longitudinal)
            ego.lane_index, ego.lane = lane_index, lane
            ego.target_lane_index = lane_index
            self.road.vehicles = [
                v for v in self.road.vehicles
                if v is ego or np.linalg.norm(v.position - ego.position) >= 20
            ]
        ego.plan_route_to(geometry.intersection_destination_node(origin, turn))
        return origin, turn


class RoadRoundaboutEnv(ObservedEnvMixin, RoundaboutEnv):
    SCENARIO = "roundabout"

    @classmethod
    def default_config(cls) -> dict:
        config = super().default_config()
        config.update(
            {
                "duration": 20,  # [s] the stock 11 s rarely lets the ego reach its exit
                "offroad_terminal": True,
                "observation": copy.deepcopy(KINEMATICS_OBSERVATION),
                "ego_exit": "north",  # exit the ego is routed to: east | north | west
                "extra_vehicles": 0,  # vehicles added on the ring and the entries (traffic density)
            }
        )
        return config

    EXIT_NODE = {"east": "exs", "north": "nxs", "west": "wxs"}

    def _make_vehicles(self) -> None:
        super()._make_vehicles()
        exit_arm = self.config["ego_exit"]
        if exit_arm not in self.EXIT_NODE:
            raise ValueError(f"ego_exit must be one of {sorted(self.EXIT_NODE)}, got {exit_arm!r}")
        if exit_arm != "north":
            self.vehicle.plan_route_to(self.EXIT_NODE[exit_arm])
        self._add_extra_vehicles(int(self.config["extra_vehicles"]))

    def _add_extra_vehicles(self, count: int) -> None:
        vehicle_type = utils.class_from_path(self.config["other_vehicles_type"])
        spawn_lanes = [("ne", "wx", 0), ("ex", "ee", 1), ("wx", "we", 0), ("wer", "wes", 0), ("ner", "nes", 0)]
        destinations = ["exr", "sxr", "nxr", "wxr"]
        for k in range(count):
            lane_index = spawn_lanes[k % len(spawn_lanes)]
            vehicle = vehicle_type.make_on_lane(
                self.road, lane_index,
                longitudinal=float(self.np_random.uniform(0, 20)) + 10.0 * (k // len(spawn_lanes)),
                speed=float(12 + 3 * self.np_random.normal()),
            )
            if any(np.linalg.norm(v.position - vehicle.position) < 10 for v in self.road.vehicles):
                continue
            vehicle.plan_route_to(str(self.np_random.choice(destinations)))
            vehicle.randomize_behavior()
            self.road.vehicles.append(vehicle)

    def has_arrived(self, vehicle, exit_distance: float = 25) -> bool:
        """Like the intersection: 25 m into the exit lane that leaves the ring for the ego's exit."""
        exit_node = self.EXIT_NODE[self.config["ego_exit"]]
        start, end = vehicle.lane_index[0], vehicle.lane_index[1]
        if start == exit_node:
            return True
        return (
            end == exit_node
            and vehicle.lane.local_coordinates(vehicle.position)[0] >= exit_distance
        )

    def _is_terminated(self) -> bool:
        return (
            self.vehicle.crashed
            or self.has_arrived(self.vehicle)
            or (self.config["offroad_terminal"] and not self.vehicle.on_road)
        )


ENV_CLASSES = {"intersection": RoadIntersectionEnv, "roundabout": RoadRoundaboutEnv}
