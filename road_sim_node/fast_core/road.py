"""Road and RegulatedRoad with the per-frame work batched or pruned, and the stock side effects.

Three stock loops dominate a frame: every vehicle's closest-lane search (done here once per frame
for all vehicles, see ``network.py``), the pairwise collision checks, and, on the intersection,
``enforce_road_rules``, which recomputes both vehicles' predicted trajectories for every pair.
Collision and conflict pre-checks are computed for all pairs at once; pairs that are clearly apart
(by more than a margin far above rounding error) are skipped, which is exactly what the stock
pre-check does to them, and every other pair goes through highway-env's own code in the stock
order, so side effects (``impact``, ``crashed``, yielding) happen in the same sequence.
"""

from __future__ import annotations

import math

import numpy as np
from highway_env import utils
from highway_env.road.lane import CircularLane, SineLane, StraightLane
from highway_env.road.regulation import RegulatedRoad
from highway_env.road.road import Road
from highway_env.vehicle.controller import ControlledVehicle, MDPVehicle
from highway_env.vehicle.objects import Landmark

from road_sim_node.envs import ObservedRegulatedRoad, ObservedRoad
from road_sim_node.fast_core.network import accelerate_network

PAIR_MARGIN = 1e-6
"""[m] pairs closer than threshold + margin under approximate arithmetic get the exact stock check."""
NEIGHBOUR_MARGIN = 1
"""[m] the lateral ``on_lane`` margin stock ``neighbour_vehicles`` uses."""
CONFLICT_TIMES = np.arange(0.25, 3, 0.25)
"""[s] ``RegulatedRoad.is_conflict_possible`` prediction times (its defaults: step 0.25, horizon 3)."""


class FastRoadCore(Road):
    """Frame loop of ``Road`` with a batched lane update, pruned collisions and neighbour search."""

    pending_lane_updates = None
    _neighbour_snapshot = None

    # --- frame --------------------------------------------------------------------------------
    def act(self) -> None:
        # Nobody moves while vehicles decide, so one snapshot of positions serves every search.
        self._neighbour_snapshot = self._snapshot()
        try:
            super().act()
        finally:
            self._neighbour_snapshot = None

    def _snapshot(self) -> list:
        """(object, x, y) of every non-landmark the neighbour search considers, in stock order."""
        return [
            (v, *v.position.tolist()) for v in self.vehicles + self.objects if not isinstance(v, Landmark)
        ]

    def step(self, dt: float) -> None:
        self.pending_lane_updates = pending = []
        try:
            for vehicle in self.vehicles:
                vehicle.step(dt)
        finally:
            self.pending_lane_updates = None
        if pending:
            self._update_lanes(pending)
        self._handle_collisions(dt)

    def _update_lanes(self, vehicles: list) -> None:
        network = self.network
        positions = np.array([v.position for v in vehicles], dtype=float)
        headings = np.array([v.heading for v in vehicles], dtype=float)
        for vehicle, lane_index in zip(vehicles, network.closest_lane_indexes(positions, headings)):
            vehicle.lane_index = lane_index
            vehicle.lane = network.get_lane(lane_index)
            if self.record_history:
                vehicle.history.appendleft(vehicle.create_from(vehicle))

    def _handle_collisions(self, dt: float) -> None:
        vehicles, objects = self.vehicles, self.objects
        count = len(vehicles)
        candidates = {}
        if count > 1:
            positions = np.array([v.position for v in vehicles], dtype=float)
            delta = positions[None, :, :] - positions[:, None, :]
            distance = np.sqrt(delta[..., 0] ** 2 + delta[..., 1] ** 2)
            diagonal = np.array([v.diagonal for v in vehicles], dtype=float)
            speed = np.array([v.speed for v in vehicles], dtype=float)
            threshold = (diagonal[:, None] + diagonal[None, :]) / 2 + speed[:, None] * dt
            # "not clearly apart" rather than "close": NaN states still get the stock check.
            maybe = np.triu(~(distance > threshold + PAIR_MARGIN), 1)
            for i, j in zip(*np.nonzero(maybe)):
                candidates.setdefault(int(i), []).append(int(j))
        if not candidates and not objects:
            return
        for i, vehicle in enumerate(vehicles):
            for j in candidates.get(i, ()):
                other = vehicles[j]
                if not _bodies_clearly_apart(vehicle, other, dt):
                    vehicle.handle_collisions(other, dt)
            for other in objects:
                vehicle.handle_collisions(other, dt)

    # --- queries ------------------------------------------------------------------------------
    def neighbour_vehicles(self, vehicle, lane_index=None):
        """Stock ``Road.neighbour_vehicles``; objects outside a lane's bounding box are skipped
        before any lane arithmetic (the stock ``on_lane`` test rejects them anyway)."""
        lane_index = lane_index or vehicle.lane_index
        if not lane_index:
            return None, None
        network = self.network
        lane = network.get_lane(lane_index)
        if not hasattr(lane, "contains_box"):
            return super().neighbour_vehicles(vehicle, lane_index)
        s = lane.local_coordinates(vehicle.position)[0]
        s_front = s_rear = None
        v_front = v_rear = None
        lanes_offsets = [(lane, 0)]
        if self.neighbour_vehicles_connected_lanes:
            _from, _to, _id = lane_index
            for next_lanes in network.graph.get(_to, {}).values():
                if _id < len(next_lanes):
                    lanes_offsets.append((next_lanes[_id], lane.length))
                elif next_lanes:
                    lanes_offsets.append((next_lanes[0], lane.length))
            for to_dict in network.graph.values():
                if _from in to_dict:
                    prev_lanes = to_dict[_from]
                    if _id < len(prev_lanes):
                        prev_lane = prev_lanes[_id]
                    elif prev_lanes:
                        prev_lane = prev_lanes[0]
                    else:
                        continue
                    lanes_offsets.append((prev_lane, -prev_lane.length))
            if not all(hasattr(l, "contains_box") for l, _ in lanes_offsets):
                return super().neighbour_vehicles(vehicle, lane_index)
        boxes = [self._box(search_lane) for search_lane, _ in lanes_offsets]
        snapshot = self._neighbour_snapshot
        if snapshot is None:
            snapshot = self._snapshot()
        for v, x, y in snapshot:
            if v is vehicle:
                continue
            for (search_lane, offset), (x_min, x_max, y_min, y_max) in zip(lanes_offsets, boxes):
                if not (x_min <= x <= x_max and y_min <= y <= y_max):
                    continue
                s_v, lat_v = search_lane.local_coordinates(v.position)
                if not search_lane.on_lane(v.position, s_v, lat_v, margin=NEIGHBOUR_MARGIN):
                    continue
                s_v += offset
                if s <= s_v and (s_front is None or s_v <= s_front):
                    s_front = s_v
                    v_front = v
                if s_v < s and (s_rear is None or s_v > s_rear):
                    s_rear = s_v
                    v_rear = v
                break
        return v_front, v_rear

    @staticmethod
    def _box(lane) -> tuple:
        box = lane.__dict__.get("_neighbour_box")
        if box is None:
            box = lane._neighbour_box = lane.contains_box(NEIGHBOUR_MARGIN)
        return box

    def close_objects_to(self, vehicle, distance, count=None, see_behind=True, sort=True, vehicles_only=False):
        """Stock ``Road.close_objects_to``, with ``np.linalg.norm`` as the equal ``sqrt(d.dot(d))``."""
        origin = vehicle.position

        def within(o) -> bool:
            delta = o.position - origin
            return math.sqrt(delta.dot(delta)) < distance

        vehicles = [
            v for v in self.vehicles
            if within(v) and v is not vehicle
            and (see_behind or -2 * vehicle.LENGTH < vehicle.lane_distance_to(v))
        ]
        obstacles = [o for o in self.objects if within(o) and -2 * vehicle.LENGTH < vehicle.lane_distance_to(o)]
        objects_ = vehicles if vehicles_only else vehicles + obstacles
        if sort:
            objects_ = sorted(objects_, key=lambda o: abs(vehicle.lane_distance_to(o)))
        if count:
            objects_ = objects_[:count]
        return objects_


def rectangles_clearly_apart(a: tuple, b: tuple, shift_x: float = 0.0, shift_y: float = 0.0) -> bool:
    """Whether an edge normal of rectangle ``a`` or ``b`` separates them by more than PAIR_MARGIN.

    Rectangles are (x, y, heading, length, width). ``shift`` is a's displacement relative to b:
    a's projection is stretched by it on each axis as ``utils.are_polygons_intersecting`` does.
    When this holds, the stock polygon test reports neither "intersecting" nor "will intersect"
    (it tests the same axes, up to sign) and no point of one rectangle lies in the other.
    """
    ax, ay, a_heading, a_length, a_width = a
    bx, by, b_heading, b_length, b_width = b
    ca, sa, cb, sb = math.cos(a_heading), math.sin(a_heading), math.cos(b_heading), math.sin(b_heading)
    for nx, ny in ((ca, sa), (-sa, ca), (cb, sb), (-sb, cb)):
        a_center = ax * nx + ay * ny
        b_center = bx * nx + by * ny
        a_half = a_length / 2 * abs(ca * nx + sa * ny) + a_width / 2 * abs(-sa * nx + ca * ny)
        b_half = b_length / 2 * abs(cb * nx + sb * ny) + b_width / 2 * abs(-sb * nx + cb * ny)
        min_a, max_a = a_center - a_half, a_center + a_half
        min_b, max_b = b_center - b_half, b_center + b_half
        shift = shift_x * nx + shift_y * ny
        if shift < 0:
            min_a += shift
        else:
            max_a += shift
        gap = min_b - max_a if min_a < min_b else min_a - max_b
        if gap > PAIR_MARGIN:
            return True
    return False


def rotated_rectangles_clearly_disjoint(rect_1: tuple, rect_2: tuple) -> bool:
    """A sufficient condition for ``utils.rotated_rectangles_intersect(rect_1, rect_2)`` to be false.

    Rectangles are (center, length, width, angle). The stock test places one rectangle's corners,
    mid-points and centre correctly but checks them against the other rectangle rotated by minus
    its angle (``point_in_rotated_rectangle`` rotates the point by +angle into the frame), so each
    direction of the test is ruled out against that mirrored rectangle.
    """
    (c1, l1, w1, h1), (c2, l2, w2, h2) = rect_1, rect_2
    (x1, y1), (x2, y2), h1, h2 = c1.tolist(), c2.tolist(), float(h1), float(h2)
    return rectangles_clearly_apart((x1, y1, h1, l1, w1), (x2, y2, -h2, l2, w2)) and rectangles_clearly_apart(
        (x2, y2, h2, l2, w2), (x1, y1, -h1, l1, w1)
    )


def _bodies_clearly_apart(vehicle, other, dt: float) -> bool:
    """The stock ``_is_colliding`` polygon test would find no contact now or within ``dt``."""
    (ax, ay), (bx, by) = vehicle.position.tolist(), other.position.tolist()
    a_speed, b_speed = vehicle.speed * dt, other.speed * dt
    a_heading, b_heading = float(vehicle.heading), float(other.heading)
    shift_x = a_speed * math.cos(a_heading) - b_speed * math.cos(b_heading)
    shift_y = a_speed * math.sin(a_heading) - b_speed * math.sin(b_heading)
    return rectangles_clearly_apart(
        (ax, ay, a_heading, vehicle.LENGTH, vehicle.WIDTH),
        (bx, by, b_heading, other.LENGTH, other.WIDTH),
        shift_x, shift_y,
    )


def predict_constant_speed(vehicle, times: np.ndarray):
    """``ControlledVehicle.predict_trajectory_constant_speed`` as arrays: (positions (T, 2), headings (T,)).

    The stock version walks the route once per time; this walks it once per route segment for all
    times together, with the same subtractions in the same order, and evaluates each lane's
    ``position(s, 0)`` / ``heading_at(s)`` element-wise (numpy's vector cos/sin/arctan give the
    scalar results), so the numbers are the stock numbers.
    """
    network = vehicle.road.network
    current = vehicle.lane_index
    route = vehicle.route or [current]

    def head(lane_index):
        if lane_index[2] is None:
            _id = current[2] if current[2] < len(network.graph[current[0]][current[1]]) else 0
            return (lane_index[0], lane_index[1], _id)
        return lane_index

    longitudinal = vehicle.lane.local_coordinates(vehicle.position)[0] + vehicle.speed * times
    segment = np.zeros(times.shape, dtype=int)
    active = np.ones(times.shape, dtype=bool)
    lanes = [network.get_lane(head(route[0]))]
    for k in range(len(route) - 1):
        length = lanes[k].length
        moving = active & (longitudinal > length)
        if not moving.any():
            break
        longitudinal = np.where(moving, longitudinal - length, longitudinal)
        segment[moving] = k + 1
        active = moving
        lanes.append(network.get_lane(head(route[k + 1])))
    positions = np.empty((times.size, 2))
    headings = np.empty(times.size)
    for k, lane in enumerate(lanes):
        at = segment == k
        if at.any():
            positions[at], headings[at] = _lane_points(lane, longitudinal[at])
    return positions, headings


def _lane_points(lane, longitudinal: np.ndarray):
    """``lane.position(s, 0)`` and ``lane.heading_at(s)`` for an array of s."""
    if isinstance(lane, SineLane):
        wave = lane.pulsation * longitudinal + lane.phase
        lateral = 0 + lane.amplitude * np.sin(wave)
        points = lane.start + longitudinal[:, None] * lane.direction + lateral[:, None] * lane.direction_lateral
        return points, lane.heading + np.arctan(lane.amplitude * lane.pulsation * np.cos(wave))
    if isinstance(lane, StraightLane):
        points = lane.start + longitudinal[:, None] * lane.direction + 0 * lane.direction_lateral
        return points, np.full(longitudinal.shape, lane.heading)
    if isinstance(lane, CircularLane):
        phi = lane.direction * longitudinal / lane.radius + lane.start_phase
        scale = lane.radius - 0 * lane.direction
        points = lane.center + scale * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return points, phi + np.pi / 2 * lane.direction
    points = np.array([lane.position(s, 0) for s in longitudinal])
    return points, np.array([lane.heading_at(s) for s in longitudinal])


class FastRoad(ObservedRoad, FastRoadCore):
    """The roundabout's road."""


class FastRegulatedRoad(ObservedRegulatedRoad, FastRoadCore):
    """The intersection's road: ``RegulatedRoad`` with one trajectory prediction per vehicle."""

    def enforce_road_rules(self) -> None:
        for v in self.vehicles:
            if getattr(v, "is_yielding", False):
                if v.yield_timer >= self.YIELD_DURATION * self.REGULATION_FREQUENCY:
                    v.target_speed = v.lane.speed_limit
                    delattr(v, "color")
                    v.is_yielding = False
                else:
                    v.yield_timer += 1
        vehicles = self.vehicles
        if len(vehicles) < 2:
            return
        for i, j in self._conflicting_pairs(vehicles):
            yielding_vehicle = self.respect_priorities(vehicles[i], vehicles[j])
            if (
                yielding_vehicle is not None
                and isinstance(yielding_vehicle, ControlledVehicle)
                and not isinstance(yielding_vehicle, MDPVehicle)
            ):
                yielding_vehicle.color = self.YIELDING_COLOR
                yielding_vehicle.target_speed = 0
                yielding_vehicle.is_yielding = True
                yielding_vehicle.yield_timer = 0

    def _conflicting_pairs(self, vehicles: list) -> list:
        """Pairs (i < j, in stock order) for which stock ``is_conflict_possible`` is true.

        Yielding changes only target speeds and flags, never what the predictions read, so all
        pairs can be decided from one prediction per vehicle before any side effect.
        """
        if type(self).is_conflict_possible is not RegulatedRoad.is_conflict_possible:
            return [
                (i, j) for i in range(len(vehicles) - 1) for j in range(i + 1, len(vehicles))
                if self.is_conflict_possible(vehicles[i], vehicles[j])
            ]
        predictions = [self._prediction(v) for v in vehicles]
        positions = np.stack([p for p, _ in predictions])  # (vehicles, times, 2)
        delta = positions[None, :, :, :] - positions[:, None, :, :]
        distance = np.sqrt(delta[..., 0] ** 2 + delta[..., 1] ** 2)
        length = np.array([v.LENGTH for v in vehicles], dtype=float)
        maybe = ~(distance > length[:, None, None] + PAIR_MARGIN)  # (i, j, time)
        pairs = np.triu(maybe.any(axis=2), 1)
        result = []
        for i, j in zip(*np.nonzero(pairs)):
            i, j = int(i), int(j)
            if self._exact_conflict(vehicles[i], vehicles[j], predictions[i], predictions[j], maybe[i, j]):
                result.append((i, j))
        return result

    @staticmethod
    def _prediction(vehicle):
        if isinstance(vehicle, ControlledVehicle) and (
            type(vehicle).predict_trajectory_constant_speed is ControlledVehicle.predict_trajectory_constant_speed
        ):
            return predict_constant_speed(vehicle, CONFLICT_TIMES)
        positions, headings = vehicle.predict_trajectory_constant_speed(CONFLICT_TIMES)
        return np.array(positions, dtype=float).reshape(-1, 2), np.array(headings, dtype=float)

    @staticmethod
    def _exact_conflict(v1, v2, prediction_1, prediction_2, maybe_at) -> bool:
        """The stock per-time loop of ``is_conflict_possible``, over the times not clearly apart."""
        (positions_1, headings_1), (positions_2, headings_2) = prediction_1, prediction_2
        for k in np.flatnonzero(maybe_at):
            delta = positions_2[k] - positions_1[k]
            if math.sqrt(delta.dot(delta)) > v1.LENGTH:  # == np.linalg.norm
                continue
            rect_1 = (positions_1[k], 1.5 * v1.LENGTH, 0.9 * v1.WIDTH, headings_1[k])
            rect_2 = (positions_2[k], 1.5 * v2.LENGTH, 0.9 * v2.WIDTH, headings_2[k])
            if rotated_rectangles_clearly_disjoint(rect_1, rect_2):
                continue
            if utils.rotated_rectangles_intersect(rect_1, rect_2):
                return True
        return False


FAST_ROAD_CLASSES = {ObservedRoad: FastRoad, ObservedRegulatedRoad: FastRegulatedRoad}


def accelerate_road(road: Road) -> Road:
    """Re-class an observed ROAD road (and its network and lanes) to the fast core, in place."""
    fast_class = FAST_ROAD_CLASSES.get(type(road))
    if fast_class is None:
        raise TypeError(
            f"fast core: no fast twin for road class {type(road).__name__}; expected one of "
            f"{sorted(c.__name__ for c in FAST_ROAD_CLASSES)}"
        )
    road.__class__ = fast_class
    accelerate_network(road.network)
    return road
