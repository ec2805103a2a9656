"""highway-env's IDM traffic and MDP ego with the same arithmetic and less interpreter overhead.

Each override follows the stock method operation by operation (same order, so the same rounding):
``np.clip`` on scalars becomes ``min``/``max`` (identical for every float, NaN included), ``np.cos``/
``np.sin`` become ``math`` (bit-identical), and the numpy SIMD functions whose results differ from
``math`` (``arctan``, ``arcsin``, ``tan``, ``power``) remain numpy calls. The lane update after a
kinematic step is deferred to the road, which resolves all vehicles of a frame in one pass.
"""

from __future__ import annotations

import math

import numpy as np
from highway_env import utils
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.controller import ControlledVehicle, MDPVehicle
from highway_env.vehicle.kinematics import Vehicle

from road_sim_node.envs import IntersectionTraffic
from road_sim_node.fast_core.lanes import wrap_to_pi

_arctan = np.arctan
_arcsin = np.arcsin
_tan = np.tan
_power = np.power
QUARTER_PI = np.pi / 4


def not_zero(x: float, eps: float = 1e-2) -> float:
    if abs(x) > eps:
        return x
    elif x >= 0:
        return eps
    return -eps


class FastVehicleMixin:
    """Fast kinematics, lane following and lane bookkeeping for ControlledVehicle subclasses."""

    @property
    def direction(self) -> np.ndarray:
        heading = self.heading
        return np.array([math.cos(heading), math.sin(heading)])

    @property
    def velocity(self) -> np.ndarray:
        heading, speed = self.heading, self.speed
        return np.array([speed * math.cos(heading), speed * math.sin(heading)])

    def _kinematic_step(self, dt: float) -> None:
        """``Vehicle.step``."""
        self.clip_actions()
        action = self.action
        beta = float(_arctan(1 / 2 * _tan(action["steering"])))
        speed = self.speed
        heading_beta = self.heading + beta
        position = self.position
        position[0] = position[0] + speed * math.cos(heading_beta) * dt
        position[1] = position[1] + speed * math.sin(heading_beta) * dt
        if self.impact is not None:
            position += self.impact
            self.crashed = True
            self.impact = None
        self.heading += speed * math.sin(beta) / (self.LENGTH / 2) * dt
        self.speed += action["acceleration"] * dt
        self.on_state_update()

    def on_state_update(self) -> None:
        road = self.road
        if not road:
            return
        pending = getattr(road, "pending_lane_updates", None)
        if pending is not None:
            pending.append(self)  # the road resolves the whole frame's lanes at once
            return
        self.lane_index = road.network.get_closest_lane_index(self.position, self.heading)
        self.lane = road.network.get_lane(self.lane_index)
        if road.record_history:
            self.history.appendleft(self.create_from(self))

    def steering_control(self, target_lane_index) -> float:
        """``ControlledVehicle.steering_control``."""
        target_lane = self.road.network.get_lane(target_lane_index)
        longitudinal, lateral = target_lane.local_coordinates(self.position)
        speed = self.speed
        lane_future_heading = target_lane.heading_at(longitudinal + speed * self.TAU_PURSUIT)
        lateral_speed_command = -self.KP_LATERAL * lateral
        heading_command = _arcsin(min(max(lateral_speed_command / not_zero(speed), -1), 1))
        heading_ref = lane_future_heading + min(max(heading_command, -QUARTER_PI), QUARTER_PI)
        heading_rate_command = self.KP_HEADING * wrap_to_pi(heading_ref - self.heading)
        slip_angle = _arcsin(min(max(self.LENGTH / 2 / not_zero(speed) * heading_rate_command, -1), 1))
        steering_angle = _arctan(2 * _tan(slip_angle))
        limit = self.MAX_STEERING_ANGLE
        return float(min(max(steering_angle, -limit), limit))

    def _controlled_act(self, action=None) -> None:
        """``ControlledVehicle.act``."""
        self.follow_road()
        if action == "FASTER":
            self.target_speed += self.DELTA_SPEED
        elif action == "SLOWER":
            self.target_speed -= self.DELTA_SPEED
        elif action in ("LANE_RIGHT", "LANE_LEFT"):
            _from, _to, _id = self.target_lane_index
            step = 1 if action == "LANE_RIGHT" else -1
            target_lane_index = (
                _from, _to, np.clip(_id + step, 0, len(self.road.network.graph[_from][_to]) - 1)
            )
            if self.road.network.get_lane(target_lane_index).is_reachable_from(self.position):
                self.target_lane_index = target_lane_index
        limit = self.MAX_STEERING_ANGLE
        Vehicle.act(
            self,
            {
                "steering": min(max(self.steering_control(self.target_lane_index), -limit), limit),
                "acceleration": self.speed_control(self.target_speed),
            },
        )


class FastIDMVehicle(FastVehicleMixin, IDMVehicle):
    """``IDMVehicle`` (the intersection and roundabout traffic)."""

    def act(self, action=None) -> None:
        if self.crashed:
            return
        self.follow_road()
        if self.enable_lane_change:
            self.change_lane_policy()
        limit = self.MAX_STEERING_ANGLE
        steering = min(max(self.steering_control(self.target_lane_index), -limit), limit)
        road = self.road
        front_vehicle, rear_vehicle = road.neighbour_vehicles(self, self.lane_index)
        acceleration = self.acceleration(ego_vehicle=self, front_vehicle=front_vehicle, rear_vehicle=rear_vehicle)
        if self.lane_index != self.target_lane_index:
            front_vehicle, rear_vehicle = road.neighbour_vehicles(self, self.target_lane_index)
            target_idm_acceleration = self.acceleration(
                ego_vehicle=self, front_vehicle=front_vehicle, rear_vehicle=rear_vehicle
            )
            acceleration = min(acceleration, target_idm_acceleration)
        acceleration = min(max(acceleration, -self.ACC_MAX), self.ACC_MAX)
        Vehicle.act(self, {"steering": steering, "acceleration": acceleration})

    def step(self, dt: float) -> None:
        self.timer += dt
        self._kinematic_step(dt)

    def acceleration(self, ego_vehicle, front_vehicle=None, rear_vehicle=None) -> float:
        if not ego_vehicle or not isinstance(ego_vehicle, Vehicle):
            return 0
        ego_target_speed = getattr(ego_vehicle, "target_speed", 0)
        if ego_vehicle.lane and ego_vehicle.lane.speed_limit is not None:
            ego_target_speed = min(max(ego_target_speed, 0), ego_vehicle.lane.speed_limit)
        acceleration = self.COMFORT_ACC_MAX * (
            1 - _power(max(ego_vehicle.speed, 0) / abs(not_zero(ego_target_speed)), self.DELTA)
        )
        if front_vehicle:
            d = ego_vehicle.lane_distance_to(front_vehicle)
            gap_ratio = self.desired_gap(ego_vehicle, front_vehicle) / not_zero(d)
            acceleration -= self.COMFORT_ACC_MAX * (gap_ratio * gap_ratio)  # np.power(x, 2) is x * x
        return acceleration

    def desired_gap(self, ego_vehicle, front_vehicle=None, projected: bool = True) -> float:
        ab = -self.COMFORT_ACC_MAX * self.COMFORT_ACC_MIN
        dv = (
            (ego_vehicle.velocity - front_vehicle.velocity).dot(ego_vehicle.direction)
            if projected
            else ego_vehicle.speed - front_vehicle.speed
        )
        return (
            self.DISTANCE_WANTED + ego_vehicle.speed * self.TIME_WANTED
            + ego_vehicle.speed * dv / (2 * math.sqrt(ab))
        )


class FastMDPVehicle(FastVehicleMixin, MDPVehicle):
    """``MDPVehicle`` (the ego)."""

    def act(self, action=None) -> None:
        if action == "FASTER":
            self.speed_index = self.speed_to_index(self.speed) + 1
        elif action == "SLOWER":
            self.speed_index = self.speed_to_index(self.speed) - 1
        else:
            self._controlled_act(action)
            return
        self.speed_index = int(np.clip(self.speed_index, 0, self.target_speeds.size - 1))
        self.target_speed = self.index_to_speed(self.speed_index)
        self._controlled_act()

    def step(self, dt: float) -> None:
        self._kinematic_step(dt)


class FastIntersectionTraffic(FastIDMVehicle, IntersectionTraffic):
    """Fast twin of the intersection's own traffic class (see ``road_sim_node.envs.IntersectionTraffic``)."""


FAST_VEHICLE_PATHS = {
    utils.get_class_path(IDMVehicle): utils.get_class_path(FastIDMVehicle),
    utils.get_class_path(IntersectionTraffic): utils.get_class_path(FastIntersectionTraffic),
}
"""Stock ``other_vehicles_type`` class paths and the fast class that replaces each."""

assert issubclass(FastIDMVehicle, ControlledVehicle)
