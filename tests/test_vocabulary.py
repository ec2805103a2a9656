"""msgs_json.vocabulary is the one table per enumeration: the schemas and the simulator agree with it."""

import json

from msgs_json import vocabulary
from msgs_json.codec import SCHEMA_DIR


def schema(name: str) -> dict:
    return json.loads((SCHEMA_DIR / f"{name}.schema.json").read_text())


def test_the_schemas_enumerate_the_vocabulary():
    common = schema("common")["$defs"]
    assert tuple(common["scenario"]["enum"]) == vocabulary.SCENARIOS
    assert tuple(common["liability_class"]["enum"]) == vocabulary.LIABILITY_CLASSES
    assert tuple(schema("episode")["properties"]["outcome"]["enum"]) == vocabulary.OUTCOMES
    assert tuple(schema("observation")["properties"]["outcome"]["enum"]) == (*vocabulary.OUTCOMES, None)
    verdict = schema("verdict")["properties"]
    assert tuple(verdict["backend"]["enum"]) == vocabulary.JUDGE_BACKENDS
    assert set(verdict["liability_ratio"]["enum"]) == {*vocabulary.LIABILITY_RATIO.values(), None}
    party_turns = schema("collision")["$defs"]["party"]["properties"]["turn"]["enum"]
    assert party_turns[:len(vocabulary.ROUTE_TURNS)] == list(vocabulary.ROUTE_TURNS)


def test_every_liability_class_has_a_ratio_and_the_ratios_order_the_classes():
    assert tuple(vocabulary.LIABILITY_RATIO) == vocabulary.LIABILITY_CLASSES
    ratios = list(vocabulary.LIABILITY_RATIO.values())
    assert ratios == sorted(ratios, reverse=True) and ratios[0] == 1.0 and ratios[-1] == 0.0


def test_the_simulator_builds_every_scenario_and_routes_to_the_named_arms_and_exits():
    from kg.inference import CLASS_BY_GRADE
    from road_sim_node import fast_core, geometry
    from road_sim_node.envs import ENV_CLASSES

    assert tuple(ENV_CLASSES) == tuple(fast_core.ENV_CLASSES) == vocabulary.SCENARIOS
    assert set(geometry.RING_ARMS_CCW) == set(vocabulary.INTERSECTION_ARMS) == set(geometry.COMPASS.values())
    assert set(vocabulary.ROUNDABOUT_EXITS) < set(geometry.RING_ARMS_CCW)
    assert [geometry.turn_between("intersection", "south", arm) for arm in ("west", "north", "east")] \
        == list(vocabulary.ROUTE_TURNS)
    assert set(CLASS_BY_GRADE.values()) == set(vocabulary.LIABILITY_CLASSES)
