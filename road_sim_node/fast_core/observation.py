"""Kinematics observation and meta-action types of the fast core.

Stock ``KinematicObservation.observe`` builds three pandas DataFrames per policy step; for a
15 x 7 matrix that costs more than the values. The same rows, the same ``lmap``/clip arithmetic
(element-wise, so pandas and numpy round alike) and the same float32 cast, on plain numpy.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from highway_env import utils
from highway_env.envs.common.action import DiscreteMetaAction
from highway_env.envs.common.observation import KinematicObservation
from highway_env.road.lane import AbstractLane
from highway_env.vehicle.kinematics import Vehicle

from msgs_json.vocabulary import DESTINATION_FEATURES
from road_sim_node.fast_core.vehicles import FastMDPVehicle

DIRECT_FEATURES = frozenset({"presence", "x", "y", "vx", "vy", "heading", "cos_h", "sin_h", "cos_d", "sin_d"})
"""Features computed here as ``Vehicle.to_dict`` computes them (the others fall back to it)."""
# DESTINATION_FEATURES (msgs_json.vocabulary): always in the ego's row, in the others' rows only
# with ``observe_intentions`` (their turn signals), zeros otherwise, as in ``to_dict``.
RELATIVE_FEATURES = ("x", "y", "vx", "vy")
"""Features that ``to_dict`` makes relative to an origin vehicle."""


def _direct_row(vehicle) -> dict:
    """The ``Vehicle.to_dict`` entries of :data:`DIRECT_FEATURES`, computed the same way."""
    heading, speed = vehicle.heading, vehicle.speed
    cos_h, sin_h = math.cos(heading), math.sin(heading)
    return {
        "presence": 1,
        "x": vehicle.position[0],
        "y": vehicle.position[1],
        "vx": speed * cos_h,
        "vy": speed * sin_h,
        "heading": heading,
        "cos_h": cos_h,
        "sin_h": sin_h,
    }


def destination_direction(vehicle, position: np.ndarray) -> np.ndarray:
    """``Vehicle.destination_direction`` with the vehicle at ``position`` (the vector core passes
    its state matrix's), the same arithmetic: the unit vector to the end of the route's last lane."""
    route = getattr(vehicle, "route", None)
    if not route:
        return np.zeros((2,))  # stock: the destination is the position itself
    last = route[-1] if route[-1][-1] is not None else (*route[-1][:-1], 0)
    lane = vehicle.road.network.get_lane(last)
    delta = lane.position(lane.length, 0) - position
    if (delta != 0).any():
        return delta / np.linalg.norm(delta)
    return np.zeros((2,))


def _add_destination(row: dict, vehicle, observed: bool) -> dict:
    direction = destination_direction(vehicle, vehicle.position) if observed else (0, 0)
    row["cos_d"], row["sin_d"] = direction[0], direction[1]
    return row


class FastKinematicObservation(KinematicObservation):
    def observe(self) -> np.ndarray:
        if not self.env.road:
            return np.zeros(self.space().shape)
        features = list(self.features)
        if not set(features) <= DIRECT_FEATURES or not all(
            isinstance(v, Vehicle) for v in self.env.road.vehicles
        ):
            return super().observe()
        ego = self.observer_vehicle
        destinations = not set(DESTINATION_FEATURES).isdisjoint(features)
        rows = [_add_destination(_direct_row(ego), ego, True) if destinations else _direct_row(ego)]
        close_vehicles = self.env.road.close_objects_to(
            ego,
            self.env.PERCEPTION_DISTANCE,
            count=self.vehicles_count - 1,
            see_behind=self.see_behind,
            sort=self.order == "sorted",
            vehicles_only=not self.include_obstacles,
        )
        if close_vehicles:
            if not all(isinstance(v, Vehicle) for v in close_vehicles):
                return super().observe()
            origin = None if self.absolute else rows[0]
            for v in close_vehicles[-self.vehicles_count + 1:]:
                row = _direct_row(v)
                if destinations:
                    _add_destination(row, v, self.observe_intentions)
                if origin is not None:
                    for key in RELATIVE_FEATURES:
                        row[key] -= origin[key]
                rows.append(row)
        values = np.array([[row[f] for f in features] for row in rows], dtype=float)
        if self.normalize:
            values = self._normalize(values, features)
        obs = np.zeros((max(self.vehicles_count, len(rows)), len(features)))
        obs[: len(rows)] = values
        if self.order == "shuffled":
            self.env.np_random.shuffle(obs[1:])
        return obs.astype(self.space().dtype)

    def _normalize(self, values: np.ndarray, features: list) -> np.ndarray:
        """``KinematicObservation.normalize_obs`` on an array."""
        if not self.features_range:
            side_lanes = self.env.road.network.all_side_lanes(self.observer_vehicle.lane_index)
            self.features_range = {
                "x": [-5.0 * Vehicle.MAX_SPEED, 5.0 * Vehicle.MAX_SPEED],
                "y": [-AbstractLane.DEFAULT_WIDTH * len(side_lanes), AbstractLane.DEFAULT_WIDTH * len(side_lanes)],
                "vx": [-2 * Vehicle.MAX_SPEED, 2 * Vehicle.MAX_SPEED],
                "vy": [-2 * Vehicle.MAX_SPEED, 2 * Vehicle.MAX_SPEED],
            }
        for feature, f_range in self.features_range.items():
            if feature in features:
                k = features.index(feature)
                column = utils.lmap(values[:, k], [f_range[0], f_range[1]], [-1, 1])
                if self.clip:
                    column = np.clip(column, -1, 1)
                values[:, k] = column
        return values


class FastDiscreteMetaAction(DiscreteMetaAction):
    """``DiscreteMetaAction`` whose ego is a :class:`FastMDPVehicle`."""

    @property
    def vehicle_class(self):
        return functools.partial(FastMDPVehicle, target_speeds=self.target_speeds)
