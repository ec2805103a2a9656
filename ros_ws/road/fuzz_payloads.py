"""Hostile messages for ``road fuzz``: per topic, categories of malformed, oversized and implausible payloads.

Every JSON topic gets the same general categories (random text, broken JSON, deep nesting, payloads
over the topic's size limit, wrong types, floats in integer fields, lone surrogates, non-finite
numbers, missing and extra fields, odd strings, raw bytes that are no ROS message) and the ones its
consumer's logic invites: unknown actions, stale and future steps, foreign resets, ragged
observations, unknown action names, crashes naming unknown collisions, verdicts from another node.
The image topic gets wrong encodings, sizes and steps, zero-size and oversized frames, plausible
frames and raw bytes. Plausible payloads are mutations of real ones: an observation of a simulator
session, a collision of ``kg.samples``, an episode end and a verdict built to their schemas.

A payload is JSON text (``str``), serialized bytes for the topic's message type (``bytes``, published
as they are), or a ``sensor_msgs/Image``. The same seed gives the same payloads.
"""

from __future__ import annotations

import copy
import functools
import json
import random
import re
import struct
from dataclasses import dataclass

from msgs_json import codec, topics

GENERAL = ("random_text", "invalid_json", "deep_nesting", "over_size_limit", "wrong_types", "non_integer_integers",
           "lone_surrogates", "non_finite_numbers", "missing_fields", "extra_fields", "odd_strings", "raw_bytes")
SPECIFIC = {
    topics.ACTION.name: ("unknown_actions", "stale_and_future_steps", "foreign_resets"),
    topics.OBSERVATION.name: ("ragged_or_empty_observations", "unknown_action_names", "stale_and_future_steps"),
    topics.COLLISION.name: ("stale_and_future_steps",),
    topics.EPISODE.name: ("stale_and_future_steps", "unknown_collisions"),
    topics.VERDICT.name: ("foreign_verdicts",),
}
IMAGE_CATEGORIES = ("wrong_encodings", "wrong_sizes", "wrong_steps", "zero_size_frames", "oversized_frames",
                    "plausible_frames", "raw_bytes")
NON_FINITE = ("NaN", "Infinity", "-Infinity", "1e400", "-1e999")
_MARKER = "\u0000road-fuzz-marker\u0000"
"""Stands in the structure for text that json.dumps cannot write (NaN literals, deep nesting)."""
ODD_STRINGS = ("", " ", "\u0000", "\x01\x02\x7f", "\u202e\u2066", "\ufeff", "../../etc/passwd", "' OR 1=1 --",
               "{{$}}", "\U0001f697" * 50, "\\u0000")


SENTINEL_PATTERN = re.compile(r"road-fuzz-sentinel-(\d+)")


def sentinel(topic: topics.Topic, number: int):
    """A message every subscriber of ``topic`` rejects with a reason that names ``number``
    (``road fuzz`` counts rejections between two of them)."""
    name = f"road-fuzz-sentinel-{number}"
    if topic.msg_type == "sensor_msgs/msg/Image":
        from sensor_msgs.msg import Image

        return Image(height=1, width=1, encoding=name, step=3, data=bytes(3))
    return json.dumps({"schema": name})


def categories(topic: topics.Topic) -> tuple[str, ...]:
    if topic.msg_type == "sensor_msgs/msg/Image":
        return IMAGE_CATEGORIES
    return GENERAL + SPECIFIC.get(topic.name, ())


@functools.cache
def _observation_sample(scenario: str) -> dict:
    from road_sim_node.session import SimConfig, SimSession

    session = SimSession(SimConfig(scenario=scenario, core="fast", image_size=64))
    return dict(session.reset(0, seed=1).observation)


def samples(scenario: str = "intersection") -> dict[str, dict]:
    """A valid payload per JSON topic (schema and version included), to mutate."""
    from kg import samples as kg_samples

    collision = kg_samples.left_turn_vs_oncoming_straight()
    collision["scenario"] = scenario if scenario == "intersection" else collision["scenario"]
    observation = {"schema": "road/observation", "version": codec.SCHEMA_VERSION, **_observation_sample(scenario)}
    action = {"schema": "road/action", "version": 1, "command": "step", "episode": 0, "step": 0, "action": 1}
    examples = {
        topics.ACTION.name: action,
        topics.ACTION_BATCH.name: {"schema": "road/action_batch", "version": 1,
                                   "commands": [{**action, "env": 0}, {**action, "env": 1, "command": "reset", "seed": None}]},
        topics.OBSERVATION.name: observation,
        topics.OBSERVATION_BATCH.name: {"schema": "road/observation_batch", "version": 1,
                                        "observations": [{**observation, "env": 0}]},
        topics.COLLISION.name: collision,
        topics.EPISODE.name: {"schema": "road/episode", "version": 1, "scenario": collision["scenario"], "episode": 0,
                              "seed": 1, "steps": 6, "time_s": 6.0, "outcome": "crash",
                              "collision_id": collision["collision_id"],
                              "ego_start": {"origin": "south", "destination": "west", "turn": "left"}},
        topics.VERDICT.name: {"schema": "road/verdict", "version": 1, "collision_id": collision["collision_id"],
                              "scenario": collision["scenario"], "episode": 0, "step": 5, "backend": "rules",
                              "liability_class": "primary", "liability_ratio": 1.0, "probabilities": None,
                              "score": 9.0, "grade": "full", "standards": [], "articles": [], "latency_ms": 2.0,
                              "error": None},
    }
    for name, payload in examples.items():  # a sample the codec refuses would make every mutation meaningless
        codec.validate(payload, payload["schema"])
    return examples


def _paths(value, path=()) -> list[tuple]:
    """Every position in a JSON value (the root excluded), as key/index tuples."""
    found = []
    if isinstance(value, dict):
        for key, item in value.items():
            found.append(path + (key,))
            found.extend(_paths(item, path + (key,)))
    elif isinstance(value, list):
        for index, item in enumerate(value[:8]):  # the first rows stand for the rest
            found.append(path + (index,))
            found.extend(_paths(item, path + (index,)))
    return found


def _get(value, path):
    for part in path:
        value = value[part]
    return value


def _set(value, path, new) -> None:
    _get(value, path[:-1])[path[-1]] = new


def _leaves(value, kind) -> list[tuple]:
    return [p for p in _paths(value) if isinstance(_get(value, p), kind) and not isinstance(_get(value, p), bool)]


def _random_value(rng: random.Random):
    return rng.choice([None, True, False, 0, -1, 10 ** 40, -(10 ** 30), 3.5, -0.0, "", "x", "7", [], [1, "a", None],
                       {}, {"a": {"b": []}}, [[1.0, 2.0], [3.0]]])


def _dumps(value, replacement: str = "") -> str:
    return json.dumps(value, separators=(",", ":")).replace(json.dumps(_MARKER), replacement)


def _cdr_string(raw: bytes) -> bytes:
    """A std_msgs/String in CDR (little endian) whose text is ``raw``, valid UTF-8 or not."""
    return b"\x00\x01\x00\x00" + struct.pack("<I", len(raw) + 1) + raw + b"\x00"


@dataclass
class PayloadMaker:
    """``make(topic, category)`` -> one payload; deterministic for a seed."""

    seed: int = 0
    scenario: str = "intersection"

    def __post_init__(self):
        self.rng = random.Random(self.seed)
        self.examples = samples(self.scenario)

    def make(self, topic: topics.Topic, category: str):
        if topic.msg_type == "sensor_msgs/msg/Image":
            return getattr(self, f"_image_{category}")()
        special = getattr(self, f"_{category}", None)
        if category in GENERAL:
            return special(topic)
        return special(topic, copy.deepcopy(self.examples[topic.name]))

    def _sample(self, topic: topics.Topic) -> dict:
        return copy.deepcopy(self.examples[topic.name])

    # --- general categories -------------------------------------------------------------------
    def _random_text(self, topic):
        alphabet = "abc{}[]\":,0123456789 \\\n\t\u00e9\u4e2d\U0001f697"
        return "".join(self.rng.choice(alphabet) for _ in range(self.rng.randint(0, 300)))

    def _invalid_json(self, topic):
        text = _dumps(self._sample(topic))
        cut = self.rng.randint(0, len(text) - 1)
        return self.rng.choice([text[:cut], text[:cut] + self.rng.choice("}]\",:\\") + text[cut:], text + "}",
                                text.replace(":", "=", 1), "{'single': 'quotes'}", text[: cut] + "\\x" + text[cut:]])

    def _deep_nesting(self, topic):
        room = (topic.max_bytes or 16384) - len(_dumps(self.examples[topic.name])) - 100
        depth = self.rng.randint(codec.MAX_DEPTH + 1, max(codec.MAX_DEPTH + 2, min(5000, room // 6)))
        if self.rng.random() < 0.5:
            return "[" * depth + "]" * depth if self.rng.random() < 0.5 else '{"a":' * depth + "1" + "}" * depth
        payload = self._sample(topic)
        _set(payload, self.rng.choice(_paths(payload)), _MARKER)
        return _dumps(payload, "[" * depth + "]" * depth)

    def _over_size_limit(self, topic):
        limit = topic.max_bytes or 65536
        payload = self._sample(topic)
        payload["pad"] = "y" * (limit + self.rng.randint(1, limit // 2))
        return _dumps(payload)

    def _wrong_types(self, topic):
        payload = self._sample(topic)
        path = self.rng.choice(_paths(payload))
        current = _get(payload, path)
        new = _random_value(self.rng)
        while type(new) is type(current):
            new = _random_value(self.rng)
        _set(payload, path, new)
        return _dumps(payload)

    def _non_integer_integers(self, topic):
        payload = self._sample(topic)
        path = self.rng.choice(_leaves(payload, int))
        value = _get(payload, path)
        _set(payload, path, self.rng.choice([float(value), value + 0.5, 1e20, float(value) + 1e-9]))
        return _dumps(payload)

    def _lone_surrogates(self, topic):
        payload = self._sample(topic)
        surrogate = self.rng.choice(["\ud800", "\udfff", "\udc00x", "a\ud83d"])
        strings = _leaves(payload, str)
        if strings and self.rng.random() < 0.7:
            path = self.rng.choice(strings)
            _set(payload, path, _get(payload, path) + surrogate)
        else:
            payload[surrogate] = 1
        return _dumps(payload)  # ensure_ascii writes the surrogate as a \\u escape

    def _non_finite_numbers(self, topic):
        payload = self._sample(topic)
        _set(payload, self.rng.choice(_leaves(payload, (int, float))), _MARKER)
        return _dumps(payload, self.rng.choice(NON_FINITE))

    def _missing_fields(self, topic):
        payload = self._sample(topic)
        holders = [p for p in [()] + _paths(payload) if isinstance(_get(payload, p), dict) and _get(payload, p)]
        holder = _get(payload, self.rng.choice(holders))
        del holder[self.rng.choice(sorted(holder))]
        return _dumps(payload)

    def _extra_fields(self, topic):
        payload = self._sample(topic)
        holders = [p for p in [()] + _paths(payload) if isinstance(_get(payload, p), dict)]
        _get(payload, self.rng.choice(holders))[f"extra_{self.rng.randint(0, 999)}"] = _random_value(self.rng)
        return _dumps(payload)

    def _odd_strings(self, topic):
        payload = self._sample(topic)
        strings = [p for p in _leaves(payload, str) if p != ("schema",)]
        if strings:
            _set(payload, self.rng.choice(strings), self.rng.choice(ODD_STRINGS))
        return _dumps(payload)

    def _raw_bytes(self, topic):
        choice = self.rng.randint(0, 3)
        if choice == 0:  # noise
            return bytes(self.rng.getrandbits(8) for _ in range(self.rng.randint(0, 64)))
        if choice == 1:  # a well-formed string message whose text is not UTF-8
            return _cdr_string(b"{\"schema\": \"\xff\xfe\xc3\x28\"}")
        if choice == 2:  # a length field that promises more than there is
            return b"\x00\x01\x00\x00" + struct.pack("<I", 1 << 30) + b"abc"
        return b"\x00\x01\x00\x00" + struct.pack("<I", 3) + b"ab"  # no terminating NUL

    # --- topic-specific categories -------------------------------------------------------------
    def _unknown_actions(self, topic, payload):
        payload.update(command="step", action=self.rng.choice([3, 5, 7, 255, 10 ** 9, 2 ** 63 - 1]))
        return _dumps(payload)

    def _stale_and_future_steps(self, topic, payload):
        payload["episode"] = self.rng.choice([0, 1, 2, self.rng.randint(3, 10 ** 6)])
        if "step" in payload:
            payload["step"] = self.rng.choice([0, 1, self.rng.randint(2, 10 ** 6)])
        if "collision_id" in payload and payload["collision_id"]:
            payload["collision_id"] = f"fuzz/{payload['episode']}/{payload.get('step', 0)}"
        return _dumps(payload)

    def _foreign_resets(self, topic, payload):
        payload = {"schema": "road/action", "version": 1, "command": "reset", "episode": self.rng.randint(0, 1000),
                   "step": 0, "seed": self.rng.choice([None, self.rng.randint(0, 2 ** 31)])}
        return _dumps(payload)

    def _ragged_or_empty_observations(self, topic, payload):
        width = len(payload["observation"][0])
        payload["observation"] = self.rng.choice([
            [], [[]], [[0.0] * width, [0.0] * (width - 1)], [[0.0] * (width + 3)] * 3, [[0.0] * width] * 400,
            [[[0.0]]], [[None] * width]])
        return _dumps(payload)

    def _unknown_action_names(self, topic, payload):
        payload["action_names"] = self.rng.choice([["FLY"], ["LANE_LEFT", "LANE_RIGHT"], [""], ["IDLE"] * 300, []])
        return _dumps(payload)

    def _unknown_collisions(self, topic, payload):
        payload.update(outcome="crash", collision_id=f"nowhere/{self.rng.randint(0, 10 ** 6)}")
        return _dumps(payload)

    def _foreign_verdicts(self, topic, payload):
        payload.update(collision_id=self.rng.choice([payload["collision_id"], f"fuzz/{self.rng.randint(0, 99)}/3"]),
                       liability_class="secondary", liability_ratio=0.0)
        return _dumps(payload)

    # --- images -------------------------------------------------------------------------------
    def _frame(self, height: int, width: int, encoding: str = "rgb8", step: int | None = None, data: bytes | None = None):
        from sensor_msgs.msg import Image

        msg = Image()
        msg.header.stamp.sec, msg.header.stamp.nanosec = self.rng.randint(0, 2 ** 31 - 1), self.rng.randint(0, 999_999_999)
        msg.header.frame_id = "road_fuzz"
        msg.height, msg.width, msg.encoding = height, width, encoding
        msg.step = width * 3 if step is None else step
        msg.data = bytes(height * width * 3) if data is None else data
        return msg

    def _image_wrong_encodings(self):
        encoding = self.rng.choice(["bgr8", "mono8", "rgba8", "", "RGB8", "16UC1", "yuv422", "x" * 200])
        return self._frame(16, 16, encoding)

    def _image_wrong_sizes(self):
        height, width = self.rng.randint(1, 64), self.rng.randint(1, 64)
        data = bytes(max(0, height * width * 3 + self.rng.choice([-3, -1, 1, 7, -height * width * 3])))
        return self._frame(height, width, data=data)

    def _image_wrong_steps(self):
        width = self.rng.randint(2, 64)
        return self._frame(8, width, step=self.rng.choice([0, width, width * 3 + 1, width * 4, 2 ** 32 - 1]))

    def _image_zero_size_frames(self):
        return self._frame(*self.rng.choice([(0, 0), (0, 64), (64, 0)]))

    def _image_oversized_frames(self):
        return self._frame(self.rng.choice([1025, 5000, 2 ** 31]), 1, data=bytes(3 * 1025))

    def _image_plausible_frames(self):
        size = self.rng.choice([32, 64])
        return self._frame(size, size, data=self.rng.randbytes(size * size * 3))

    def _image_raw_bytes(self):
        return bytes(self.rng.getrandbits(8) for _ in range(self.rng.randint(0, 128)))
