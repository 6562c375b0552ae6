"""Safe arithmetic of ``pi`` in problem files: ``"4*pi/3"``, ``"-2*pi"``, never ``eval``."""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable

_NAMES: dict[str, float] = {"pi": math.pi}
_BINARY: dict[type[ast.operator], Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
}
_UNARY: dict[type[ast.unaryop], Callable[[float], float]] = {
    ast.UAdd: operator.pos,
    ast.USub: operator.neg,
}
_MAX_LENGTH = 200
MAX_MAGNITUDE = 1e12
"""Largest magnitude of any number read (see `jerkplan.problem.values.MAX_MAGNITUDE`)."""


def _shown(value: object, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters for a message."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 5]}...{text[-2:]}"


class ExpressionError(ValueError):
    """A string that is not a number nor a safe expression of ``pi``."""


def _evaluate(node: ast.expr) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        if isinstance(node.value, bool):
            raise ExpressionError(f"unsupported element {node.value!r}")
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_evaluate(node.left), _evaluate(node.right))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_evaluate(node.operand))
    raise ExpressionError(f"unsupported element {ast.unparse(node)!r}")


def parse_number(value: object) -> float:
    """Turn a YAML scalar into a finite float.

    Accepts an int or float (not a bool) or a string holding a number or an arithmetic
    expression of ``pi`` with ``+ - * / **`` and parentheses.

    Raises:
        ExpressionError: with a message saying what was expected and what was found.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ExpressionError(
            f'expected a number or an expression of pi such as "4*pi/3", found {_shown(value)}'
        )
    if isinstance(value, str):
        text = value.strip()
        if not text or len(text) > _MAX_LENGTH:
            raise ExpressionError(
                f"expected a number or an expression of pi, found {_shown(value)}"
            )
        try:
            tree = ast.parse(text, mode="eval")
            result = _evaluate(tree.body)
        except (SyntaxError, ExpressionError, ZeroDivisionError, OverflowError) as exc:
            detail = f" ({exc})" if isinstance(exc, ExpressionError) else ""
            raise ExpressionError(
                f'expected a number or an expression of pi such as "4*pi/3", '
                f"found {_shown(value)}{detail}"
            ) from None
    else:
        try:
            result = float(value)
        except OverflowError:
            raise ExpressionError(
                f"expected a finite number, found an integer of {len(str(value))} digits"
            ) from None
    if isinstance(result, complex) or not math.isfinite(result):
        raise ExpressionError(f"expected a finite number, found {_shown(value)}")
    if abs(result) > MAX_MAGNITUDE:
        raise ExpressionError(
            f"expected a number of magnitude at most {MAX_MAGNITUDE:g}, found {result:g}"
        )
    return float(result)
