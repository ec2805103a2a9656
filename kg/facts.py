"""Responsibility Assignment Information from the simulator's ground truth.

The paper asks a VLM to read these facts off a collision image; ROAD has the simulator's state at
the impact frame (the road/collision payload), so every fact here is a pure function of that
payload. Each extractor answers one Information node's ``fact``; ``kg validate`` fails if a fact
that a simulator scene can retrieve has no extractor here, and ``kg coverage`` lists the facts that
only other evidence (police reports, images) could answer.

An extractor returns None for "unknown". Some facts are unknown by construction in highway-env
(turn indicators do not exist there); NOT_MODELLED says why, so a reasoning chain can show it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from kg.conditions import FactRef
from msgs_json.codec import validate as validate_message

ARMS = ("south", "west", "north", "east")  # highway-env arm order 0..3 (counter-clockwise)
# The road on a driver's right, for a driver coming from each arm (right-hand traffic).
ROAD_ON_RIGHT = {"south": "east", "east": "north", "north": "west", "west": "south"}
# intersection-v0 signage: the horizontal (east-west) road has the right of way; its lanes carry
# priority 3 (straight/right) and 2 (left), the north-south lanes 1 and 0.
INTERSECTION_PRIORITY_ARMS = ("west", "east")
PRIORITY_ROAD_MIN_LANE_PRIORITY = 2
MOVING_MPS = 0.3            # below this a party counts as standing still
REVERSING_MPS = -0.1
HARD_BRAKING_MPS2 = -4.0
SPEED_TOLERANCE_MPS = 0.1   # numerical tolerance before a party counts as over the limit

NOT_MODELLED = {
    "indicator_used": "highway-env has no turn indicators (reference 3.1: treat F14 as unknown, never as a breach)",
    "checked_behind": "highway-env vehicles reverse only when their car-following model brakes below zero "
                      "speed; they never look behind, so checking behind is not observable",
}


@dataclass(frozen=True)
class PartyView:
    """One party seen from itself: ``me`` and ``them`` are collision-schema party dicts."""

    payload: dict
    role: str  # ego | other
    me: dict
    them: dict

    @property
    def scenario(self) -> str:
        return self.payload["scenario"]

    @property
    def impact(self) -> dict:
        return self.payload["impact"]

    @property
    def my_bearing_of_them(self) -> float:
        key = "ego_bearing_of_other_deg" if self.role == "ego" else "other_bearing_of_ego_deg"
        return float(self.impact[key])

    @property
    def their_bearing_of_me(self) -> float:
        key = "other_bearing_of_ego_deg" if self.role == "ego" else "ego_bearing_of_other_deg"
        return float(self.impact[key])


PARTY_EXTRACTORS: dict[str, Callable[[PartyView], Any]] = {}
COLLISION_EXTRACTORS: dict[str, Callable[[dict], Any]] = {}


def party_fact(name: str):
    def register(function):
        PARTY_EXTRACTORS[name] = function
        return function
    return register


def collision_fact(name: str):
    def register(function):
        COLLISION_EXTRACTORS[name] = function
        return function
    return register


def _on_ring(party: dict) -> bool:
    return party["region"] == "ring"


# --- F01 party type ---------------------------------------------------------------------------
@party_fact("party_type")
def _party_type(view: PartyView):
    return "obstacle" if view.me["kind"] == "obstacle" else "motor_vehicle"


@party_fact("vehicle_class")
def _vehicle_class(view: PartyView):
    # Every highway-env vehicle in these maps is a 5 m passenger car.
    return None if view.me["kind"] == "obstacle" else "car"


@party_fact("emergency_on_duty")
def _emergency_on_duty(view: PartyView):
    return None if view.me["kind"] == "obstacle" else False


@party_fact("siren_and_lights_on")
def _siren(view: PartyView):
    return None if view.me["kind"] == "obstacle" else False


# --- F02 / F12 direction ----------------------------------------------------------------------
@party_fact("origin_arm")
def _origin(view: PartyView):
    return view.me["origin"]


@party_fact("destination_arm")
def _destination(view: PartyView):
    return view.me["destination"]


@party_fact("other_approached_from_right")
def _from_right(view: PartyView):
    mine, theirs = view.me["origin"], view.them["origin"]
    if mine is None or theirs is None:
        return None
    return ROAD_ON_RIGHT[mine] == theirs


@collision_fact("approach_relation")
def _approach_relation(payload: dict):
    a, b = payload["ego"]["origin"], payload["other"]["origin"]
    if a is None or b is None:
        return None
    offset = (ARMS.index(a) - ARMS.index(b)) % 4
    return {0: "same", 2: "opposite"}.get(offset, "perpendicular")


@collision_fact("same_destination")
def _same_destination(payload: dict):
    a, b = payload["ego"]["destination"], payload["other"]["destination"]
    return None if a is None or b is None else a == b


# --- F03 manoeuvre ----------------------------------------------------------------------------
@party_fact("turn")
def _turn(view: PartyView):
    return None if view.me["turn"] == "unknown" else view.me["turn"]


@party_fact("moving")
def _moving(view: PartyView):
    return abs(float(view.me["speed_mps"])) > MOVING_MPS


@party_fact("reversing")
def _reversing(view: PartyView):
    return float(view.me["speed_mps"]) < REVERSING_MPS


@party_fact("rolling_back")
def _rolling_back(view: PartyView):
    # highway-env has no slopes and no unintended motion: a negative speed is a commanded reverse.
    return False


@party_fact("checked_behind")
def _checked_behind(view: PartyView):
    return None


@party_fact("lane_changing")
def _lane_changing(view: PartyView):
    return bool(view.me["lane_changing"])


@party_fact("lane_change_direction")
def _lane_change_direction(view: PartyView):
    target = view.me["target_lane_index"]
    lane = view.me["lane_index"]
    if not view.me["lane_changing"] or target is None or target[2] == lane[2]:
        return None
    # highway-env numbers lanes from the left of the direction of travel (ring: 0 is the inner lane).
    return "right" if target[2] > lane[2] else "left"


@party_fact("changing_into_other_lane")
def _changing_into_other_lane(view: PartyView):
    target = view.me["target_lane_index"]
    if not view.me["lane_changing"] or target is None:
        return False
    theirs = view.them["lane_index"]
    if list(target) == list(theirs):
        return True
    # The ring is one circular carriageway cut into segments: the lane number names the ring lane.
    return _on_ring(view.me) and _on_ring(view.them) and target[2] == theirs[2]


@party_fact("moved_sideways_into_other")
def _moved_sideways(view: PartyView):
    # impact.striker of a sideswipe is the party whose lateral speed carried it into the other; it
    # still shows a lane change after the changer crossed the lane line (when highway-env has
    # already moved its lane_index to the target lane and lane_changing reads false).
    return view.impact["type"] == "sideswipe" and view.impact["striker"] == view.role


# --- F04 lanes --------------------------------------------------------------------------------
@party_fact("region")
def _region(view: PartyView):
    return view.me["region"]


@party_fact("lane_id")
def _lane_id(view: PartyView):
    start, end, number = view.me["lane_index"]
    return f"{start}->{end}:{number}"


@collision_fact("same_lane")
def _same_lane(payload: dict):
    ego, other = payload["ego"], payload["other"]
    if list(ego["lane_index"]) == list(other["lane_index"]):
        return True
    return _on_ring(ego) and _on_ring(other) and ego["lane_index"][2] == other["lane_index"][2]


# --- F05 order --------------------------------------------------------------------------------
@party_fact("is_rear_party")
def _is_rear(view: PartyView):
    if view.impact["type"] != "rear_end":
        return False
    return abs(view.my_bearing_of_them) < 90 <= abs(view.their_bearing_of_me)


@party_fact("is_front_party")
def _is_front(view: PartyView):
    if view.impact["type"] != "rear_end":
        return False
    return abs(view.their_bearing_of_me) < 90 <= abs(view.my_bearing_of_them)


# --- F06 / F07 speed and gap ----------------------------------------------------------------------
@party_fact("speed_kmh")
def _speed(view: PartyView):
    return round(float(view.me["speed_mps"]) * 3.6, 3)


@party_fact("speed_limit_kmh")
def _limit(view: PartyView):
    limit = view.me["speed_limit_mps"]
    return None if limit is None else round(float(limit) * 3.6, 3)


@party_fact("over_speed_limit")
def _over_limit(view: PartyView):
    limit = view.me["speed_limit_mps"]
    if limit is None:
        return None
    return float(view.me["speed_mps"]) > float(limit) + SPEED_TOLERANCE_MPS


@party_fact("acceleration_mps2")
def _acceleration(view: PartyView):
    return float(view.me["acceleration_mps2"])


@party_fact("braked_hard")
def _braked_hard(view: PartyView):
    return float(view.me["acceleration_mps2"]) <= HARD_BRAKING_MPS2


@party_fact("gap_m")
def _gap(view: PartyView):
    """Bumper-to-bumper distance to the vehicle ahead at the oldest frame both tracks share."""
    if not _is_rear(view):
        return None
    mine, theirs = view.me["track"], view.them["track"]
    frames = min(len(mine), len(theirs))
    if frames == 0:
        return None
    a, b = mine[-frames], theirs[-frames]
    centres = math.hypot(a[0] - b[0], a[1] - b[1])
    return round(max(0.0, centres - (view.me["length_m"] + view.them["length_m"]) / 2), 3)


# --- F08 impact ---------------------------------------------------------------------------------
@collision_fact("impact_type")
def _impact_type(payload: dict):
    return payload["impact"]["type"]


@party_fact("impact_side")
def _impact_side(view: PartyView):
    bearing = view.my_bearing_of_them
    if abs(bearing) <= 45:
        return "front"
    if abs(bearing) >= 135:
        return "rear"
    return "right" if bearing > 0 else "left"


@party_fact("struck_with_front")
def _struck_with_front(view: PartyView):
    return view.impact["striker"] in (view.role, "both")


@collision_fact("closing_speed_mps")
def _closing(payload: dict):
    return float(payload["impact"]["closing_speed_mps"])


@collision_fact("relative_heading_deg")
def _relative_heading(payload: dict):
    return float(payload["impact"]["relative_heading_deg"])


# --- F09-F11 control --------------------------------------------------------------------------------
@party_fact("signal_aspect")
def _signal(view: PartyView):
    return "none"  # neither map has traffic lights


@party_fact("lane_priority")
def _lane_priority(view: PartyView):
    return int(view.me["lane_priority"])


@party_fact("on_priority_road")
def _on_priority_road(view: PartyView):
    if view.scenario != "intersection":
        return None  # a roundabout has no priority road; R51.i2 decides there
    if view.me["region"] in ("approach", "junction"):
        return int(view.me["lane_priority"]) >= PRIORITY_ROAD_MIN_LANE_PRIORITY
    # Exit lanes in intersection-v0 carry the priority of a neighbouring corner, so the road the
    # party came from decides once it has left the junction.
    origin = view.me["origin"]
    return None if origin is None else origin in INTERSECTION_PRIORITY_ARMS


@collision_fact("junction_control")
def _junction_control(payload: dict):
    # intersection-v0 regulates priority by lane (signs/markings); roundabout-v0 regulates nothing.
    return "signs" if payload["scenario"] == "intersection" else "none"


@collision_fact("location_type")
def _location(payload: dict):
    return payload["scenario"]  # 'intersection' | 'roundabout'


@collision_fact("scenario")
def _scenario(payload: dict):
    return payload["scenario"]


@collision_fact("pedestrian_on_crossing")
def _pedestrian(payload: dict):
    return False  # no pedestrians in either map


# --- F13 who was first --------------------------------------------------------------------------------
@party_fact("entered_conflict_zone_first")
def _entered_first(view: PartyView):
    mine, theirs = view.me["entered_conflict_zone_s"], view.them["entered_conflict_zone_s"]
    if mine is None:
        return False
    if theirs is None:
        return True
    if mine == theirs:
        return None
    return mine < theirs


@party_fact("in_conflict_zone")
def _in_zone(view: PartyView):
    return bool(view.me["in_conflict_zone"])


@party_fact("in_roundabout")
def _in_roundabout(view: PartyView):
    return view.scenario == "roundabout" and view.me["region"] in ("ring", "ring_exit")


@party_fact("entering_roundabout")
def _entering(view: PartyView):
    return view.scenario == "roundabout" and view.me["region"] in ("approach", "entry")


@party_fact("leaving_roundabout")
def _leaving(view: PartyView):
    return view.scenario == "roundabout" and view.me["region"] in ("ring_exit", "exit")


# --- F14 ------------------------------------------------------------------------------------------------
@party_fact("indicator_used")
def _indicator(view: PartyView):
    return None


EXTRACTED_FACTS = frozenset(PARTY_EXTRACTORS) | frozenset(COLLISION_EXTRACTORS)
# Computed by kg.inference from the standards it evaluated, not read from the payload.
INFERRED_FACTS = frozenset({"breach_count", "right_of_way_breach_count", "contributory_breach_count",
                            "override_breach_count", "undetermined_count"})


@dataclass
class Facts:
    """Every extracted fact of one collision: per party (ego, other) and for the collision."""

    ego: dict[str, Any]
    other: dict[str, Any]
    collision: dict[str, Any]

    def party(self, role: str) -> dict[str, Any]:
        return self.ego if role == "ego" else self.other

    def lookup(self, self_role: str, extra: dict[str, dict[str, Any]] | None = None) -> Callable[[FactRef], Any]:
        """Fact lookup for conditions with self bound to ``self_role`` ('ego' or 'other')."""
        other_role = "other" if self_role == "ego" else "ego"
        scopes = {"self": self_role, "other": other_role}

        def lookup(ref: FactRef) -> Any:
            if ref.scope == "collision":
                return self.collision.get(ref.name)
            role = scopes[ref.scope]
            if extra is not None and ref.name in extra.get(role, {}):
                return extra[role][ref.name]
            return self.party(role).get(ref.name)

        return lookup

    def to_dict(self) -> dict:
        return {"ego": dict(self.ego), "other": dict(self.other), "collision": dict(self.collision)}


def extract(payload: dict) -> Facts:
    """Facts of a road/collision payload; raises msgs_json.MessageError naming a malformed field."""
    validate_message(payload, "road/collision")
    views = {"ego": PartyView(payload, "ego", payload["ego"], payload["other"]),
             "other": PartyView(payload, "other", payload["other"], payload["ego"])}
    parties = {role: {name: fn(view) for name, fn in sorted(PARTY_EXTRACTORS.items())} for role, view in views.items()}
    collision = {name: fn(payload) for name, fn in sorted(COLLISION_EXTRACTORS.items())}
    return Facts(parties["ego"], parties["other"], collision)
