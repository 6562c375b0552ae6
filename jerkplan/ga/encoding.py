"""Genome encodings: binary, Gray and real, all decoding to the box [lower, upper].

Binary and Gray genomes are ``uint8`` arrays of 0/1, shape (P, D * bits), most significant
bit first per parameter. Real genomes are ``float64`` in the unit box, shape (P, D); the
decoding is affine, so every real-coded operator works on [0, 1] whatever the box.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

EncodingName = Literal["binary", "gray", "real"]
ENCODINGS: tuple[EncodingName, ...] = ("binary", "gray", "real")
MAX_BITS = 52  # integers up to 2**52 are exact in float64

Genome = NDArray[np.uint8] | NDArray[np.float64]


@dataclass(frozen=True)
class Encoding:
    """Maps genomes to decision vectors in [lower, upper] and back.

    lower, upper: shape (D,), lower <= upper (equal bounds fix a parameter).
    """

    name: EncodingName
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    bits: int = 16

    def __post_init__(self) -> None:
        lo = np.asarray(self.lower, dtype=np.float64)
        hi = np.asarray(self.upper, dtype=np.float64)
        if lo.ndim != 1 or lo.shape != hi.shape:
            raise ValueError(f"lower {lo.shape} and upper {hi.shape} must be equal 1-D shapes")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("lower and upper must be finite")
        if np.any(hi < lo):
            j = int(np.argmax(hi < lo))
            raise ValueError(f"upper {hi[j]} of parameter {j} is below lower {lo[j]}")
        if self.name != "real" and not 1 <= self.bits <= MAX_BITS:
            raise ValueError(f"bits {self.bits} should be between 1 and {MAX_BITS}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def dims(self) -> int:
        """D, the number of decision parameters."""
        return int(self.lower.shape[0])

    @property
    def length(self) -> int:
        """L, the genome length: D * bits (binary, Gray) or D (real)."""
        return self.dims if self.name == "real" else self.dims * self.bits

    @property
    def dtype(self) -> type[np.generic]:
        """``np.float64`` for real genomes, ``np.uint8`` for bit strings."""
        return np.float64 if self.name == "real" else np.uint8

    def random(self, rng: np.random.Generator, n: int) -> Genome:
        """n uniformly random genomes, shape (n, L)."""
        if self.name == "real":
            return rng.random((n, self.length))
        return rng.integers(0, 2, size=(n, self.length), dtype=np.uint8)

    def decode(self, genomes: Genome) -> NDArray[np.float64]:
        """Genomes (P, L) -> decision vectors X (P, D) in [lower, upper]."""
        span = self.upper - self.lower
        if self.name == "real":
            u = np.clip(np.asarray(genomes, dtype=np.float64), 0.0, 1.0)
            return self.lower + u * span
        bits = np.asarray(genomes, dtype=np.uint8).reshape(-1, self.dims, self.bits)
        if self.name == "gray":
            bits = np.bitwise_xor.accumulate(bits, axis=2)
        weights = 2.0 ** np.arange(self.bits - 1, -1, -1, dtype=np.float64)
        ints = bits.astype(np.float64) @ weights
        return self.lower + ints / (2.0**self.bits - 1.0) * span

    def encode(self, X: NDArray[np.float64]) -> Genome:
        """Decision vectors X (P, D) -> genomes (P, L); X is clipped to the box first.

        Binary and Gray round to the nearest of the 2**bits levels, so
        ``decode(encode(X))`` is within half a level of X.
        """
        X = np.clip(np.atleast_2d(np.asarray(X, dtype=np.float64)), self.lower, self.upper)
        span = self.upper - self.lower
        safe = np.where(span > 0, span, 1.0)
        u = np.where(span > 0, (X - self.lower) / safe, 0.0)
        if self.name == "real":
            return u
        ints = np.rint(u * (2.0**self.bits - 1.0)).astype(np.uint64)
        if self.name == "gray":
            ints = ints ^ (ints >> np.uint64(1))
        shifts = np.arange(self.bits - 1, -1, -1, dtype=np.uint64)
        bits = (ints[..., None] >> shifts) & np.uint64(1)
        return bits.astype(np.uint8).reshape(X.shape[0], self.length)
