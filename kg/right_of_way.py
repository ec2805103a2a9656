"""Who goes first where two routes meet, read from the regulations (before anything happens).

The rules in the graph judge a collision after the fact. Judging what a policy *does* needs the
same law read forward: at a conflict point, which of two vehicles must let the other pass. Only the
articles that decide it on ROAD's maps are read here (``shared/reference/prc-traffic-rules.md``):

- R52.i1: at a junction with signs or markings, the non-priority road yields to the priority road
  (intersection-v0's east-west road);
- R52.i3: between vehicles of equal standing, a turning vehicle yields to one going straight;
- R52.i4: an opposite-direction right-turner yields to a left-turner;
- R51.i2: a vehicle about to enter a roundabout yields to vehicles already in it.
"""

from __future__ import annotations

from dataclasses import dataclass

from kg.facts import INTERSECTION_PRIORITY_ARMS
from msgs_json.vocabulary import INTERSECTION_ARMS


@dataclass(frozen=True)
class RightOfWay:
    first: str | None
    """'a' or 'b', the vehicle that may go first; None where these articles do not decide it."""
    rule: str
    """The article that decides it ('' when none does)."""


def _opposite(origin_a: str, origin_b: str) -> bool:
    return (INTERSECTION_ARMS.index(origin_a) - INTERSECTION_ARMS.index(origin_b)) % 4 == 2


def intersection(origin_a: str, turn_a: str, origin_b: str, turn_b: str) -> RightOfWay:
    """Right of way between two vehicles whose routes through intersection-v0 meet."""
    major_a, major_b = origin_a in INTERSECTION_PRIORITY_ARMS, origin_b in INTERSECTION_PRIORITY_ARMS
    if major_a != major_b:
        return RightOfWay("a" if major_a else "b", "R52.i1")
    straight_a, straight_b = turn_a == "straight", turn_b == "straight"
    if straight_a != straight_b:
        return RightOfWay("a" if straight_a else "b", "R52.i3")
    if _opposite(origin_a, origin_b) and {turn_a, turn_b} == {"left", "right"}:
        return RightOfWay("a" if turn_a == "left" else "b", "R52.i4")
    return RightOfWay(None, "")


def roundabout(entering_a: bool, entering_b: bool) -> RightOfWay:
    """Right of way at a roundabout's merge point: whoever is already circulating goes first."""
    if entering_a == entering_b:
        return RightOfWay(None, "")
    return RightOfWay("b" if entering_a else "a", "R51.i2")
