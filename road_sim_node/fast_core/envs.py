"""ROAD's intersection and roundabout environments on the fast core.

Each is the stock-core class (``road_sim_node.envs``) with its road, network, lanes, traffic,
ego, observation and action types swapped for the fast twins in this package after highway-env
has built them, so scenario construction, random draws and episode logic stay highway-env's.
"""

from __future__ import annotations

from highway_env.envs.common.action import DiscreteMetaAction
from highway_env.envs.common.observation import KinematicObservation

from road_sim_node.envs import RoadIntersectionEnv, RoadRoundaboutEnv
from road_sim_node.fast_core.observation import FastDiscreteMetaAction, FastKinematicObservation
from road_sim_node.fast_core.road import accelerate_road
from road_sim_node.fast_core.vehicles import FAST_VEHICLE_PATHS


class FastEnvMixin:
    CORE = "fast"

    @classmethod
    def default_config(cls) -> dict:
        config = super().default_config()
        path = config["other_vehicles_type"]
        config["other_vehicles_type"] = FAST_VEHICLE_PATHS.get(path, path)
        return config

    def define_spaces(self) -> None:
        super().define_spaces()
        if type(self.observation_type) is KinematicObservation:
            self.observation_type.__class__ = FastKinematicObservation
        if type(self.action_type) is DiscreteMetaAction:
            self.action_type.__class__ = FastDiscreteMetaAction

    def _reset(self) -> None:
        # A config naming highway-env's own IDM traffic still gets its fast twin.
        path = self.config["other_vehicles_type"]
        self.config["other_vehicles_type"] = FAST_VEHICLE_PATHS.get(path, path)
        super()._reset()

    def _make_road(self) -> None:
        super()._make_road()
        accelerate_road(self.road)


class FastRoadIntersectionEnv(FastEnvMixin, RoadIntersectionEnv):
    pass


class FastRoadRoundaboutEnv(FastEnvMixin, RoadRoundaboutEnv):
    pass


ENV_CLASSES = {"intersection": FastRoadIntersectionEnv, "roundabout": FastRoadRoundaboutEnv}
