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
from msgs_json.vocabulary import INTERSECTION_ARMS

# The road on a driver's right, for a driver coming from each arm (right-hand traffic).
ROAD_ON_RIGHT = {"south": "east", "east": "north", "north": "west", "west": "south"}
# intersection-v0 signage: the horizontal (east-west) road has the right of way; its lanes carry
# priority 3 (straight/right) and 2 (left), the north-south lanes 1 and 0.
INTERSECTION_PRIORITY_ARMS = ("west", "east")
PRIORITY_ROAD_MIN_LANE_PRIORITY = 2
MOVING_MPS = 0.3            # below this a party counts as standing still
REVERSING_MPS = -0.1
REVERSING_WINDOW_S = 1.0
REVERSING_MIN_M = 0.2
"""Reversing (RTSL-IR Art. 50) is sustained backward motion: backwards at the impact and at least
this far back along its own heading over the last REVERSING_WINDOW_S. highway-env does not clamp a
braking car's speed at zero, so a car that has just braked to a stop reads a small negative speed
in the impact frame after moving forward all along: that car stopped, it did not reverse."""
JOIN_S = 1.0
"""A vehicle that came into a stream (off a roundabout entry onto the ring, or into a road already
carrying traffic) less than this long before the impact had not yet joined it: the driver already
in the stream had less than a driver's perception-reaction time (about 1 s) to answer the entry,
so the entrant cut in rather than gave way (RTSL-IR Art. 51 item 2, Art. 52)."""
CROSSING_WINDOW_S = 1.0
CROSSING_MIN_M = 1.0
"""A vehicle crosses the ring's lanes (RTSL-IR Art. 44 para. 2) when its distance from the ring's
centre changed by at least this much over the last CROSSING_WINDOW_S, from the lane it was in
towards another: circulating in a lane drifts a few decimetres; highway-env steers a car that
leaves from the inner lane across the outer one without setting a lane-change flag."""
STANDING_S = 1.0
"""A party stands when it has not moved faster than MOVING_MPS for at least this long."""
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

    @property
    def theirs(self) -> "PartyView":
        """The same collision seen from the other party."""
        return PartyView(self.payload, "other" if self.role == "ego" else "ego", self.them, self.me)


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
    offset = (INTERSECTION_ARMS.index(a) - INTERSECTION_ARMS.index(b)) % 4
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


def _frames(view: PartyView, seconds: float) -> int:
    """Track frames in ``seconds``."""
    return int(round(seconds / float(view.payload["track_frame_s"])))


def _state_ago(view: PartyView, party: dict, seconds: float) -> list:
    """The party's track state ``seconds`` before the impact (its oldest one if the track is shorter)."""
    track = party["track"]
    return track[max(0, len(track) - 1 - _frames(view, seconds))]


def _recent(view: PartyView, party: dict, seconds: float) -> list:
    """The party's track states of the last ``seconds`` (both ends included; fewer if it is shorter)."""
    return party["track"][-(_frames(view, seconds) + 1):]


def backward_m(view: PartyView, party: dict, seconds: float) -> float:
    """How far the party moved backwards along its current heading over the last ``seconds``."""
    then, now = _state_ago(view, party, seconds), party["track"][-1]
    heading = float(party["heading_rad"])
    return -((now[0] - then[0]) * math.cos(heading) + (now[1] - then[1]) * math.sin(heading))


@party_fact("reversing")
def _reversing(view: PartyView):
    return (float(view.me["speed_mps"]) < REVERSING_MPS
            and backward_m(view, view.me, REVERSING_WINDOW_S) >= REVERSING_MIN_M)


def forward_m(view: PartyView, party: dict, seconds: float) -> float:
    return -backward_m(view, party, seconds)


@party_fact("reversed_into_other")
def _reversed_into_other(view: PartyView):
    """RTSL-IR Art. 50: this party reversed into the other: it was reversing, its rear made the
    contact, and over the last REVERSING_WINDOW_S it moved back more than the other moved forward
    into it (had it stood still, the other would not have reached it); a follower that runs into a
    leader creeping back a few decimetres caused that collision itself."""
    if not _reversing(view) or view.impact[_part_key(view.role)] != "rear":
        return False
    return backward_m(view, view.me, REVERSING_WINDOW_S) > max(0.0, forward_m(view, view.them, REVERSING_WINDOW_S))


@party_fact("standing")
def _standing(view: PartyView):
    recent = _recent(view, view.me, STANDING_S)
    return len(recent) == _frames(view, STANDING_S) + 1 and all(abs(state[3]) <= MOVING_MPS for state in recent)


@party_fact("rolling_back")
def _rolling_back(view: PartyView):
    # highway-env has no slopes and no unintended motion: a negative speed is a commanded reverse.
    return False


@party_fact("checked_behind")
def _checked_behind(view: PartyView):
    return None


# --- the ring's lanes by position -------------------------------------------------------------
def _ring(view: PartyView) -> dict | None:
    return view.payload["layout"]["ring"]


def _radius(ring: dict, x: float, y: float) -> float:
    return math.hypot(x - ring["centre"][0], y - ring["centre"][1])


def ring_lane_at(ring: dict, radius: float) -> int:
    """Ring lane (0 inner ...) whose width contains ``radius``; len(lanes) outside the outer lane
    (an entry's or exit's mouth), -1 inside the inner lane."""
    radii, half = ring["lane_radii_m"], ring["lane_width_m"] / 2
    for lane, centre in enumerate(radii):
        if abs(radius - centre) <= half:
            return lane
    return len(radii) if radius > radii[-1] else -1


def occupied_ring_lane(ring: dict, party: dict) -> int | None:
    """The ring lane a party's body occupies: the lane its centre is in, or the outer lane while its
    centre is within half its width beyond the outer lane's edge (leaving by an exit, its body still
    takes the outer lane); None outside the ring's lanes."""
    radius = _radius(ring, *party["position"])
    lane = ring_lane_at(ring, radius)
    if 0 <= lane < len(ring["lane_radii_m"]):
        return lane
    outer_edge = ring["lane_radii_m"][-1] + ring["lane_width_m"] / 2
    if lane == len(ring["lane_radii_m"]) and radius <= outer_edge + float(party["width_m"]) / 2:
        return len(ring["lane_radii_m"]) - 1
    return None


def ring_crossing(view: PartyView, party: dict) -> tuple[int, float] | None:
    """(ring lane it was in, radial move [m]) when the party crossed the ring's lanes over the last
    CROSSING_WINDOW_S (see CROSSING_MIN_M); None otherwise, also for a vehicle that was not yet on
    the ring's lanes then (entering is RTSL-IR Art. 51 item 2's business, not a lane change)."""
    ring = _ring(view)
    if ring is None:
        return None
    then, now = _state_ago(view, party, CROSSING_WINDOW_S), party["track"][-1]
    was = ring_lane_at(ring, _radius(ring, then[0], then[1]))
    if not 0 <= was < len(ring["lane_radii_m"]):
        return None
    moved = _radius(ring, now[0], now[1]) - _radius(ring, then[0], then[1])
    return (was, moved) if abs(moved) >= CROSSING_MIN_M else None


@party_fact("crossing_ring_lanes")
def _crossing_ring_lanes(view: PartyView):
    return None if _ring(view) is None else ring_crossing(view, view.me) is not None


@party_fact("lane_changing")
def _lane_changing(view: PartyView):
    return bool(view.me["lane_changing"]) or ring_crossing(view, view.me) is not None


@party_fact("lane_change_direction")
def _lane_change_direction(view: PartyView):
    crossing = ring_crossing(view, view.me)
    if crossing is not None:
        # Counter-clockwise ring in right-hand traffic: the outside of the ring is the driver's right.
        return "right" if crossing[1] > 0 else "left"
    target = view.me["target_lane_index"]
    lane = view.me["lane_index"]
    if not view.me["lane_changing"] or target is None or target[2] == lane[2]:
        return None
    # highway-env numbers lanes from the left of the direction of travel (ring: 0 is the inner lane).
    return "right" if target[2] > lane[2] else "left"


@party_fact("changing_into_other_lane")
def _changing_into_other_lane(view: PartyView):
    crossing = ring_crossing(view, view.me)
    if crossing is not None:
        ring = _ring(view)
        was, moved = crossing
        theirs = occupied_ring_lane(ring, view.them)
        # Towards the ring lane the other party occupies.
        return theirs is not None and theirs != was and (theirs > was) == (moved > 0)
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
def _ahead_of(view: PartyView) -> bool:
    """The other party was ahead of this one: in front of it, and this one behind the other."""
    return abs(view.my_bearing_of_them) < 90 <= abs(view.their_bearing_of_me)


def _ring_run_start(party: dict) -> float | None:
    """When the party came onto the ring from an entry (its latest unbroken run of ring lanes
    follows an entry lane); None if it did not come from an entry within its lane history."""
    history = party["lane_history"]
    start = None
    for entry in reversed(history):
        if entry["stream"].startswith("ring:"):
            start = entry["since_s"]
            continue
        return start if entry["stream"].startswith("in:") else None
    return None


def _outer_ring_stream(payload: dict) -> str | None:
    ring = payload["layout"]["ring"]
    return None if ring is None else f"ring:{len(ring['lane_radii_m']) - 1}"


def _continues(payload: dict, earlier: str, later: str) -> bool:
    """Whether a vehicle going from stream ``earlier`` to ``later`` stayed in one stream: the same
    one, or leaving a roundabout from its outer lane onto an exit (it crosses no lane; leaving
    from an inner lane crosses the outer one, and coming off an entry merges into the ring)."""
    return earlier == later or (later.startswith("out:") and earlier == _outer_ring_stream(payload))


def _joined_s(payload: dict, party: dict) -> float:
    """When the party joined the stream it is in (-inf: in it since it was first seen)."""
    history = party["lane_history"]
    if party["joined_stream_s"] is None and all(entry["stream"] == party["stream"] for entry in history):
        return -math.inf
    joined, stream = float(payload["time_s"]), party["stream"]
    for entry in reversed(history):
        if not _continues(payload, entry["stream"], stream):
            break
        joined, stream = float(entry["since_s"]), entry["stream"]
    return joined


def _shares_stream(payload: dict, a: dict, b: dict) -> bool:
    if a["stream"] == b["stream"]:
        return True
    # One still in the ring's outer lane, the other just left it by an exit from that lane.
    for front, rear in ((a, b), (b, a)):
        came_from = [entry["stream"] for entry in front["lane_history"][:-1]]
        if front["stream"].startswith("out:") and came_from and came_from[-1] == rear["stream"] \
                and _continues(payload, rear["stream"], front["stream"]):
            return True
    return False


@collision_fact("same_stream")
def _same_stream(payload: dict):
    """Both parties travelled in one stream, in file, before the impact (F04/F05): the one behind
    had the one ahead in front of it, so a collision between them is one of following.

    Intersection: from the same arm (its single-lane approach). Otherwise in the same stream now
    (the same road, ring lane or exit; leaving from the ring's outer lane continues its stream),
    with the one ahead having been in it at least JOIN_S before the impact. One that came in less
    than JOIN_S before, ahead of or beside the other, merged into its path: that collision is decided
    by the right of way, not by following distance.
    """
    ego, other = payload["ego"], payload["other"]
    if payload["scenario"] == "intersection" and ego["origin"] is not None and ego["origin"] == other["origin"]:
        return True
    if not _shares_stream(payload, ego, other):
        return False
    time_s = float(payload["time_s"])
    ego_view = PartyView(payload, "ego", ego, other)
    if _ahead_of(ego_view):
        ahead = [other]
    elif _ahead_of(ego_view.theirs):
        ahead = [ego]
    else:  # side by side: both must have been in the stream
        ahead = [ego, other]
    return all(time_s - _joined_s(payload, party) >= JOIN_S for party in ahead)


@party_fact("is_rear_party")
def _is_rear(view: PartyView):
    """F05/F08: this party ran into the vehicle ahead of it in their stream (a rear-end, also when
    the vehicle ahead had begun to turn): the other was ahead of it, this one behind the other, and
    the parts that touched were not this one's rear nor the other's front (a follower passing a
    turning leader strikes its rear corner with its own front corner, which can lie on its side)."""
    return (view.impact[_part_key(view.role)] != "rear" and view.impact[_part_key(view.theirs.role)] != "front"
            and _ahead_of(view) and _same_stream(view.payload) is True)


@party_fact("is_front_party")
def _is_front(view: PartyView):
    return _is_rear(view.theirs)


def _part_key(role: str) -> str:
    return f"{role}_part"


@party_fact("ran_into_standing_vehicle")
def _ran_into_standing(view: PartyView):
    """This party, moving, ran its front into a vehicle standing still in its path: a vehicle ahead
    (waiting, or the wreck of an earlier collision), whatever way the standing one faces. At the
    intersection only outside the junction box, where the right of way decides instead; at the
    roundabout not into a vehicle standing at an entry's mouth (it is still entering)."""
    if view.impact[_part_key(view.role)] != "front" or not _moving(view):
        return False
    if not _standing(view.theirs):
        return False
    if view.scenario == "intersection":
        return view.me["region"] in ("approach", "exit") and view.them["region"] in ("approach", "exit")
    # Roundabout: anywhere on the ring or the ways in and out, except a vehicle standing at an entry's
    # mouth, which has not entered: the circulating traffic there still has the right of way.
    return not _entering(view.theirs)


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
    # The part of this party's body at the contact point (impact.<role>_part, AHP 碰撞部位).
    return view.impact[_part_key(view.role)]


@party_fact("struck_with_front")
def _struck_with_front(view: PartyView):
    return view.impact[_part_key(view.role)] == "front"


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
    # Priority belongs to the road a vehicle travels on by its route (it came from the east-west
    # road), not to the lane nearest its centre: a left-turner swinging wide, or a wreck pushed
    # onto another arm, keeps the standing its route gives it. (lane_priority, the nearest lane's
    # number, also differs on exit lanes, which highway-env builds in a neighbouring corner's loop.)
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
    """Already in the roundabout: circulating on the ring or leaving it, and not still entering."""
    return view.scenario == "roundabout" and view.me["region"] in ("ring", "ring_exit") and not _entering(view)


@party_fact("entering_roundabout")
def _entering(view: PartyView):
    """Entering the roundabout (RTSL-IR Art. 51 item 2): on the way in, or come off an entry onto
    the ring without having joined the circulating stream yet, i.e. less than JOIN_S on the ring,
    or still coming in with its centre outside the ring's lanes within the last JOIN_S (an entry's
    mouth): the nearest lane turning to a ring lane does not end the duty to give way."""
    if view.scenario != "roundabout":
        return False
    if view.me["region"] in ("approach", "entry"):
        return True
    if view.me["region"] != "ring":
        return False
    came_on = _ring_run_start(view.me)
    if came_on is None:
        return False
    if float(view.payload["time_s"]) - came_on < JOIN_S:
        return True
    ring = _ring(view)
    recent = _recent(view, view.me, JOIN_S)
    outer = len(ring["lane_radii_m"])
    coming_in = _radius(ring, *recent[-1][:2]) < _radius(ring, *recent[0][:2])  # not on its way out
    return coming_in and any(ring_lane_at(ring, _radius(ring, x, y)) >= outer for x, y, _, _ in recent)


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
