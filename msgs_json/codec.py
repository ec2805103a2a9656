"""The one message codec of ROAD.

Every JSON payload travels as the ``data`` of a ``std_msgs/String``. A payload names its schema
(``"schema": "road/collision"``, whose JSON Schema has ``$id`` ``urn:road:collision``) and version;
:func:`encode` validates before publishing and :func:`decode` validates on receipt, so a bad
message is caught at both ends. Errors carry the JSON path of the offending field so that logs and
``/road/diagnostics`` can say exactly what is wrong.

Validation runs twice per message on the graph's hot path, so valid messages are checked with the
compiled (Rust) validator; only a message that fails is re-checked with the Python ``jsonschema``
validator, whose error objects give the field path and reason.
"""

from __future__ import annotations

import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
import jsonschema_rs
from referencing import Registry, Resource

SCHEMA_DIR = Path(__file__).resolve().parent / "schemas"
SCHEMA_VERSION = 1


@dataclass
class MessageError(ValueError):
    """A payload that cannot be accepted: ``field`` is a JSON path ('$.ego.speed_mps')."""

    schema: str
    field: str
    reason: str

    def __str__(self) -> str:
        return f"{self.schema}: {self.field}: {self.reason}"


def _schema_files() -> dict[str, dict]:
    """$id -> schema document, for every file in schemas/."""
    documents = [json.loads(p.read_text()) for p in sorted(SCHEMA_DIR.glob("*.schema.json"))]
    return {document["$id"]: document for document in documents}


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


@functools.cache
def _validator(schema_name: str) -> jsonschema.protocols.Validator:
    schema = _schema(schema_name)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema, registry=_registry())


@functools.cache
def _fast_validator(schema_name: str):
    return jsonschema_rs.validator_for(_schema(schema_name), registry=_fast_registry())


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
    if _fast_validator(schema_id).is_valid(payload):
        return
    errors = sorted(_validator(schema_id).iter_errors(payload), key=lambda e: list(e.absolute_path))
    if not errors:  # the two validators disagree: trust neither silently
        raise MessageError(schema_id, "$", "rejected by the compiled validator; the reference validator found no error")
    # The deepest error is the most specific one (oneOf/if-then wrap their causes).
    error = max(errors, key=lambda e: len(list(e.absolute_path)))
    raise MessageError(schema_id, _json_path(error), error.message)


def _reject_non_finite(value: str) -> float:
    raise ValueError(f"non-finite number {value} is not valid JSON")


def encode(schema_id: str, payload: dict) -> str:
    """Stamp ``payload`` with its schema id and version, validate it, and serialise it."""
    message = {"schema": schema_id, "version": SCHEMA_VERSION, **payload}
    try:
        text = json.dumps(message, allow_nan=False, separators=(",", ":"))
    except ValueError as exc:  # json refuses NaN and infinity with allow_nan=False
        raise MessageError(schema_id, "$", f"non-finite number (NaN or infinity) is not valid JSON: {exc}") from exc
    validate(message, schema_id)
    return text


def decode(text: str, schema_id: str) -> dict:
    """Parse and validate one received payload; raise :class:`MessageError` naming the bad field."""
    try:
        payload = json.loads(text, parse_constant=_reject_non_finite)
    except (ValueError, TypeError) as exc:
        raise MessageError(schema_id, "$", f"not valid JSON: {exc}") from exc
    validate(payload, schema_id)
    return payload
