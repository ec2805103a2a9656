"""Lane geometry with the same numbers as highway-env's, at less interpreter cost.

Every method here returns bit-for-bit what the stock method returns. That rests on three facts
measured with numpy 2.2 on this AVX-512 machine (the premises are re-checked by
``tests/test_fast_core.py``): ``math.sin``/``math.cos``/``math.sqrt`` equal numpy's; numpy's SIMD
``arctan``/``arctan2``/``arcsin``/``tan``/``power`` do *not* equal ``math``'s (between 1 call in 600
and 1 in 12 differs by an ulp), so those stay numpy calls, on scalars or element-wise on arrays,
which give the same results; and ``np.dot`` of two 2-vectors is ``fma(a1, b1, a0 * b0)``, which
Python 3.11 cannot reproduce, so dot products stay ``ndarray.dot``.

Lanes are re-classed in place (``lane.__class__ = FastStraightLane``): the object keeps the
attributes highway-env built, only hot methods change.
"""

from __future__ import annotations

import copy
import math

import numpy as np
from highway_env.road.lane import CircularLane, SineLane, StraightLane

PI = math.pi
TWO_PI = 2 * math.pi
HALF_PI = math.pi / 2
_arctan = np.arctan
BOX_TOLERANCE = 1e-6
"""[m] slack on lane bounding boxes, far above rounding error."""
_arctan2 = np.arctan2


def wrap_to_pi(x: float) -> float:
    """``highway_env.utils.wrap_to_pi`` on Python floats (float % has numpy's floor semantics)."""
    return ((x + PI) % TWO_PI) - PI


class FastLaneMixin:
    """Shared fast methods; the stock twin is kept for exact re-evaluation of near ties."""

    def _prepare(self) -> None:
        self._end_margin = self.length - self.VEHICLE_LENGTH / 2

    def contains_box(self, margin: float) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) holding every position with ``on_lane(..., margin)``.

        Positions outside it are certainly off the lane, so neighbour searches skip them before
        any lane arithmetic; positions inside are tested with the exact stock predicate.
        """
        raise NotImplementedError

    def on_lane(self, position, longitudinal=None, lateral=None, margin=0) -> bool:
        if longitudinal is None or lateral is None:
            longitudinal, lateral = self.local_coordinates(position)
        return (
            abs(lateral) <= self.width_at(longitudinal) / 2 + margin
            and -self.VEHICLE_LENGTH <= longitudinal < self.length + self.VEHICLE_LENGTH
        )

    def after_end(self, position, longitudinal=None, lateral=None) -> bool:
        if not longitudinal:
            longitudinal = self.local_coordinates(position)[0]
        return longitudinal > self._end_margin

    def distance(self, position) -> float:
        s, r = self.local_coordinates(position)
        return abs(r) + max(s - self.length, 0) + max(0 - s, 0)

    def distance_with_heading(self, position, heading, heading_weight: float = 1.0):
        if heading is None:
            return self.distance(position)
        s, r = self.local_coordinates(position)
        angle = abs(wrap_to_pi(heading - self.heading_at(s)))
        return abs(r) + max(s - self.length, 0) + max(0 - s, 0) + heading_weight * angle

    def local_angle(self, heading: float, long_offset: float):
        return wrap_to_pi(heading - self.heading_at(long_offset))

    def width_at(self, longitudinal: float) -> float:
        return self.width


class FastStraightLane(FastLaneMixin, StraightLane):
    def _prepare(self) -> None:
        super()._prepare()
        self._start = (float(self.start[0]), float(self.start[1]))
        self._direction = (float(self.direction[0]), float(self.direction[1]))
        self._lateral = (float(self.direction_lateral[0]), float(self.direction_lateral[1]))

    def contains_box(self, margin: float) -> tuple[float, float, float, float]:
        half = self.width / 2 + margin + abs(getattr(self, "amplitude", 0.0))
        corners = [
            self.start + s * self.direction + r * self.direction_lateral
            for s in (-self.VEHICLE_LENGTH, self.length + self.VEHICLE_LENGTH)
            for r in (-half, half)
        ]
        xs, ys = [c[0] for c in corners], [c[1] for c in corners]
        return min(xs) - BOX_TOLERANCE, max(xs) + BOX_TOLERANCE, min(ys) - BOX_TOLERANCE, max(ys) + BOX_TOLERANCE

    def local_coordinates(self, position) -> tuple[float, float]:
        delta = position - self.start
        return float(delta.dot(self.direction)), float(delta.dot(self.direction_lateral))

    def position(self, longitudinal: float, lateral: float) -> np.ndarray:
        (sx, sy), (dx, dy), (lx, ly) = self._start, self._direction, self._lateral
        # Same operation order as start + longitudinal * direction + lateral * direction_lateral.
        return np.array([sx + longitudinal * dx + lateral * lx, sy + longitudinal * dy + lateral * ly])

    # heading_at is StraightLane's own (the lane's heading): the observer recognises it by that.


class FastSineLane(FastStraightLane, SineLane):
    def local_coordinates(self, position) -> tuple[float, float]:
        longitudinal, lateral = FastStraightLane.local_coordinates(self, position)
        return longitudinal, lateral - self.amplitude * math.sin(self.pulsation * longitudinal + self.phase)

    def position(self, longitudinal: float, lateral: float) -> np.ndarray:
        return FastStraightLane.position(
            self, longitudinal, lateral + self.amplitude * math.sin(self.pulsation * longitudinal + self.phase)
        )

    def heading_at(self, longitudinal: float) -> float:
        return self.heading + _arctan(
            self.amplitude * self.pulsation * math.cos(self.pulsation * longitudinal + self.phase)
        )


class FastCircularLane(FastLaneMixin, CircularLane):
    def _prepare(self) -> None:
        super()._prepare()
        self._center = (float(self.center[0]), float(self.center[1]))
        self._heading_offset = np.pi / 2 * self.direction

    def contains_box(self, margin: float) -> tuple[float, float, float, float]:
        reach = self.radius + self.width / 2 + margin + BOX_TOLERANCE
        cx, cy = self._center
        return cx - reach, cx + reach, cy - reach, cy + reach

    def local_coordinates(self, position) -> tuple[float, float]:
        delta = position - self.center
        phi = float(_arctan2(delta[1], delta[0]))
        phi = self.start_phase + wrap_to_pi(phi - self.start_phase)
        r = math.sqrt(delta.dot(delta))  # == np.linalg.norm(delta)
        return self.direction * (phi - self.start_phase) * self.radius, self.direction * (self.radius - r)

    def position(self, longitudinal: float, lateral: float) -> np.ndarray:
        phi = self.direction * longitudinal / self.radius + self.start_phase
        scale = self.radius - lateral * self.direction
        cx, cy = self._center
        return np.array([cx + scale * math.cos(phi), cy + scale * math.sin(phi)])

    def heading_at(self, longitudinal: float) -> float:
        return self.direction * longitudinal / self.radius + self.start_phase + self._heading_offset


FAST_LANE_CLASSES = {StraightLane: FastStraightLane, SineLane: FastSineLane, CircularLane: FastCircularLane}
STOCK_LANE_CLASSES = {fast: stock for stock, fast in FAST_LANE_CLASSES.items()}


def accelerate_lane(lane) -> bool:
    """Re-class a stock lane to its fast twin in place; False if its type has no fast twin.

    The lane keeps a stock-class copy (``_stock_twin``) so that near ties can be re-evaluated with
    highway-env's own code.
    """
    if type(lane) in STOCK_LANE_CLASSES:
        return True
    fast_class = FAST_LANE_CLASSES.get(type(lane))
    if fast_class is None:
        return False
    stock_twin = copy.copy(lane)
    lane.__class__ = fast_class
    lane._prepare()
    lane._stock_twin = stock_twin
    return True
