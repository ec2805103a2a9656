"""The one message codec of ROAD.

Every JSON payload travels as the ``data`` of a ``std_msgs/String``. A payload names its schema
(``"schema": "road/collision"``, whose JSON Schema has ``$id`` ``urn:road:collision``) and version;
:func:`encode` validates before publishing and :func:`decode` validates on receipt, so a bad
message is caught at both ends. Errors carry the JSON path of the offending field so that logs and
``/diagnostics`` can say exactly what is wrong.

Validation runs twice per message on the graph's hot path, so valid messages are checked with the
compiled (Rust) validator; only a message that fails is re-checked with the Python ``jsonschema``
validator, whose error objects give the field path and reason.

:func:`decode` raises nothing but :class:`MessageError`, whatever it is given: a payload over the
topic's size limit is refused unread, nesting deeper than :data:`MAX_DEPTH` and strings that are
not Unicode (lone surrogates, which JSON's ``\\u`` escapes can spell) are refused before the
validators see them, a number where the schema says integer must be written as one (``5``, not
``5.0``: JSON Schema calls 5.0 an integer, Python code indexing or formatting with it does not),
and a validator that fails on its own is a rejection too.
"""

from __future__ import annotations

import functools
import importlib.resources
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import jsonschema_rs
from referencing import Registry, Resource

SCHEMA_DIR = Path(str(importlib.resources.files("msgs_json") / "schemas"))
SCHEMA_VERSION = 1
MAX_DEPTH = 32
"""Deepest nesting of arrays and objects accepted; ROAD's own messages nest at most 6 deep."""
STRICT_INTEGER = "roadStrictInteger"
"""Keyword added (in memory) beside every ``"type": "integer"`` of the schemas: no floats there."""


@dataclass
class MessageError(ValueError):
    """A payload that cannot be accepted: ``field`` is a JSON path ('$.ego.speed_mps')."""

    schema: str
    field: str
    reason: str

    def __str__(self) -> str:
        return f"{self.schema}: {self.field}: {self.reason}"


def _strict_integers(node: Any) -> Any:
    """The schema with :data:`STRICT_INTEGER` beside each integer type (files stay standard)."""
    if isinstance(node, dict):
        out = {key: _strict_integers(value) for key, value in node.items()}
        kind = node.get("type")
        if kind == "integer" or (isinstance(kind, list) and "integer" in kind):
            out[STRICT_INTEGER] = True
        return out
    if isinstance(node, list):
        return [_strict_integers(item) for item in node]
    return node


@functools.cache
def _schema_files() -> dict[str, dict]:
    """$id -> schema document, for every file in schemas/."""
    documents = [_strict_integers(json.loads(p.read_text())) for p in sorted(SCHEMA_DIR.glob("*.schema.json"))]
    return {document["$id"]: document for document in documents}


def _is_strict_integer(instance: Any) -> bool:
    return not isinstance(instance, float)


class _StrictIntegerKeyword:
    """jsonschema_rs custom keyword: an integer field must not hold a float (5.0)."""

    def __init__(self, parent_schema, value, schema_path):
        self.enabled = bool(value)

    def validate(self, instance) -> None:
        if self.enabled and not _is_strict_integer(instance):
            raise ValueError(f"{instance!r} is not an integer literal (write {int(instance)})"
                             if float(instance).is_integer() else f"{instance!r} is not an integer")


def _strict_integer_check(validator, enabled, instance, schema):
    if enabled and not _is_strict_integer(instance):
        yield jsonschema.ValidationError(f"{instance!r} is not an integer literal")


def schema_uri(schema_name: str) -> str:
    """'road/collision' -> 'urn:road:collision'."""
    return "urn:road:" + schema_name.removeprefix("road/")


@functools.cache
def _registry() -> Registry:
    return Registry().with_resources(
        (uri, Resource.from_contents(document)) for uri, document in _schema_files().items())


@functools.cache
def _fast_registry() -> jsonschema_rs.Registry:
    return jsonschema_rs.Registry(list(_schema_files().items()))


def _schema(schema_name: str) -> dict:
    documents = _schema_files()
    uri = schema_uri(schema_name)
    if uri not in documents or schema_name == "road/common":
        raise KeyError(f"unknown schema {schema_name!r}; known: {', '.join(schema_names())}")
    return documents[uri]


_StrictValidator = jsonschema.validators.extend(jsonschema.Draft202012Validator,
                                               validators={STRICT_INTEGER: _strict_integer_check})


@functools.cache
def _validator(schema_name: str) -> jsonschema.protocols.Validator:
    schema = _schema(schema_name)
    jsonschema.Draft202012Validator.check_schema(schema)
    return _StrictValidator(schema, registry=_registry())


@functools.cache
def _fast_validator(schema_name: str):
    return jsonschema_rs.validator_for(_schema(schema_name), registry=_fast_registry(),
                                       keywords={STRICT_INTEGER: _StrictIntegerKeyword})


def schema_names() -> list[str]:
    """Names of every message schema (the shared 'road/common' definitions excluded)."""
    return sorted("road/" + uri.removeprefix("urn:road:") for uri in _schema_files() if uri != "urn:road:common")


def _json_path(error: jsonschema.ValidationError) -> str:
    path = "$"
    for part in error.absolute_path:
        path += f"[{part}]" if isinstance(part, int) else f".{part}"
    return path


def validate(payload: Any, schema_id: str) -> None:
    """Raise :class:`MessageError` unless ``payload`` is a valid ``schema_id`` message."""
    if not isinstance(payload, dict):
        raise MessageError(schema_id, "$", f"expected a JSON object, got {type(payload).__name__}")
    named = payload.get("schema")
    if named != schema_id:
        raise MessageError(schema_id, "$.schema", f"expected {schema_id!r}, got {named!r}")
    try:
        if _fast_validator(schema_id).is_valid(payload):
            return
    except Exception:  # noqa: BLE001 - a validator's own failure on odd input: let the reference one judge
        pass
    try:
        errors = sorted(_validator(schema_id).iter_errors(payload), key=lambda e: list(e.absolute_path))
    except Exception as exc:  # noqa: BLE001 - whatever the validator trips on is a rejection, not a crash
        raise MessageError(schema_id, "$", f"the payload made the validator fail ({type(exc).__name__}: {str(exc)[:200]})") from exc
    if not errors:  # the two validators disagree: trust neither silently
        raise MessageError(schema_id, "$", "rejected by the compiled validator; the reference validator found no error")
    # The deepest error is the most specific one (oneOf/if-then wrap their causes).
    error = max(errors, key=lambda e: len(list(e.absolute_path)))
    raise MessageError(schema_id, _json_path(error), error.message)


def _reject_non_finite(value: str) -> float:
    raise ValueError(f"non-finite number {value} is not valid JSON")


_MAYBE_BEYOND_A_DOUBLE = re.compile(r"[eE]\+?\d{3}|\d{309}")
"""Text in which a number literal could exceed a double (``1e400``, or 309 digits before any point):
only then does each float go through :func:`_finite_float` (a Python call per number; the
observations carry over a hundred), elsewhere json's own C parser reads them."""


def _finite_float(text: str) -> float:
    value = float(text)
    if math.isinf(value):  # 1e400 is valid JSON text, but no number ROAD can compute with
        raise ValueError(f"number {text[:40]} is out of the range of a double")
    return value


def stamped(schema_id: str, payload: dict) -> dict:
    """``payload`` as a ``schema_id`` message: its schema id and version first. A batch's items
    (road/action_batch, road/observation_batch) are whole messages of this form."""
    return {"schema": schema_id, "version": SCHEMA_VERSION, **payload}


def encode(schema_id: str, payload: dict) -> str:
    """Stamp ``payload`` with its schema id and version, validate it, and serialise it."""
    message = stamped(schema_id, payload)
    try:
        text = json.dumps(message, allow_nan=False, separators=(",", ":"))
    except ValueError as exc:  # json refuses NaN and infinity with allow_nan=False
        raise MessageError(schema_id, "$", f"non-finite number (NaN or infinity) is not valid JSON: {exc}") from exc
    validate(message, schema_id)
    return text


def _path(parts: list) -> str:
    return "$" + "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in parts)


def check_structure(payload: Any, schema_id: str) -> None:
    """Refuse nesting deeper than :data:`MAX_DEPTH` and strings (keys included) that are not Unicode."""
    stack = [(payload, [])]
    while stack:
        value, parts = stack.pop()
        if len(parts) > MAX_DEPTH:
            raise MessageError(schema_id, _path(parts[:MAX_DEPTH]), f"nested deeper than {MAX_DEPTH} levels")
        if isinstance(value, dict):
            for key, item in value.items():
                _check_text(key, schema_id, parts, is_key=True)
                stack.append((item, parts + [key]))
        elif isinstance(value, list):
            stack.extend((item, parts + [index]) for index, item in enumerate(value))
        elif isinstance(value, str):
            _check_text(value, schema_id, parts)


def _nested_deeper_than(payload: Any, limit: int) -> bool:
    """Whether some value of ``payload`` sits more than ``limit`` levels deep (what
    :func:`check_structure` refuses), walking the containers only: a cheap test before the walk that
    names the path."""
    stack = [(payload, 0)] if isinstance(payload, (dict, list)) else []
    while stack:
        value, depth = stack.pop()
        items = value.values() if isinstance(value, dict) else value
        if items and depth >= limit:  # its items are at depth + 1
            return True
        stack.extend((item, depth + 1) for item in items if isinstance(item, (dict, list)))
    return False


def _check_text(text: str, schema_id: str, parts: list, is_key: bool = False) -> None:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as exc:
        where = _path(parts + [text.encode("utf-8", "backslashreplace").decode()]) if is_key else _path(parts)
        raise MessageError(schema_id, where, f"not valid Unicode ({exc.reason} at character {exc.start})") from None


def decode(text: Any, schema_id: str, max_bytes: int = 0) -> dict:
    """Parse and validate one received payload; raise :class:`MessageError` naming the bad field.

    ``max_bytes`` (the topic's limit; 0 for none) is checked before anything is parsed.
    """
    if not isinstance(text, str):
        raise MessageError(schema_id, "$", f"expected JSON text, got {type(text).__name__}")
    if max_bytes and len(text) > max_bytes // 4:  # a character is 1 to 4 bytes in UTF-8
        size = len(text.encode("utf-8", "surrogatepass"))
        if size > max_bytes:
            raise MessageError(schema_id, "$", f"payload of {size} bytes is over the topic's limit of {max_bytes}")
    try:
        payload = json.loads(text, parse_constant=_reject_non_finite,
                             parse_float=_finite_float if _MAYBE_BEYOND_A_DOUBLE.search(text) else float)
    except RecursionError:
        raise MessageError(schema_id, "$", f"nested deeper than {MAX_DEPTH} levels") from None
    except (ValueError, TypeError) as exc:
        raise MessageError(schema_id, "$", f"not valid JSON: {str(exc)[:200]}") from exc
    # Cheap tests spare most messages the full walk: only a \\u escape can put a lone surrogate into
    # a str decoded from UTF-8, and fewer brackets than MAX_DEPTH cannot nest deeper (more, as in a
    # collision event's tracks, get the containers-only depth test first).
    if "\\u" in text or (text.count("[") + text.count("{") > MAX_DEPTH and _nested_deeper_than(payload, MAX_DEPTH)):
        check_structure(payload, schema_id)
    validate(payload, schema_id)
    return payload
