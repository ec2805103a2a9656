"""The Kinematics observation read from the vector road's state matrix.

The same table as ``KinematicObservation`` (and the fast core's twin, whose normalisation it
reuses): the ego's row, then the nearest vehicles along the ego's lane (``kernels.close_vehicles``),
features from each vehicle's state computed as ``Vehicle.to_dict`` computes them.
"""

from __future__ import annotations

import numpy as np

from msgs_json.vocabulary import DESTINATION_FEATURES
from road_sim_node.fast_core.observation import DIRECT_FEATURES, FastKinematicObservation, destination_direction
from road_sim_node.vector_core import kernels as k


class VectorKinematicObservation(FastKinematicObservation):
    def observe(self) -> np.ndarray:
        road = self.env.road
        features = list(self.features)
        if (not road or not getattr(road, "vectorised", False) or not set(features) <= DIRECT_FEATURES
                or not self.include_obstacles and road.objects or self.order != "sorted"):
            return super().observe()
        state = road.synced_state()
        vehicles = road.state_vehicles
        ego = self.observer_vehicle
        ego_row = next((row for row, v in enumerate(vehicles) if v is ego), None)
        if ego_row is None:
            return super().observe()
        close = k.close_vehicles(road.lane_table.array, state, ego_row, float(self.env.PERCEPTION_DISTANCE),
                                 bool(self.see_behind), self.vehicles_count - 1)
        rows = np.concatenate([[ego_row], close[-self.vehicles_count + 1:]]) if close.size else np.array([ego_row])
        heading, speed = state[rows, k.S_HEADING], state[rows, k.S_SPEED]
        cos_h, sin_h = np.cos(heading), np.sin(heading)
        columns = {
            "presence": np.ones(rows.size), "x": state[rows, k.S_X], "y": state[rows, k.S_Y],
            "vx": speed * cos_h, "vy": speed * sin_h, "heading": heading, "cos_h": cos_h, "sin_h": sin_h,
        }
        if not set(DESTINATION_FEATURES).isdisjoint(features):
            directions = np.zeros((rows.size, 2))
            for index, row in enumerate(rows):
                if index == 0 or self.observe_intentions:  # the ego's own route; the others' turn signals
                    directions[index] = destination_direction(vehicles[row], state[row, [k.S_X, k.S_Y]])
            columns["cos_d"], columns["sin_d"] = directions[:, 0], directions[:, 1]
        values = np.stack([columns[f] for f in features], axis=1)
        if not self.absolute:
            for f in ("x", "y", "vx", "vy"):
                if f in features:
                    column = features.index(f)
                    values[1:, column] -= values[0, column]
        if self.normalize:
            values = self._normalize(values, features)
        obs = np.zeros((max(self.vehicles_count, rows.size), len(features)))
        obs[: rows.size] = values
        return obs.astype(self.dtype)

    @property
    def dtype(self):
        """The space's dtype (``space()`` builds a gymnasium Box, which costs more than the table)."""
        dtype = self.__dict__.get("_dtype")
        if dtype is None:
            dtype = self._dtype = self.space().dtype
        return dtype
