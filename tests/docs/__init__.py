"""Tests of the documentation: the README's quoted output against the tool's."""
