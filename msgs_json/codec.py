"""The one message codec of ROAD.

Every JSON payload travels as the ``data`` of a ``std_msgs/String``. A payload names its schema
(``"schema": "road/collision"``) and version; :func:`encode` validates before publishing and
:func:`decode` validates on receipt, so a bad message is caught at both ends. Errors carry the JSON
path of the offending field so that logs and ``/road/diagnostics`` can say exactly what is wrong.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import jsonschema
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


@functools.cache
def _registry() -> Registry:
    resources = []
    for path in sorted(SCHEMA_DIR.glob("*.schema.json")):
        contents = json.loads(path.read_text())
        resources.append((contents["$id"], Resource.from_contents(contents)))
    return Registry().with_resources(resources)


@functools.cache
def _validator(schema_id: str) -> jsonschema.protocols.Validator:
    try:
        schema = _registry().contents(schema_id)
    except Exception as exc:  # referencing raises its own unresolvable error type
        known = ", ".join(schema_names())
        raise KeyError(f"unknown schema {schema_id!r}; known: {known}") from exc
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema, registry=_registry())


def schema_names() -> list[str]:
    """Ids of every message schema (the shared 'road/common' definitions excluded)."""
    ids = [json.loads(p.read_text())["$id"] for p in sorted(SCHEMA_DIR.glob("*.schema.json"))]
    return [i for i in ids if i != "road/common"]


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
    errors = sorted(_validator(schema_id).iter_errors(payload), key=lambda e: list(e.absolute_path))
    if errors:
        # The deepest error is the most specific one (oneOf/if-then wrap their causes).
        error = max(errors, key=lambda e: len(list(e.absolute_path)))
        raise MessageError(schema_id, _json_path(error), error.message)


def _reject_non_finite(value: str) -> float:
    raise ValueError(f"non-finite number {value} is not valid JSON")


def encode(schema_id: str, payload: dict) -> str:
    """Stamp ``payload`` with its schema id and version, validate it, and serialise it."""
    message = {"schema": schema_id, "version": SCHEMA_VERSION, **payload}
    validate(message, schema_id)
    try:
        return json.dumps(message, allow_nan=False, separators=(",", ":"))
    except ValueError as exc:  # json refuses NaN and infinity with allow_nan=False
        raise MessageError(schema_id, "$", f"non-finite number (NaN or infinity) is not valid JSON: {exc}") from exc


def decode(text: str, schema_id: str) -> dict:
    """Parse and validate one received payload; raise :class:`MessageError` naming the bad field."""
    try:
        payload = json.loads(text, parse_constant=_reject_non_finite)
    except (ValueError, TypeError) as exc:
        raise MessageError(schema_id, "$", f"not valid JSON: {exc}") from exc
    validate(payload, schema_id)
    return payload


def finite(value: float) -> float:
    """Plain float for JSON, refusing NaN and infinity with a clear message."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite value {value}")
    return value
