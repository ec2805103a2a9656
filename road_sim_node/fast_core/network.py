"""A road network that finds a position's closest lane by testing all lanes in one numpy pass.

Stock ``get_closest_lane_index`` evaluates ``distance_with_heading`` lane by lane in Python for every
vehicle at every frame. Here the same distance is computed for all lanes at once with array
arithmetic; it can differ from the stock value by rounding (~1e-13 m), so every lane whose distance
lies within ``TIE_MARGIN`` of the best is re-evaluated with highway-env's own lane code, and the
first minimum among those wins, as in stock. Any lane outside the margin is strictly farther under
either arithmetic, so the answer is always the stock answer; the re-evaluation is only needed near
lane junctions, where two lanes are almost equally close.
"""

from __future__ import annotations

import numpy as np
from highway_env.road.lane import CircularLane, SineLane, StraightLane
from highway_env.road.road import RoadNetwork

from road_sim_node.fast_core.lanes import PI, TWO_PI, accelerate_lane

TIE_MARGIN = 1e-7
"""[m] lanes closer than this to the best approximate distance are re-checked exactly."""


def _wrap(x: np.ndarray) -> np.ndarray:
    return ((x + PI) % TWO_PI) - PI


class LaneIndex:
    """Geometry arrays of every lane, in the network's iteration order (the stock tie order)."""

    def __init__(self, network: RoadNetwork):
        self.indexes, self.lanes = [], []
        for _from, to_dict in network.graph.items():
            for _to, lanes in to_dict.items():
                for _id, lane in enumerate(lanes):
                    self.indexes.append((_from, _to, _id))
                    self.lanes.append(lane)
        self.supported = all([accelerate_lane(lane) for lane in self.lanes])
        if not self.supported:
            return
        straight = [k for k, lane in enumerate(self.lanes) if isinstance(lane, StraightLane)]
        circular = [k for k, lane in enumerate(self.lanes) if isinstance(lane, CircularLane)]
        self.straight_at = np.array(straight, dtype=int)
        self.circular_at = np.array(circular, dtype=int)
        s_lanes = [self.lanes[k] for k in straight]
        self.s_start = np.array([lane.start for lane in s_lanes], dtype=float).reshape(-1, 2)
        self.s_direction = np.array([lane.direction for lane in s_lanes], dtype=float).reshape(-1, 2)
        self.s_lateral = np.array([lane.direction_lateral for lane in s_lanes], dtype=float).reshape(-1, 2)
        self.s_heading = np.array([lane.heading for lane in s_lanes], dtype=float)
        self.s_length = np.array([lane.length for lane in s_lanes], dtype=float)
        is_sine = [isinstance(lane, SineLane) for lane in s_lanes]
        self.any_sine = any(is_sine)
        self.s_amplitude = np.array([lane.amplitude if sine else 0.0 for lane, sine in zip(s_lanes, is_sine)])
        self.s_pulsation = np.array([lane.pulsation if sine else 0.0 for lane, sine in zip(s_lanes, is_sine)])
        self.s_phase = np.array([lane.phase if sine else 0.0 for lane, sine in zip(s_lanes, is_sine)])
        c_lanes = [self.lanes[k] for k in circular]
        self.c_center = np.array([lane.center for lane in c_lanes], dtype=float).reshape(-1, 2)
        self.c_radius = np.array([lane.radius for lane in c_lanes], dtype=float)
        self.c_start_phase = np.array([lane.start_phase for lane in c_lanes], dtype=float)
        self.c_direction = np.array([lane.direction for lane in c_lanes], dtype=float)
        self.c_length = np.array([lane.length for lane in c_lanes], dtype=float)
        # phi - start_phase and the lane heading follow from the wrapped relative angle directly.
        self.c_heading_offset = self.c_start_phase + PI / 2 * self.c_direction
        self.s_offset = np.einsum("lk,lk->l", self.s_start, self.s_direction)
        self.r_offset = np.einsum("lk,lk->l", self.s_start, self.s_lateral)
        self.column_lane = np.concatenate([self.straight_at, self.circular_at]).astype(int)
        """Network-order lane number of each column of :meth:`approximate_distances`."""

    def approximate_distances(self, positions: np.ndarray, headings: np.ndarray) -> np.ndarray:
        """(vehicles, lanes) ``distance_with_heading``, up to rounding; columns in ``column_lane`` order."""
        x, y, h = positions[:, 0:1], positions[:, 1:2], headings[:, None]
        parts = []
        if self.straight_at.size:
            s = x * self.s_direction[:, 0] + y * self.s_direction[:, 1] - self.s_offset
            r = x * self.s_lateral[:, 0] + y * self.s_lateral[:, 1] - self.r_offset
            lane_heading = self.s_heading
            if self.any_sine:
                wave = self.s_pulsation * s + self.s_phase
                r = r - self.s_amplitude * np.sin(wave)
                lane_heading = lane_heading + np.arctan(self.s_amplitude * self.s_pulsation * np.cos(wave))
            beyond = np.maximum(s - self.s_length, 0) + np.maximum(-s, 0)
            parts.append(np.abs(r) + beyond + np.abs(_wrap(h - lane_heading)))
        if self.circular_at.size:
            dx, dy = x - self.c_center[:, 0], y - self.c_center[:, 1]
            relative_phi = _wrap(np.arctan2(dy, dx) - self.c_start_phase)
            s = self.c_direction * relative_phi * self.c_radius
            r = self.c_direction * (self.c_radius - np.sqrt(dx * dx + dy * dy))
            lane_heading = relative_phi + self.c_heading_offset
            beyond = np.maximum(s - self.c_length, 0) + np.maximum(-s, 0)
            parts.append(np.abs(r) + beyond + np.abs(_wrap(h - lane_heading)))
        return parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)

    def resolve(self, approximate: np.ndarray, position, heading):
        """The stock argmin for one position, from its approximate distance row (None: NaN seen)."""
        if np.isnan(approximate).any():
            return None
        best = int(np.argmin(approximate))
        near = np.sort(self.column_lane[approximate <= approximate[best] + TIE_MARGIN])
        if near.size == 1:
            return self.indexes[int(near[0])]
        # Exact stock distances, first minimum in network order: the stock tie rule.
        exact = [self.lanes[k]._stock_twin.distance_with_heading(position, heading) for k in near]
        return self.indexes[int(near[int(np.argmin(exact))])]

    def resolve_rows(self, rows: np.ndarray, positions, headings) -> list:
        """:meth:`resolve` for every row; rows without a near tie need no Python work."""
        best = np.argmin(rows, axis=1)
        best_value = rows[np.arange(len(rows)), best]
        unique = ((rows <= best_value[:, None] + TIE_MARGIN).sum(axis=1) == 1) & ~np.isnan(best_value)
        indexes, column_lane = self.indexes, self.column_lane.tolist()
        return [
            indexes[column_lane[b]] if ok else self.resolve(rows[k], positions[k], headings[k])
            for k, (b, ok) in enumerate(zip(best.tolist(), unique.tolist()))
        ]


class FastRoadNetwork(RoadNetwork):
    """``RoadNetwork`` with a vectorised, exact ``get_closest_lane_index``."""

    _lane_index: LaneIndex | None = None

    @property
    def lane_index_table(self) -> LaneIndex:
        if self._lane_index is None:
            self._lane_index = LaneIndex(self)
        return self._lane_index

    def add_lane(self, _from: str, _to: str, lane) -> None:
        super().add_lane(_from, _to, lane)
        self._lane_index = None

    def get_closest_lane_index(self, position, heading=None):
        table = self.lane_index_table
        if heading is None or not table.supported:
            return super().get_closest_lane_index(position, heading)
        position = np.asarray(position, dtype=float)
        row = table.approximate_distances(position[None], np.array([float(heading)]))[0]
        found = table.resolve(row, position, heading)
        return super().get_closest_lane_index(position, heading) if found is None else found

    def closest_lane_indexes(self, positions: np.ndarray, headings: np.ndarray) -> list:
        """``get_closest_lane_index`` of many (position, heading) pairs in one pass."""
        table = self.lane_index_table
        if not table.supported:
            return [super(FastRoadNetwork, self).get_closest_lane_index(p, h) for p, h in zip(positions, headings)]
        rows = table.approximate_distances(positions, headings)
        result = table.resolve_rows(rows, positions, headings)
        for k, found in enumerate(result):
            if found is None:
                result[k] = super().get_closest_lane_index(positions[k], headings[k])
        return result


def accelerate_network(network: RoadNetwork) -> FastRoadNetwork:
    """Re-class a stock ``RoadNetwork`` (and its lanes) to the fast core, in place."""
    if type(network) is RoadNetwork:
        network.__class__ = FastRoadNetwork
    elif not isinstance(network, FastRoadNetwork):
        raise TypeError(
            f"fast core: road network of class {type(network).__name__} has no fast twin; "
            "expected highway_env.road.road.RoadNetwork"
        )
    network._lane_index = None
    network.lane_index_table  # re-classes the lanes now, before any vehicle looks them up
    return network
