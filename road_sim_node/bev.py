"""Bird's-eye view of the simulator state, drawn with OpenCV from the vehicle states.

pygame under ``SDL_VIDEODRIVER=dummy`` draws black frames and doubles highway-env's step cost, so
ROAD renders its own view: north-up, centred on the ego, road and markings from the lane geometry
(pre-drawn once per map), vehicles as oriented boxes with a darker front, lit white reversing lamps
across the rear of a vehicle that is reversing (sustained backward motion), and each vehicle's recent path as a fading
trail (the motion cue a single frame lacks). The same state always gives the same pixels.
"""

from __future__ import annotations

import functools
import math

import cv2
import numpy as np
from highway_env.road.lane import LineType

from road_sim_node import geometry

BACKGROUND = (46, 64, 46)
ROAD = (96, 96, 96)
MARKING = (235, 235, 235)
EGO = (0, 220, 0)
OTHER = (70, 110, 235)
REVERSING_LAMP = (255, 255, 255)
REVERSING_MPS = -0.1
REVERSING_WINDOW_S = 1.0
REVERSING_MIN_M = 0.2
"""A vehicle shows its reversing lamps when it reverses as the rules' ``reversing`` fact reads it
(kg.facts, same constants): backwards at this instant and at least REVERSING_MIN_M back along its
heading over the last REVERSING_WINDOW_S, so a car that has just braked to a stop, whose simulated
speed dips below zero, shows none. A reversing vehicle otherwise differs from a slow forward one by
about one pixel of trail."""
GIVE_WAY_LANE_PRIORITY = 1
"""Minor-road approaches (north-south, priority 1) get a give-way line at the junction entry."""


def _lane_list(network) -> tuple:
    return tuple(lane for tos in network.graph.values() for lanes in tos.values() for lane in lanes)


def _lane_edge(lane, lateral_sign: float, step_m: float = 0.5) -> np.ndarray:
    count = max(2, int(math.ceil(lane.length / step_m)) + 1)
    points = []
    for s in np.linspace(0.0, lane.length, count):
        points.append(lane.position(s, lateral_sign * lane.width_at(s) / 2))
    return np.array(points)


class RoadCanvas:
    """The static map drawn once at ``pixels_per_m``, with a margin so any crop stays inside."""

    def __init__(self, network, pixels_per_m: float, margin_m: float):
        lanes = _lane_list(network)
        edges = [(_lane_edge(lane, -1.0), _lane_edge(lane, 1.0)) for lane in lanes]
        all_points = np.concatenate([np.concatenate(pair) for pair in edges])
        self.pixels_per_m = pixels_per_m
        self.origin = all_points.min(axis=0) - margin_m
        extent = all_points.max(axis=0) + margin_m - self.origin
        width, height = (np.ceil(extent * pixels_per_m)).astype(int)
        image = np.empty((height, width, 3), np.uint8)
        image[:] = BACKGROUND
        for left, right in edges:
            polygon = self.to_pixels(np.concatenate([left, right[::-1]]))
            cv2.fillPoly(image, [polygon], ROAD)
        for lane, (left, right) in zip(lanes, edges):
            for side, edge in ((0, left), (1, right)):
                self._draw_marking(image, edge, lane.line_types[side])
            if getattr(lane, "priority", 0) == GIVE_WAY_LANE_PRIORITY and lane.length > 20:
                self._draw_give_way(image, lane)
        self.image = image

    def to_pixels(self, points) -> np.ndarray:
        return np.round((np.asarray(points) - self.origin) * self.pixels_per_m).astype(np.int32)

    def _draw_marking(self, image, edge, line_type) -> None:
        pixels = self.to_pixels(edge)
        if line_type == LineType.CONTINUOUS or line_type == LineType.CONTINUOUS_LINE:
            cv2.polylines(image, [pixels], False, MARKING, 1)
        elif line_type == LineType.STRIPED:
            # 3 m dashes every 6 m; edge points are 0.5 m apart.
            for start in range(0, len(pixels) - 1, 12):
                cv2.polylines(image, [pixels[start:start + 7]], False, MARKING, 1)

    def _draw_give_way(self, image, lane) -> None:
        for k in range(-2, 3):
            a = lane.position(lane.length - 0.5, k * lane.width_at(0) / 5 - 0.3)
            b = lane.position(lane.length - 0.5, k * lane.width_at(0) / 5 + 0.3)
            cv2.line(image, tuple(int(v) for v in self.to_pixels(a)), tuple(int(v) for v in self.to_pixels(b)), MARKING, 2)


_CANVASES: dict = {}


def road_canvas(scenario: str, network, pixels_per_m: float, margin_m: float) -> RoadCanvas:
    """The map of ``scenario`` drawn once per scale; every reset builds the same network anew."""
    key = (scenario, pixels_per_m, margin_m)
    if key not in _CANVASES:
        _CANVASES[key] = RoadCanvas(network, pixels_per_m, margin_m)
    return _CANVASES[key]


class BevRenderer:
    """Draws ego-centred frames of ``size`` x ``size`` pixels covering ``view_m`` metres."""

    def __init__(self, canvas: RoadCanvas, size: int, view_m: float, trail_frames: int, frames_per_s: float):
        self.canvas = canvas
        self.reversing_frames = int(round(REVERSING_WINDOW_S * frames_per_s))
        self.size = size
        self.view_m = view_m
        self.trail_frames = trail_frames
        if abs(canvas.pixels_per_m - size / view_m) > 1e-9:
            raise ValueError("canvas scale does not match size/view_m")

    def render(self, centre, vehicles) -> np.ndarray:
        """``vehicles``: iterable of (track, length, width, is_ego); track = [(x, y, heading, speed), ...]."""
        size = self.size
        top_left = self.canvas.to_pixels(np.asarray(centre)) - size // 2
        x0, y0 = int(top_left[0]), int(top_left[1])
        src = self.canvas.image
        xs, ys = max(0, x0), max(0, y0)
        xe, ye = min(src.shape[1], x0 + size), min(src.shape[0], y0 + size)
        if (xe - xs, ye - ys) == (size, size):  # the usual case: the view lies inside the map
            frame = src[ys:ye, xs:xe].copy()
        else:
            frame = np.empty((size, size, 3), np.uint8)
            frame[:] = BACKGROUND
            if xe > xs and ye > ys:
                frame[ys - y0:ye - y0, xs - x0:xe - x0] = src[ys:ye, xs:xe]
        offset = np.array([x0, y0])
        ppm = self.canvas.pixels_per_m
        to_frame = lambda points: np.round((np.asarray(points) - self.canvas.origin) * ppm).astype(np.int32) - offset
        drawn = sorted(vehicles, key=lambda v: v[3])  # ego last, on top
        for track, _, _, is_ego in drawn:
            self._draw_trail(frame, to_frame, track, EGO if is_ego else OTHER)
        for track, length, width, is_ego in drawn:
            x, y, heading, _ = track[-1]
            colour = EGO if is_ego else OTHER
            corners = to_frame(geometry.box_corners(x, y, heading, length, width))
            cv2.fillPoly(frame, [corners], colour)
            front = to_frame(geometry.box_corners(x + 0.375 * length * math.cos(heading), y + 0.375 * length * math.sin(heading), heading, length / 4, width))
            cv2.fillPoly(frame, [front], tuple(int(c * 0.45) for c in colour))
            if self._reversing(track):
                rear_x, rear_y = x - 0.4 * length * math.cos(heading), y - 0.4 * length * math.sin(heading)
                cv2.fillPoly(frame, [to_frame(geometry.box_corners(rear_x, rear_y, heading, length / 5, width))], REVERSING_LAMP)
        return frame

    def _reversing(self, track) -> bool:
        x, y, heading, speed = track[-1]
        if speed >= REVERSING_MPS:
            return False
        then = track[max(0, len(track) - 1 - self.reversing_frames)]
        return -((x - then[0]) * math.cos(heading) + (y - then[1]) * math.sin(heading)) >= REVERSING_MIN_M

    def _draw_trail(self, frame, to_frame, track, colour) -> None:
        points = list(track)[-self.trail_frames - 1:]
        if len(points) < 2:
            return
        pixels = to_frame([(p[0], p[1]) for p in points]).tolist()
        count = len(pixels) - 1
        for k, shade in enumerate(_trail_shades(colour, count)):
            cv2.line(frame, pixels[k], pixels[k + 1], shade, 2)


@functools.lru_cache(maxsize=64)
def _trail_shades(colour: tuple, count: int) -> tuple:
    """Segment colours from old to new: older segments fade into the road."""
    shades = []
    for k in range(count):
        weight = 0.25 + 0.5 * (k + 1) / count
        shades.append(tuple(int(ROAD[i] * (1 - weight) + colour[i] * weight) for i in range(3)))
    return tuple(shades)
