"""The TRKG condition language: small, safe, three-valued.

Conditions are data stored on Scene and Standard nodes (as JSON text in the graph, as YAML in
kg/data). They are parsed and evaluated here; nothing is ever passed to eval().

Grammar (JSON/YAML expression tree)::

    condition := true | false
               | {all: [condition, ...]} | {any: [condition, ...]} | {not: condition}
               | {OP: [FACT, operand]}            OP in eq ne lt le gt ge
               | {in: [FACT, [literal, ...]]}
    FACT      := "self.<fact>" | "other.<fact>" | "collision.<fact>"
    operand   := literal (string, number, boolean) | {fact: FACT}

`self`/`other` are the two parties of the collision as bound by the caller (a duty standard is
evaluated once with self = ego and once with self = the other party); `collision` holds facts
about the event itself. A fact may be unknown (None). Evaluation uses Kleene logic: a comparison
with an unknown fact is unknown, `all` is false if any part is false, else unknown if any part is
unknown; `any` dually. An unknown condition never establishes a breach, so a fact the simulator
does not model (e.g. turn indicators) can never convict a party.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Callable, Iterator

COMPARISONS = ("eq", "ne", "lt", "le", "gt", "ge")
CONNECTIVES = ("all", "any", "not")
MEMBERSHIP = ("in",)
OPERATORS = CONNECTIVES + COMPARISONS + MEMBERSHIP
SCOPES = ("self", "other", "collision")

Truth = bool | None  # None = unknown


class ConditionError(ValueError):
    """A condition tree that is not in the language; ``path`` locates the bad node."""

    def __init__(self, path: str, reason: str):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


@dataclass(frozen=True)
class FactRef:
    scope: str  # self | other | collision
    name: str

    def __str__(self) -> str:
        return f"{self.scope}.{self.name}"

    @staticmethod
    def parse(text: Any, path: str) -> "FactRef":
        if not isinstance(text, str) or text.count(".") != 1:
            raise ConditionError(path, f"expected a fact reference 'self.<fact>', 'other.<fact>' or "
                                       f"'collision.<fact>', got {text!r}")
        scope, name = text.split(".")
        if scope not in SCOPES or not name.isidentifier():
            raise ConditionError(path, f"bad fact reference {text!r}: scope must be one of {SCOPES}")
        return FactRef(scope, name)


def _is_literal(value: Any) -> bool:
    return isinstance(value, (str, bool, int, float))


def check(tree: Any, path: str = "$") -> None:
    """Raise :class:`ConditionError` unless ``tree`` is a well-formed condition."""
    if isinstance(tree, bool):
        return
    if not isinstance(tree, dict) or len(tree) != 1:
        raise ConditionError(path, f"expected true, false or a one-key mapping with an operator "
                                   f"({', '.join(OPERATORS)}), got {tree!r}")
    (op, args), = tree.items()
    where = f"{path}.{op}"
    if op not in OPERATORS:
        raise ConditionError(path, f"unknown operator {op!r}; known: {', '.join(OPERATORS)}")
    if op in ("all", "any"):
        if not isinstance(args, list) or not args:
            raise ConditionError(where, "expects a non-empty list of conditions")
        for index, sub in enumerate(args):
            check(sub, f"{where}[{index}]")
        return
    if op == "not":
        check(args, where)
        return
    if not isinstance(args, list) or len(args) != 2:
        raise ConditionError(where, f"expects [FACT, operand], got {args!r}")
    FactRef.parse(args[0], f"{where}[0]")
    operand = args[1]
    if op == "in":
        if not isinstance(operand, list) or not operand or not all(_is_literal(v) for v in operand):
            raise ConditionError(f"{where}[1]", f"expects a non-empty list of literals, got {operand!r}")
        return
    if isinstance(operand, dict):
        if set(operand) != {"fact"}:
            raise ConditionError(f"{where}[1]", f"an operand mapping must be {{fact: FACT}}, got {operand!r}")
        FactRef.parse(operand["fact"], f"{where}[1].fact")
        return
    if not _is_literal(operand):
        raise ConditionError(f"{where}[1]", f"expected a literal or {{fact: FACT}}, got {operand!r}")
    if op in ("lt", "le", "gt", "ge") and (isinstance(operand, bool) or not isinstance(operand, (int, float))):
        raise ConditionError(f"{where}[1]", f"{op} compares numbers, got {operand!r}")


def comparisons(tree: Any) -> Iterator[tuple[str, FactRef, Any]]:
    """Every (operator, fact, operand) in a checked tree; operand is a literal, list or FactRef."""
    if isinstance(tree, bool):
        return
    (op, args), = tree.items()
    if op in ("all", "any"):
        for sub in args:
            yield from comparisons(sub)
    elif op == "not":
        yield from comparisons(args)
    else:
        operand = args[1]
        if isinstance(operand, dict):
            operand = FactRef.parse(operand["fact"], "$")
        yield op, FactRef.parse(args[0], "$"), operand


def fact_refs(tree: Any) -> set[FactRef]:
    refs: set[FactRef] = set()
    for _, fact, operand in comparisons(tree):
        refs.add(fact)
        if isinstance(operand, FactRef):
            refs.add(operand)
    return refs


def _compare(op: str, left: Any, right: Any) -> Truth:
    if left is None or right is None:
        return None
    if op in ("eq", "ne"):
        # bool is an int in Python: True == 1 must not hold between a flag and a count.
        same = (type(left) is bool) == (type(right) is bool) and left == right
        return same if op == "eq" else not same
    if isinstance(left, bool) or isinstance(right, bool):
        return None
    if not isinstance(left, (int, float)) or not isinstance(right, (int, float)):
        return None
    return {"lt": left < right, "le": left <= right, "gt": left > right, "ge": left >= right}[op]


def evaluate(tree: Any, lookup: Callable[[FactRef], Any]) -> Truth:
    """Evaluate a checked condition; ``lookup`` returns a fact's value or None when unknown."""
    if isinstance(tree, bool):
        return tree
    (op, args), = tree.items()
    if op == "all":
        results = [evaluate(sub, lookup) for sub in args]
        if any(r is False for r in results):
            return False
        return None if any(r is None for r in results) else True
    if op == "any":
        results = [evaluate(sub, lookup) for sub in args]
        if any(r is True for r in results):
            return True
        return None if any(r is None for r in results) else False
    if op == "not":
        result = evaluate(args, lookup)
        return None if result is None else not result
    left = lookup(FactRef.parse(args[0], "$"))
    operand = args[1]
    if op == "in":
        if left is None:
            return None
        return any(_compare("eq", left, value) for value in operand)
    right = lookup(FactRef.parse(operand["fact"], "$")) if isinstance(operand, dict) else operand
    return _compare(op, left, right)


_SYMBOLS = {"eq": "==", "ne": "!=", "lt": "<", "le": "<=", "gt": ">", "ge": ">="}


def render(tree: Any) -> str:
    """Human-readable text of a condition, for reasoning chains and `road kg query`."""
    if isinstance(tree, bool):
        return "true" if tree else "false"
    (op, args), = tree.items()
    if op in ("all", "any"):
        joiner = " and " if op == "all" else " or "
        parts = [render(sub) for sub in args]
        return parts[0] if len(parts) == 1 else "(" + joiner.join(parts) + ")"
    if op == "not":
        return f"not {render(args)}"
    operand = args[1]
    if op == "in":
        return f"{args[0]} in [{', '.join(map(str, operand))}]"
    shown = operand["fact"] if isinstance(operand, dict) else json.dumps(operand)
    return f"{args[0]} {_SYMBOLS[op]} {shown}"


def to_json(tree: Any) -> str:
    """Canonical text stored as a node property (Neo4j properties cannot hold nested maps)."""
    return json.dumps(tree, sort_keys=True, separators=(",", ":"))


def from_json(text: str | None, where: str) -> Any:
    """Parse and check a condition read back from the graph; ``where`` names its node."""
    if text is None:
        return None
    try:
        tree = json.loads(text)
    except ValueError as exc:
        raise ConditionError(where, f"stored condition is not JSON: {exc}") from exc
    check(tree, where)
    return tree
