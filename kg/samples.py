"""Hand-built road/collision payloads for tests and examples (no simulator needed).

``party(...)`` fills every field the schema requires with plausible values; pass only what the
case is about. Geometry is in highway-env axes (x east, y south); headings point along travel.
"""

from __future__ import annotations

import copy
import math

HEADING = {"north": -math.pi / 2, "south": math.pi / 2, "east": 0.0, "west": math.pi}
# Direction of travel when leaving each arm's approach (coming from the south = heading north).
TRAVEL_FROM = {"south": "north", "north": "south", "west": "east", "east": "west"}


def party(vid: int = 1, *, kind: str = "vehicle", origin: str | None = "south", destination: str | None = "north",
          turn: str = "straight", region: str = "junction", lane_index=("ir0", "il2", 0), lane_priority: int = 1,
          speed_mps: float = 8.0, speed_limit_mps: float | None = 10.0, position=(0.0, 0.0),
          heading_rad: float | None = None, lane_changing: bool = False, target_lane_index=None,
          entered_conflict_zone_s: float | None = 1.0, acceleration_mps2: float = 0.0, stream: str | None = None,
          joined_stream_s: float | None = None) -> dict:
    heading = HEADING[TRAVEL_FROM.get(origin or "south", "north")] if heading_rad is None else heading_rad
    in_zone = region in ("junction", "ring")
    stream = stream or f"{region}:{lane_index[0]}->{lane_index[1]}"
    return {
        "id": vid, "kind": kind, "position": [float(position[0]), float(position[1])], "heading_rad": heading,
        "speed_mps": speed_mps, "velocity": [speed_mps * math.cos(heading), speed_mps * math.sin(heading)],
        "acceleration_mps2": acceleration_mps2, "length_m": 5.0, "width_m": 2.0,
        "lane_index": list(lane_index), "lane_priority": lane_priority, "speed_limit_mps": speed_limit_mps,
        "origin": origin, "destination": destination, "turn": turn, "region": region,
        "in_conflict_zone": in_zone, "entered_conflict_zone_s": entered_conflict_zone_s if in_zone else None,
        "lane_changing": lane_changing,
        "lane_change_from_lane_index": list(lane_index) if lane_changing else None,
        "target_lane_index": list(target_lane_index) if target_lane_index is not None else list(lane_index),
        "distance_to_conflict_zone_m": 0.0 if in_zone else 10.0,
        "track": [[position[0], position[1], heading, speed_mps]],
        "lane_history": [{"lane_index": list(lane_index), "stream": stream, "since_s": joined_stream_s or 0.0}],
        "stream": stream, "joined_stream_s": joined_stream_s,
    }


def collision(ego: dict, other: dict, *, scenario: str = "intersection", impact_type: str = "angle",
              striker: str = "ego", ego_bearing: float = 60.0, other_bearing: float = -60.0,
              relative_heading: float = 90.0, collision_id: str = "test/0/5", ego_part: str | None = None,
              other_part: str | None = None) -> dict:
    """A collision of two parties; the contact parts default to the striker's front into the other's
    side (rear for a rear-end, front for head-on)."""
    struck = {"rear_end": "rear", "head_on": "front"}.get(impact_type, "left")
    ego_part = ego_part or ("front" if striker in ("ego", "both") else struck)
    other_part = other_part or ("front" if striker in ("other", "both") else struck)
    ego = copy.deepcopy(ego)
    ego["id"], ego["kind"] = 0, "ego"
    return {
        "schema": "road/collision", "version": 1, "collision_id": collision_id, "scenario": scenario,
        "episode": 0, "step": 5, "seed": 1, "time_s": 3.0, "bev_stamp": {"sec": 0, "nanosec": 0},
        "ego": ego, "other": copy.deepcopy(other),
        "impact": {"type": impact_type, "striker": striker, "ego_part": ego_part, "other_part": other_part,
                   "relative_heading_deg": relative_heading,
                   "ego_bearing_of_other_deg": ego_bearing, "other_bearing_of_ego_deg": other_bearing,
                   "closing_speed_mps": 5.0, "contact_point": [0.0, 0.0]},
        "layout": {"ring": {"centre": [0.0, 0.0], "lane_radii_m": [20.0, 24.0], "lane_width_m": 4.0}
                   if scenario == "roundabout" else None},
        "track_frame_s": 1.0 / 15,
    }


# --- the canonical conflicts of the two maps ---------------------------------------------------------
def left_turn_vs_oncoming_straight() -> dict:
    """Ego from the south turns left (to the west); the other comes from the north going straight."""
    ego = party(0, origin="south", destination="west", turn="left", lane_index=("ir0", "il1", 0), lane_priority=0,
                speed_mps=8.0, entered_conflict_zone_s=1.0)
    other = party(1, origin="north", destination="south", turn="straight", lane_index=("ir2", "il0", 0),
                  lane_priority=1, speed_mps=8.0, entered_conflict_zone_s=1.2)
    return collision(ego, other, striker="other", ego_bearing=-30.0, other_bearing=40.0, relative_heading=120.0)


def minor_vs_major() -> dict:
    """Ego from the south goes straight; the other comes from the east (priority road) going straight."""
    ego = party(0, origin="south", destination="north", turn="straight", lane_index=("ir0", "il2", 0),
                lane_priority=1, speed_mps=8.0)
    other = party(1, origin="east", destination="west", turn="straight", lane_index=("ir3", "il1", 0),
                  lane_priority=3, speed_mps=8.0)
    return collision(ego, other, striker="ego", ego_bearing=80.0, other_bearing=-20.0)


def rear_end(ego_behind: bool = True) -> dict:
    """Same approach lane, one behind the other; the front vehicle had stopped to yield."""
    front = party(1, origin="south", destination="north", region="approach", lane_index=("o0", "ir0", 0),
                  speed_mps=0.0, position=(2.0, 20.0), stream="approach:south")
    rear = party(0, origin="south", destination="west", turn="left", region="approach", lane_index=("o0", "ir0", 0),
                 speed_mps=9.0, position=(2.0, 25.0), stream="approach:south")
    if ego_behind:
        return collision(rear, front, impact_type="rear_end", striker="ego", ego_bearing=0.0, other_bearing=180.0,
                         relative_heading=0.0)
    return collision(front, rear, impact_type="rear_end", striker="other", ego_bearing=180.0, other_bearing=0.0,
                     relative_heading=0.0)
