"""The message emitter against PyYAML's reader, over generated messages."""

from __future__ import annotations

import math

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from jerkplan.output.export import yaml_text

keys = st.text(min_size=1, max_size=8)  # field names, and anything else (quoted)
scalars = (
    st.floats(allow_nan=False, allow_infinity=False)
    | st.integers(-(2**40), 2**40)
    | st.text(max_size=12)
    | st.booleans()
)
leaf = st.dictionaries(keys, scalars | st.lists(scalars, max_size=4), max_size=4)
messages = st.recursive(
    leaf,
    lambda inner: st.dictionaries(
        keys, inner | st.lists(inner.filter(bool), min_size=1, max_size=3) | scalars, max_size=4
    ),
    max_leaves=12,
)


@settings(max_examples=300, deadline=None)
@given(messages)
def test_pyyaml_reads_back_what_was_written(message: dict[str, object]) -> None:
    assert yaml.safe_load(yaml_text.dump(message)) == (message or None)


@pytest.mark.parametrize("value", [1e-05, 1e16, -2.5e-300, 5e-324, 0.1, -0.0])
def test_floats_stay_floats_for_a_yaml_1_1_reader(value: float) -> None:
    read = yaml.safe_load(yaml_text.dump({"x": value}))["x"]
    assert (
        isinstance(read, float)
        and (read == value)
        and math.copysign(1, read) == math.copysign(1, value)
    )


def test_non_finite_numbers_are_refused() -> None:
    with pytest.raises(ValueError):
        yaml_text.dump({"x": float("nan")})
