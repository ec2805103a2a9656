"""The contracts between ROAD nodes: JSON Schemas, the one codec, and the topic table."""

from msgs_json.codec import MessageError, decode, encode, validate

__all__ = ["MessageError", "decode", "encode", "validate"]
