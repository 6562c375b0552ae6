"""SHADE (placeholder)."""

OPERATORS = ()
