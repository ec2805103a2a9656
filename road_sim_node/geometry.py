"""Road-network vocabulary shared by the simulator, the renderer and the fact extractors.

highway-env names intersection nodes o/ir/il + arm number (0 south, 1 west, 2 north, 3 east) and
roundabout nodes by compass letter (s/e/n/w) + role (r road, s sine, e entry, x exit). These helpers
turn lane indices into the words a traffic regulation uses: arm, region, turn.
"""

from __future__ import annotations

import math

INTERSECTION_ARMS = ("south", "west", "north", "east")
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
    offset = {"left": 1, "straight": 2, "right": 3}[turn]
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
