"""Per-frame observation of a highway-env episode: vehicle ids, tracks, and the ego's impact.

highway-env marks both vehicles ``crashed`` inside ``Road.step`` and then brakes them to a stop, so
the partner and the states at impact must be read in the very frame the flag appears. The observer
also keeps what a regulation asks about a party that the simulator forgets: where it came from,
where it is going, and when it entered the conflict zone (intersection box or ring).
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from highway_env import utils
from highway_env.road.lane import StraightLane

from road_sim_node import geometry

CONFLICT_REGIONS = ("junction", "ring")
LANE_HISTORY = 6
"""Lanes each vehicle's record keeps, most recent last (a collision carries them)."""
LANE_CHANGE_S = 1.0
"""highway-env moves ``lane_index`` to the target lane at the midline, usually the moment of impact:
a change counts as in progress for this long after that switch."""


@dataclass
class VehicleRecord:
    vehicle_id: int
    origin: str | None
    destination: str | None
    track: deque
    entered_conflict_zone_s: float | None = None
    lane_index: tuple | None = None
    lane_change_from: tuple | None = None
    """Lane left by the last change to another lane of the same road, and when (s)."""
    lane_change_at_s: float | None = None
    first_seen_s: float = 0.0
    lane_history: deque = field(default_factory=lambda: deque(maxlen=LANE_HISTORY))
    """(lane index, simulated time it became the vehicle's lane), most recent last."""


@dataclass
class Impact:
    """Both parties at the impact frame, as collision-schema 'party' dicts plus impact geometry."""

    time_s: float
    ego: dict
    other: dict
    impact: dict
    layout: dict


@dataclass
class FrameObserver:
    """Watches every simulation frame; books what it saw into per-vehicle records when asked.

    A frame costs a snapshot (the vector core hands its state matrix over in one copy) and the
    checks that cannot wait: the ego's progress, a new vehicle's origin and route (highway-env pops
    routes as vehicles drive them), who had crashed before (the partner is the vehicle that crashes
    with the ego) and the ego's impact. The records (tracks, lanes, conflict-zone entries) are
    booked from the snapshots only when someone reads ``records``: at an impact, for a drawn frame,
    for the behaviour figures. Most training steps read none: booking late took about a third off
    the observer's cost, which had been about a third of a vector-core step (docs/benchmarks.md).
    Booked late or at once, the records are the same.
    """

    env: object
    track_frames: int
    _records: dict = field(default_factory=dict)
    """vehicle -> VehicleRecord. Keyed by the object, not id(): the staging and highway-env remove
    vehicles mid-episode, and a new vehicle could reuse a dead one's id() and inherit its record."""
    _unbooked: list = field(default_factory=list)
    """Frames seen but not yet booked into the records: (frame, vehicles, states, lanes), where
    states are (x, y, heading, speed) rows and lanes lane indexes (or, from the vector core, lane
    rows with the ``lane_indexes`` that name them)."""
    _seen_vehicles: object = None
    """The vehicle list of the last snapshot: a frame with another one may bring new vehicles."""
    crashed_before: set = field(default_factory=set)
    impact: Impact | None = None
    impact_scene: list | None = None
    """Every vehicle at the impact frame as (track, length, width, is_ego), tracks copied then: the
    collision's BEV frame is drawn from this, so it shows the instant the rules judge (highway-env
    goes on simulating, and braking both parties, for the rest of the policy step)."""
    active: bool = False
    frame: int = 0
    progress_m: float = 0.0
    """Ego distance advanced along its lanes since the last :meth:`take_progress`."""
    _in_zone_of: dict = field(default_factory=dict)
    """lane index -> whether it lies in a conflict zone (a function of the lane alone)."""
    seconds: float = 0.0
    """Time spent observing so far, frames and booking (the session reports it as impact capture)."""

    def start_episode(self) -> None:
        self._records.clear()
        self._unbooked.clear()
        self._seen_vehicles = None
        self.crashed_before.clear()
        self.impact = None
        self.impact_scene = None
        self.frame = 0
        self.progress_m = 0.0
        self.active = True
        self.next_id = 1
        self._record(self.env.vehicle, vehicle_id=0)
        for vehicle in self.env.road.vehicles:
            self._record(vehicle)

    @property
    def records(self) -> dict:
        """vehicle -> VehicleRecord, booked up to the last frame."""
        if self._unbooked:
            started = time.perf_counter()
            self._book()
            self.seconds += time.perf_counter() - started
        return self._records

    @property
    def time_s(self) -> float:
        return self.frame / self.env.config["simulation_frequency"]

    def _record(self, vehicle, vehicle_id: int | None = None) -> VehicleRecord:
        record = self._records.get(vehicle)
        if record is None:
            if vehicle_id is None:
                vehicle_id, self.next_id = self.next_id, self.next_id + 1
            scenario = self.env.SCENARIO
            route = getattr(vehicle, "route", None) or []
            origin = geometry.arm(scenario, vehicle.lane_index[0])
            destination = geometry.arm(scenario, route[-1][1]) if route else None
            record = VehicleRecord(vehicle_id, origin, destination, deque(maxlen=self.track_frames),
                                   first_seen_s=self.time_s)
            self._records[vehicle] = record
            record.track.append(self._state(vehicle))
        return record

    @staticmethod
    def _state(vehicle) -> tuple:
        """(x, y, heading, speed) as Python floats (one call reads both coordinates)."""
        return (*vehicle.position.tolist(), float(vehicle.heading), float(vehicle.speed))

    def on_frame(self) -> None:
        if not self.active:  # highway-env warms traffic up before the ego exists
            return
        started = time.perf_counter()
        self._observe_frame()
        self.seconds += time.perf_counter() - started

    def _observe_frame(self) -> None:
        self.frame += 1
        road = self.env.road
        vehicles = road.vehicles
        snapshot = road.frame_states() if hasattr(road, "frame_states") else None
        if snapshot is None:
            seen = tuple(vehicles)
            states = [self._state(vehicle) for vehicle in seen]
            lanes = [vehicle.lane_index for vehicle in seen]
        else:
            seen, states, lanes = snapshot
        if seen is not self._seen_vehicles and seen != self._seen_vehicles:
            # A new vehicle's record is made in the frame it appears, as its origin and route are then.
            records = self._records
            for vehicle in seen:
                if vehicle not in records:
                    self._record(vehicle)
            self._seen_vehicles = seen
        self._unbooked.append((self.frame, seen, states, lanes))
        ego = self.env.vehicle
        self.progress_m += self._forward_speed(ego) / self.env.config["simulation_frequency"]
        if ego.crashed and self.impact is None:
            self._book()
            self.impact = self._capture_impact(ego, self.time_s)
            if self.impact is not None:
                self.impact_scene = [(tuple(record.track), vehicle.LENGTH, vehicle.WIDTH, vehicle is ego)
                                     for vehicle, record in self._records.items() if vehicle in vehicles]
        self.crashed_before.update([v for v in vehicles if v.crashed])

    def _book(self) -> None:
        """Book the unbooked frames into the records, in order, as each frame would have."""
        unbooked, self._unbooked = self._unbooked, []
        records, in_zone_of = self._records, self._in_zone_of
        frequency = self.env.config["simulation_frequency"]
        for frame, vehicles, states, lanes in unbooked:
            now = frame / frequency
            if not isinstance(states, list):  # the vector core's (rows x 4) array and its lane rows
                states, (rows, names) = states.tolist(), lanes
                lanes = [names[int(row)] for row in rows.tolist()]
            for vehicle, state, lane_index in zip(vehicles, states, lanes):
                record = records[vehicle]
                record.track.append(tuple(state))
                previous = record.lane_index
                if previous is not lane_index and previous != lane_index:
                    if previous is not None and previous[:2] == lane_index[:2]:
                        record.lane_change_from, record.lane_change_at_s = previous, now
                    record.lane_history.append((tuple(lane_index), now if previous is not None else record.first_seen_s))
                record.lane_index = lane_index
                in_zone = in_zone_of.get(lane_index)
                if in_zone is None:
                    in_zone = in_zone_of[lane_index] = geometry.region(self.env.SCENARIO, lane_index) in CONFLICT_REGIONS
                if in_zone:
                    if record.entered_conflict_zone_s is None:
                        record.entered_conflict_zone_s = now
                else:
                    record.entered_conflict_zone_s = None

    @staticmethod
    def _forward_speed(vehicle) -> float:
        lane = vehicle.lane
        if type(lane).heading_at is StraightLane.heading_at:  # the lane's heading, wherever on it
            return vehicle.speed * math.cos(vehicle.heading - lane.heading)
        longitudinal, _ = lane.local_coordinates(vehicle.position)
        return vehicle.speed * math.cos(vehicle.heading - lane.heading_at(longitudinal))

    def take_progress(self) -> float:
        progress, self.progress_m = self.progress_m, 0.0
        return progress

    def _partner(self, ego):
        candidates = [
            v for v in list(self.env.road.vehicles) + list(self.env.road.objects)
            if v is not ego and getattr(v, "crashed", False) and v not in self.crashed_before
        ]
        if not candidates:  # e.g. struck a vehicle that had crashed earlier
            candidates = [v for v in self.env.road.vehicles if v is not ego and v.crashed]
        if not candidates:
            return None
        ego_polygon = ego.polygon()
        touching = [
            v for v in candidates
            if utils.are_polygons_intersecting(ego_polygon, v.polygon(), np.zeros(2), np.zeros(2))[0]
        ]
        pool = touching or candidates
        return min(pool, key=lambda v: float(np.linalg.norm(v.position - ego.position)))

    def _capture_impact(self, ego, now: float) -> Impact | None:
        other = self._partner(ego)
        if other is None:
            return None
        return Impact(now, self.party(ego, "ego"), self.party(other, "vehicle"), impact_geometry(ego, other),
                      layout(self.env))

    def party(self, vehicle, kind: str) -> dict:
        scenario = self.env.SCENARIO
        record = self._record(vehicle)
        lane_index = tuple(vehicle.lane_index)
        region = geometry.region(scenario, lane_index)
        target = getattr(vehicle, "target_lane_index", None)
        heading_for_other_lane = bool(
            target is not None and tuple(target[:2]) == lane_index[:2] and target[2] != lane_index[2]
        )
        recently_switched = (
            record.lane_change_from is not None and record.lane_change_from[:2] == lane_index[:2]
            and self.time_s - record.lane_change_at_s <= LANE_CHANGE_S
        )
        lane_changing = heading_for_other_lane or recently_switched
        if heading_for_other_lane:
            change_from = lane_index
        elif recently_switched:
            change_from = record.lane_change_from
        else:
            change_from = None
        return {
            "id": record.vehicle_id,
            "kind": kind,
            "position": [float(vehicle.position[0]), float(vehicle.position[1])],
            "heading_rad": float(vehicle.heading),
            "speed_mps": float(vehicle.speed),
            "velocity": [float(vehicle.velocity[0]), float(vehicle.velocity[1])],
            "acceleration_mps2": float(vehicle.action.get("acceleration", 0.0)) if hasattr(vehicle, "action") else 0.0,
            "length_m": float(vehicle.LENGTH),
            "width_m": float(vehicle.WIDTH),
            "lane_index": [lane_index[0], lane_index[1], int(lane_index[2])],
            "lane_priority": int(getattr(vehicle.lane, "priority", 0)),
            "speed_limit_mps": None if vehicle.lane.speed_limit is None else float(vehicle.lane.speed_limit),
            "origin": record.origin,
            "destination": record.destination,
            "turn": geometry.turn_between(scenario, record.origin, record.destination),
            "region": region,
            "in_conflict_zone": region in CONFLICT_REGIONS,
            "entered_conflict_zone_s": record.entered_conflict_zone_s,
            "lane_changing": lane_changing,
            "lane_change_from_lane_index": None if change_from is None else [change_from[0], change_from[1], int(change_from[2])],
            "target_lane_index": None if target is None else [target[0], target[1], int(target[2])],
            "distance_to_conflict_zone_m": self._distance_to_conflict_zone(vehicle, region),
            "lane_history": [{"lane_index": [lane[0], lane[1], int(lane[2])], "stream": geometry.stream(scenario, lane),
                              "since_s": float(since)} for lane, since in record.lane_history],
            "stream": geometry.stream(scenario, lane_index),
            "joined_stream_s": joined_stream_s(scenario, record.lane_history, lane_index, self.time_s),
            "track": [list(state) for state in record.track],
        }

    def _distance_to_conflict_zone(self, vehicle, region: str) -> float | None:
        if region in CONFLICT_REGIONS:
            return 0.0
        if region not in ("approach", "entry"):
            return None
        longitudinal, _ = vehicle.lane.local_coordinates(vehicle.position)
        remaining = max(0.0, vehicle.lane.length - longitudinal)
        if self.env.SCENARIO == "roundabout" and region == "approach":
            start, end, _ = vehicle.lane_index
            entry_lanes = self.env.road.network.graph.get(end, {})
            remaining += min((lanes[0].length for lanes in entry_lanes.values()), default=0.0)
        return float(remaining)


PARALLEL_DEG = 35.0
"""Below this angle between the headings a contact that is not front-to-rear is a sideswipe."""
SAME_DIRECTION_DEG = 90.0
"""A front striking a rear is a rear-end collision while the two travel the same general way."""
HEAD_ON_DEG = 120.0
"""Front to front is head-on above this angle between the headings, an angle collision below."""


def contact_parts(ego, other) -> tuple[np.ndarray, str, str]:
    """The contact point (centre of the bodies' overlap at the impact frame) and the part of each
    body it lies at (front / rear / left / right): which parts touched, as an accident report
    records them (AHP: 碰撞部位)."""
    ego_body = geometry.box_corners(*ego.position, ego.heading, ego.LENGTH, ego.WIDTH)
    other_body = geometry.box_corners(*other.position, other.heading, other.LENGTH, other.WIDTH)
    overlap = geometry.convex_overlap(ego_body, other_body)
    if len(overlap) >= 3:
        contact = geometry.polygon_centroid(overlap)
    else:  # flagged by highway-env's own test without a measurable overlap: nearest approach
        contact = (np.asarray(ego.position, float) + np.asarray(other.position, float)) / 2
    return (contact,
            geometry.body_part(ego.position, ego.heading, ego.LENGTH, ego.WIDTH, contact),
            geometry.body_part(other.position, other.heading, other.LENGTH, other.WIDTH, contact))


def layout(env) -> dict:
    """The carriageway's measured layout that lane positions are read against: for a roundabout,
    the ring's centre and the radius and width of each ring lane (inner first); None elsewhere."""
    if env.SCENARIO != "roundabout":
        return {"ring": None}
    network = env.road.network
    lanes = network.graph[geometry.RING_NODES[0]][geometry.RING_NODES[1]]
    return {"ring": {"centre": [float(v) for v in lanes[0].center],
                     "lane_radii_m": [float(lane.radius) for lane in lanes],
                     "lane_width_m": float(lanes[0].width)}}


def joined_stream_s(scenario: str, history, lane_index: tuple, now: float) -> float | None:
    """Simulated time at which the vehicle joined the stream it is in now (geometry.stream): the
    earliest lane of the unbroken run of its latest lanes that belong to that stream. None when it
    has been in that stream since it was first seen (placed there at the start, or spawned there):
    it was in the stream before anything else was observed, it did not join it in front of anyone."""
    current = geometry.stream(scenario, lane_index)
    joined: float | None = now
    for position, (lane, since) in enumerate(reversed(history)):
        if geometry.stream(scenario, lane) != current:
            return float(joined)
        joined = since
        if position == len(history) - 1 and len(history) < LANE_HISTORY:
            return None  # the run reaches the first lane it was seen in
    return float(joined)


def impact_geometry(ego, other) -> dict:
    """Who struck whom and how, from the two bodies at the impact frame.

    The form of the collision follows the parts that touched, as in an accident report: a front
    into a rear while both go the same general way is a rear-end (also when the vehicle ahead had
    begun to turn), any other contact between nearly parallel bodies is a sideswipe, front to front
    is head-on (or angle when the paths crossed), and the rest is an angle collision. The striker
    is the party whose front made the contact.
    """
    relative_heading = abs(geometry.wrap_degrees(math.degrees(other.heading - ego.heading)))
    ego_sees = geometry.bearing_deg(ego.position, ego.heading, other.position)
    other_sees = geometry.bearing_deg(other.position, other.heading, ego.position)
    contact, ego_part, other_part = contact_parts(ego, other)
    parts = {ego_part, other_part}
    if parts == {"front", "rear"} and relative_heading < SAME_DIRECTION_DEG:
        kind = "rear_end"
    elif relative_heading < PARALLEL_DEG:
        kind = "sideswipe"
    elif ego_part == other_part == "front":
        kind = "head_on" if relative_heading > HEAD_ON_DEG else "angle"
    else:
        kind = "angle"
    if kind == "sideswipe":
        # Parallel contact: the one whose side moved into the other struck it.
        ego_lateral = _lateral_speed_towards(ego, other)
        other_lateral = _lateral_speed_towards(other, ego)
        striker = "ego" if ego_lateral > other_lateral + 0.1 else "other" if other_lateral > ego_lateral + 0.1 else "both"
    elif ego_part == other_part == "front":
        striker = "both"
    elif ego_part == "front":
        striker = "ego"
    elif other_part == "front":
        striker = "other"
    else:
        striker = "both"
    offset = other.position - ego.position
    distance = float(np.linalg.norm(offset))
    closing = 0.0 if distance == 0 else float(-np.dot(other.velocity - ego.velocity, offset) / distance)
    return {
        "type": kind,
        "striker": striker,
        "ego_part": ego_part,
        "other_part": other_part,
        "relative_heading_deg": float(relative_heading),
        "ego_bearing_of_other_deg": float(ego_sees),
        "other_bearing_of_ego_deg": float(other_sees),
        "closing_speed_mps": closing,
        "contact_point": [float(contact[0]), float(contact[1])],
    }


def _lateral_speed_towards(vehicle, target) -> float:
    """Speed across ``vehicle``'s lane towards ``target`` (highway-env velocity follows the heading,
    so a lane change shows as a heading that deviates from the lane's)."""
    longitudinal, _ = vehicle.lane.local_coordinates(vehicle.position)
    lane_heading = vehicle.lane.heading_at(longitudinal)
    normal = np.array([-math.sin(lane_heading), math.cos(lane_heading)])  # right of the lane
    side = 1.0 if np.dot(target.position - vehicle.position, normal) > 0 else -1.0
    return float(side * np.dot(vehicle.velocity, normal))
