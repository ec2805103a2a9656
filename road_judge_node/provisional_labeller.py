"""TEMPORARY stand-in for the KG rule-based labeller (issue 3), for developing the dataset code only.

It exists so that the dataset generator, the trainer and their tests can be built before
``kg.judge`` lands. Its verdicts are a rough reading of reference/prc-traffic-rules.md section 3 and
are NOT the project's rules: a dataset labelled by it says so in its manifest
(``labeller.name == "provisional"``), and ``road dataset relabel DIR`` replaces its labels with the
KG's. Nothing shipped (ros_ws/models/) may be trained on these labels. Delete this file once the KG
labeller is the only one in use.
"""

from __future__ import annotations

NAME = "provisional"
VERSION = "provisional-0"
TURN_SPEED_CAP_MPS = 30 / 3.6
"""R46.i2: 30 km/h while turning; a faster turn is a contributory breach."""
SAME_TIME_S = 0.4
"""Entries into the conflict zone closer than this count as simultaneous."""


def _entered(party: dict) -> float:
    value = party.get("entered_conflict_zone_s")
    return float("inf") if value is None else float(value)


def _right_of_way_breach(me: dict, other: dict, scenario: str, impact: dict) -> bool:
    """Did ``me`` breach the other's right of way (R52 / R51 / R44 / L43)?"""
    striker = impact["striker"]
    if impact["type"] == "rear_end":
        return striker == ("ego" if me["kind"] == "ego" else "other")
    if me["lane_changing"] and not other["lane_changing"]:
        return True
    if other["lane_changing"] and not me["lane_changing"]:
        return False
    if scenario == "roundabout":
        me_in_ring = me["region"] in ("ring", "ring_exit")
        other_in_ring = other["region"] in ("ring", "ring_exit")
        if me_in_ring != other_in_ring:
            return not me_in_ring
    else:
        if me["lane_priority"] != other["lane_priority"] and (me["lane_priority"] < 2) != (other["lane_priority"] < 2):
            return me["lane_priority"] < other["lane_priority"]
        if me["turn"] == "left" and other["turn"] in ("straight", "right"):
            return True
        if other["turn"] == "left" and me["turn"] in ("straight", "right"):
            return False
    # Same standing: whoever entered the conflict zone later yields; simultaneous entries both breach.
    gap = _entered(me) - _entered(other)
    return gap > -SAME_TIME_S


def _speed_breach(party: dict) -> bool:
    return party["turn"] in ("left", "right") and party["speed_mps"] > TURN_SPEED_CAP_MPS


class ProvisionalLabeller:
    """``label(collision) -> verdict`` with the fields the KG judge is expected to return."""

    name = NAME
    version = VERSION

    def label(self, collision: dict) -> dict:
        ego, other, impact = collision["ego"], collision["other"], collision["impact"]
        scenario = collision["scenario"]
        ego_row = _right_of_way_breach(ego, other, scenario, impact)
        other_row = _right_of_way_breach(other, ego, scenario, impact)
        if ego_row and other_row:
            grade = "equal"
        elif ego_row:
            grade = "full" if not _speed_breach(other) else "primary"
        elif other_row:
            grade = "none" if not _speed_breach(ego) else "secondary"
        else:
            grade = "equal"
        liability_class = {"full": "primary", "primary": "primary", "equal": "shared",
                           "secondary": "secondary", "none": "secondary"}[grade]
        score = {"full": 10, "primary": 7, "equal": 5, "secondary": 3, "none": 0}[grade]
        return {
            "liability_class": liability_class,
            "liability_ratio": {"primary": 1.0, "shared": 0.5, "secondary": 0.0}[liability_class],
            "score": float(score),
            "grade": grade,
            "standards": [],
            "articles": [],
            "facts": {"ego_right_of_way_breach": ego_row, "other_right_of_way_breach": other_row},
        }
