"""Binary, Gray and real encodings decode to the box and round-trip."""

from __future__ import annotations

import numpy as np
import pytest

from jerkplan.ga.encoding import Encoding

LOWER = np.array([-2.0, 0.0, 5.0, 1.0])
UPPER = np.array([3.0, 1.0, 5.0, 1.5])  # the third parameter is fixed (lower == upper)


@pytest.mark.parametrize("name", ["binary", "gray"])
def test_bit_genomes_round_trip_exactly(name: str) -> None:
    enc = Encoding(name, LOWER, UPPER, bits=10)  # type: ignore[arg-type]
    g = enc.random(np.random.default_rng(0), 200)
    g[:, 20:30] = 0  # the fixed parameter decodes to 5 whatever its bits; encode gives zeros
    assert g.shape == (200, 40) and g.dtype == np.uint8
    np.testing.assert_array_equal(enc.encode(enc.decode(g)), g)


@pytest.mark.parametrize("name", ["binary", "gray", "real"])
def test_decode_stays_in_box_and_encode_is_within_half_a_level(name: str) -> None:
    enc = Encoding(name, LOWER, UPPER, bits=8)  # type: ignore[arg-type]
    rng = np.random.default_rng(1)
    X = LOWER + rng.random((500, 4)) * (UPPER - LOWER)
    back = enc.decode(enc.encode(X))
    assert np.all((back >= LOWER) & (back <= UPPER))
    half_level = 0.0 if name == "real" else 0.5 / (2**8 - 1)
    np.testing.assert_allclose(back, X, atol=half_level * np.max(UPPER - LOWER) + 1e-12)


def test_binary_extremes_decode_to_bounds() -> None:
    enc = Encoding("binary", LOWER, UPPER, bits=6)
    np.testing.assert_allclose(enc.decode(np.zeros((1, 24), np.uint8))[0], LOWER)
    np.testing.assert_allclose(enc.decode(np.ones((1, 24), np.uint8))[0], UPPER)


def test_gray_neighbouring_levels_differ_in_one_bit() -> None:
    enc = Encoding("gray", np.zeros(1), np.ones(1), bits=7)
    levels = np.arange(2**7)[:, None] / (2**7 - 1)
    g = enc.encode(levels)
    assert np.all(np.sum(g[1:] != g[:-1], axis=1) == 1)


def test_binary_known_value() -> None:
    # 4 bits, [0, 15]: 1011 -> 11; Gray 1110 -> binary 1011 -> 11
    b = Encoding("binary", np.zeros(1), np.full(1, 15.0), bits=4)
    g = Encoding("gray", np.zeros(1), np.full(1, 15.0), bits=4)
    assert b.decode(np.array([[1, 0, 1, 1]], np.uint8))[0, 0] == 11.0
    assert g.decode(np.array([[1, 1, 1, 0]], np.uint8))[0, 0] == 11.0


def test_bad_box_is_rejected() -> None:
    with pytest.raises(ValueError, match="below lower"):
        Encoding("real", np.zeros(2), np.array([1.0, -1.0]))
