import json
import math

import pytest

from msgs_json import codec
from msgs_json.codec import MessageError


def action(**overrides):
    return {"command": "step", "episode": 0, "step": 3, "action": 1, "seed": None, **overrides}


def test_every_schema_is_a_valid_json_schema():
    names = codec.schema_names()
    assert set(names) == {"road/action", "road/action_batch", "road/observation", "road/observation_batch",
                          "road/collision", "road/episode", "road/verdict"}
    for name in names:
        codec._validator(name)  # check_schema raises on an invalid schema


def test_encode_stamps_schema_and_version_and_decode_round_trips():
    text = codec.encode("road/action", action())
    payload = codec.decode(text, "road/action")
    assert payload["schema"] == "road/action" and payload["version"] == 1 and payload["action"] == 1


@pytest.mark.parametrize("text, field, reason", [
    ("not json", "$", "not valid JSON"),
    ("[1, 2]", "$", "expected a JSON object"),
    (json.dumps({"schema": "road/episode", "version": 1}), "$.schema", "expected 'road/action'"),
    (json.dumps({"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": -1, "action": 0}),
     "$.step", "less than the minimum"),
    (json.dumps({"schema": "road/action", "version": 1, "command": "jump", "episode": 0, "step": 0}), "$.command", "is not one of"),
    (json.dumps({"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0}), "$", "'action' is a required property"),
    (json.dumps({"schema": "road/action", "version": 2, "command": "reset", "episode": 0, "step": 0}), "$.version", "1 was expected"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": NaN}', "$", "non-finite"),
])
def test_decode_names_the_bad_field(text, field, reason):
    with pytest.raises(MessageError) as caught:
        codec.decode(text, "road/action")
    assert caught.value.field == field
    assert reason in caught.value.reason


def test_encode_refuses_invalid_payloads_before_publishing():
    with pytest.raises(MessageError, match=r"\$\.episode"):
        codec.encode("road/action", action(episode="zero"))
    episode = {"scenario": "roundabout", "episode": 0, "seed": 0, "steps": 1, "time_s": math.nan,
               "outcome": "timeout", "collision_id": None,
               "ego_start": {"origin": "south", "destination": "north", "turn": "straight"}}
    with pytest.raises(MessageError, match="non-finite|minimum"):
        codec.encode("road/episode", episode)


def test_nested_errors_point_into_the_structure(collision_payload):
    bad = json.loads(json.dumps(collision_payload))
    bad["other"]["lane_index"] = ["o1", "ir1", "zero"]
    with pytest.raises(MessageError) as caught:
        codec.validate(bad, "road/collision")
    assert caught.value.field == "$.other.lane_index[2]"


@pytest.fixture(scope="module")
def collision_payload():
    from road_sim_node.session import SimConfig, SimSession

    from test_session import drive_until_collision

    session = SimSession(SimConfig(scenario="intersection", seed=3))
    collision, _ = drive_until_collision(session, "FASTER")
    return {"schema": "road/collision", "version": 1, **collision}


# --- inputs that once killed nodes (issue 17): each is a MessageError naming the field -------------
def _valid(collision_payload):
    return {
        "road/action": codec.encode("road/action", action()),
        "road/collision": json.dumps(collision_payload),
    }


@pytest.mark.parametrize("text, field, reason", [
    ("[" * 2000 + "]" * 2000, "$", "nested deeper than 32"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1, "x": '
     + "[" * 40 + "]" * 40 + "}", "$.x" + "[0]" * 31, "nested deeper than 32"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1.0}', "$.action",
     "not an integer literal"),
    ('{"schema": "road/action", "version": 1, "command": "st\\ud800ep", "episode": 0, "step": 0, "action": 1}', "$.command",
     "not valid Unicode"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1e400}', "$",
     "out of the range of a double"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1, "x": -1.8E+308}',
     "$", "out of the range of a double"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1, "x": 1'
     + "0" * 309 + '.5}', "$", "out of the range of a double"),
    ('{"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1, "pad": "'
     + "x" * 5000 + '"}', "$", "over the topic's limit of 4096"),
])
def test_hostile_payloads_are_rejected_by_name(text, field, reason):
    with pytest.raises(MessageError) as caught:
        codec.decode(text, "road/action", max_bytes=4096)
    assert caught.value.field == field and reason in caught.value.reason


@pytest.mark.parametrize("depth", range(codec.MAX_DEPTH - 2, codec.MAX_DEPTH + 3))
@pytest.mark.parametrize("innermost", [1, [], {}, [1, 2], {"k": "v"}])
def test_the_quick_depth_test_draws_the_line_where_the_full_walk_does(depth, innermost):
    """decode skips the path-naming walk when the containers-only test finds nothing too deep: the
    two must agree at the limit, for scalars and for empty and full containers innermost."""
    payload = innermost
    for level in range(depth):
        payload = [payload, 0] if level % 2 else {"k": payload, "n": 0}
    payload = {"a": [3, payload], "b": {}}
    try:
        codec.check_structure(payload, "road/action")
        too_deep = False
    except MessageError:
        too_deep = True
    assert codec._nested_deeper_than(payload, codec.MAX_DEPTH) == too_deep
    deepest = 2 + depth + (1 if isinstance(innermost, (list, dict)) and innermost else 0)  # its path's length
    assert too_deep == (deepest > codec.MAX_DEPTH)


def test_integer_fields_refuse_floats_deep_in_a_collision(collision_payload):
    bad = json.loads(json.dumps(collision_payload))
    bad["bev_stamp"]["nanosec"] = 5.0
    with pytest.raises(MessageError) as caught:
        codec.decode(json.dumps(bad), "road/collision")
    assert caught.value.field == "$.bev_stamp.nanosec" and "integer literal" in caught.value.reason
    bad = json.loads(json.dumps(collision_payload))
    bad["collision_id"] = "\ud800"
    with pytest.raises(MessageError, match="not valid Unicode"):
        codec.decode(json.dumps(bad), "road/collision")


def _mutations(rng, value, depth=0):
    """A payload with one value somewhere replaced by something hostile."""
    hostile = [None, True, 5.0, -1, 2**70, "", "\ud800", "x" * 300, [], {}, [[[[]]]], {"": {"": None}}, 1e308, -0.0]
    if isinstance(value, dict) and value and rng.random() < 0.8:
        key = rng.choice(sorted(value))
        return {**value, key: _mutations(rng, value[key], depth + 1)}
    if isinstance(value, list) and value and rng.random() < 0.8:
        index = rng.randrange(len(value))
        return value[:index] + [_mutations(rng, value[index], depth + 1)] + value[index + 1:]
    return rng.choice(hostile)


def test_fuzzed_payloads_raise_nothing_but_message_errors(collision_payload):
    import random

    rng = random.Random(17)
    accepted = rejected = 0
    for schema, text in _valid(collision_payload).items():
        base = json.loads(text)
        for _ in range(300):
            mutated = json.dumps(_mutations(rng, base), ensure_ascii=True)
            try:
                codec.decode(mutated, schema, max_bytes=256 * 1024)
                accepted += 1
            except MessageError:
                rejected += 1
    # Nothing else was raised; and the mutations did reach the validators' rejections.
    assert rejected > 300 and accepted + rejected == 600
