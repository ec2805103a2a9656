"""Road-network vocabulary shared by the simulator, the renderer and the fact extractors.

highway-env names intersection nodes o/ir/il + arm number (0 south, 1 west, 2 north, 3 east) and
roundabout nodes by compass letter (s/e/n/w) + role (r road, s sine, e entry, x exit). These helpers
turn lane indices into the words a traffic regulation uses: arm, region, turn.
"""

from __future__ import annotations

import math

import numpy as np

from msgs_json.vocabulary import INTERSECTION_ARMS

COMPASS = {"s": "south", "e": "east", "n": "north", "w": "west"}
# Counter-clockwise ring order in right-hand traffic, starting at the south entry.
RING_NODES = ("se", "ex", "ee", "nx", "ne", "wx", "we", "sx")
RING_ARMS_CCW = ("south", "east", "north", "west")
TURN_BY_ARM_OFFSET = {1: "left", 2: "straight", 3: "right", 0: "u_turn"}
ROUNDABOUT_TURN_BY_EXIT_OFFSET = {1: "right", 2: "straight", 3: "left", 0: "u_turn"}


def intersection_arm(node: str) -> str | None:
    """Arm of an intersection node ('o2', 'ir2', 'il2' -> 'north')."""
    if node and node[-1].isdigit() and node.rstrip("0123456789") in ("o", "ir", "il"):
        return INTERSECTION_ARMS[int(node[-1]) % 4]
    return None


def roundabout_arm(node: str) -> str | None:
    """Arm of a roundabout node ('ser', 'nxs', 'ee' -> compass word)."""
    return COMPASS.get(node[:1]) if node else None


def intersection_region(lane_index: tuple) -> str:
    start, end = lane_index[0], lane_index[1]
    if start.startswith("o") and end.startswith("ir"):
        return "approach"
    if start.startswith("ir") and end.startswith("il"):
        return "junction"
    if start.startswith("il") and end.startswith("o"):
        return "exit"
    return "other"


def roundabout_region(lane_index: tuple) -> str:
    start, end = lane_index[0], lane_index[1]
    if start in RING_NODES and end in RING_NODES:
        return "ring"
    if end in RING_NODES:
        return "entry"
    if start in RING_NODES:
        return "ring_exit"
    if start.endswith("r") and end.endswith("s") and start[1] == "e":
        return "approach"
    if start.endswith("s") and end.endswith("r") and start[1] == "x":
        return "exit"
    return "other"


def region(scenario: str, lane_index: tuple) -> str:
    return intersection_region(lane_index) if scenario == "intersection" else roundabout_region(lane_index)


def arm(scenario: str, node: str) -> str | None:
    return intersection_arm(node) if scenario == "intersection" else roundabout_arm(node)


def turn_between(scenario: str, origin: str | None, destination: str | None) -> str:
    """Turn intention from the origin arm to the destination arm, in right-hand traffic."""
    if origin is None or destination is None:
        return "unknown"
    if scenario == "intersection":
        offset = (INTERSECTION_ARMS.index(destination) - INTERSECTION_ARMS.index(origin)) % 4
        return TURN_BY_ARM_OFFSET[offset]
    offset = (RING_ARMS_CCW.index(destination) - RING_ARMS_CCW.index(origin)) % 4
    return ROUNDABOUT_TURN_BY_EXIT_OFFSET[offset]


def intersection_destination_node(origin: str, turn: str) -> str:
    """highway-env destination node for a start arm and a turn ('south', 'left' -> 'o1')."""
    offset = {name: offset for offset, name in TURN_BY_ARM_OFFSET.items()}[turn]
    return f"o{(INTERSECTION_ARMS.index(origin) + offset) % 4}"


def wrap_degrees(angle: float) -> float:
    """Angle in (-180, 180]."""
    angle = math.fmod(angle + 180.0, 360.0)
    if angle <= 0:
        angle += 360.0
    return angle - 180.0


def bearing_deg(from_position, from_heading: float, to_position) -> float:
    """Direction of ``to_position`` seen from a body at ``from_position`` facing ``from_heading``.

    0 ahead, +90 right, -90 left. highway-env's y axis points south, so a positive angle from the
    heading is a clockwise turn on the map, i.e. to the driver's right.
    """
    dx, dy = to_position[0] - from_position[0], to_position[1] - from_position[1]
    return wrap_degrees(math.degrees(math.atan2(dy, dx) - from_heading))


def stream(scenario: str, lane_index: tuple) -> str:
    """The traffic stream a lane belongs to: the road along which vehicles drive in file.

    Vehicles in one stream have an order (who is ahead); two streams meet at a merge or a crossing,
    where the right of way decides. Intersection: each arm's approach, each connector through the
    junction and each exit road; roundabout: each arm's way in (approach and entry), each ring lane
    (the ring's segments are one carriageway) and each arm's way out.
    """
    start, end = lane_index[0], lane_index[1]
    kind = region(scenario, lane_index)
    if scenario == "intersection":
        if kind == "approach":
            return f"approach:{intersection_arm(start)}"
        if kind == "junction":
            return f"junction:{intersection_arm(start)}->{intersection_arm(end)}"
        if kind == "exit":
            return f"exit:{intersection_arm(end)}"
        return f"other:{start}->{end}"
    if kind in ("approach", "entry"):
        return f"in:{roundabout_arm(start)}"
    if kind == "ring":
        return f"ring:{int(lane_index[2])}"
    if kind in ("ring_exit", "exit"):
        return f"out:{roundabout_arm(start)}"
    return f"other:{start}->{end}"


def box_corners(x: float, y: float, heading: float, length: float, width: float) -> np.ndarray:
    """Corners of a vehicle's body (front-left, front-right, rear-right, rear-left in its frame)."""
    c, s = math.cos(heading), math.sin(heading)
    half_l, half_w = length / 2, width / 2
    local = np.array([[half_l, half_w], [half_l, -half_w], [-half_l, -half_w], [-half_l, half_w]])
    return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def convex_overlap(subject: np.ndarray, clip: np.ndarray) -> np.ndarray:
    """The overlap of two convex polygons (Sutherland-Hodgman); empty (0 x 2) when they do not meet."""
    def side(a, b, p):
        return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])

    orientation = 1.0 if _signed_area(clip) >= 0 else -1.0
    output = [np.asarray(p, float) for p in subject]
    for k in range(len(clip)):
        a, b = clip[k], clip[(k + 1) % len(clip)]
        points, output = output, []
        for j, p in enumerate(points):
            q = points[(j + 1) % len(points)]
            p_in, q_in = orientation * side(a, b, p) >= 0, orientation * side(a, b, q) >= 0
            if p_in:
                output.append(p)
            if p_in != q_in:
                sp, sq = side(a, b, p), side(a, b, q)
                output.append(p + (q - p) * (sp / (sp - sq)))
        if not output:
            return np.zeros((0, 2))
    return np.array(output)


def _signed_area(polygon: np.ndarray) -> float:
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def polygon_centroid(polygon: np.ndarray) -> np.ndarray:
    area = _signed_area(polygon)
    if abs(area) < 1e-9:
        return polygon.mean(axis=0)
    x, y = polygon[:, 0], polygon[:, 1]
    cross = x * np.roll(y, -1) - np.roll(x, -1) * y
    return np.array([np.dot(x + np.roll(x, -1), cross), np.dot(y + np.roll(y, -1), cross)]) / (6.0 * area)


def body_part(position, heading: float, length: float, width: float, point) -> str:
    """Which part of a vehicle's body a point on it lies at: front, rear, left or right.

    The body is split along its diagonals, so a point counts as front or rear when it is nearer, in
    proportion to the body's half-length and half-width, to that end than to a side: the struck
    corner of a rear bumper is 'rear', the middle of a door is a side. Left and right are the
    driver's (highway-env's y axis points south, so a positive lateral offset is to the right).
    """
    dx, dy = point[0] - position[0], point[1] - position[1]
    along = dx * math.cos(heading) + dy * math.sin(heading)
    across = -dx * math.sin(heading) + dy * math.cos(heading)
    if abs(along) / (length / 2) >= abs(across) / (width / 2):
        return "front" if along > 0 else "rear"
    return "right" if across > 0 else "left"
