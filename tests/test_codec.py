import json
import math

import pytest

from msgs_json import codec
from msgs_json.codec import MessageError


def action(**overrides):
    return {"command": "step", "episode": 0, "step": 3, "action": 1, "seed": None, **overrides}


def test_every_schema_is_a_valid_json_schema():
    names = codec.schema_names()
    assert set(names) == {"road/action", "road/observation", "road/collision", "road/episode", "road/verdict", "road/diagnostic"}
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
