"""Which version of the bird's-eye picture the simulator draws, and which turns of it keep its labels
(no imports: the judge reads it cheaply).

A judge model learns one picture. Datasets and model checkpoints record the style their frames were
drawn in, and the judge refuses a model trained on another style rather than misread new frames.
"""

BEV_STYLE = 3
"""1: vehicles as boxes with darker fronts, and motion trails; the frame of a collision step drawn at
the end of the step. 2: + white reversing lamps on a vehicle moving backwards, and the frame of a
collision step drawn at the impact instant (the states the rules judge). 3: the lamps only on a
vehicle that reverses (sustained backward motion, as the rules read it), not on one whose simulated
speed dips below zero as it brakes to a stop."""

LEGACY_BEV_STYLE = 1
"""The style of datasets and models made before the style was recorded."""


def recorded_style(record: dict) -> int:
    """The style a dataset config or a model's input spec records (LEGACY_BEV_STYLE when it has none)."""
    return record.get("bev_style", LEGACY_BEV_STYLE)


LABEL_PRESERVING_QUARTER_TURNS = {"intersection": (0, 2), "roundabout": (0, 1, 2, 3)}
"""Rotations of a north-up BEV frame about its centre (in quarter turns) that map the scenario's map
onto itself *and* keep every right-of-way relation. Both maps are drawn point-symmetric about the
junction centre; the roundabout has no favoured arm, so every quarter turn is a valid crash frame
with the same liability. At the intersection the east-west road has priority and the north-south
arms give way, so only the half turn keeps the label (a quarter turn would swap the priority road).
Traffic stays right-hand under any rotation. The judge's training augments with these turns."""
