"""Triangle meshes reduced to a triangle budget by vertex clustering on a grid.

`cluster` snaps every vertex to the cubic cell of edge ``cell`` (m) it lies in, measured from
the mesh's lowest corner, and replaces each occupied cell's vertices by their mean; triangles
follow their vertices, and those that collapse (two corners in one cell) or repeat another's
three cells are dropped. The mean of points in a cell lies in the cell, so every kept vertex
is within the cell's diagonal (``sqrt(3) * cell``) of an original vertex of its cell.
`decimate` finds, by bisection on the cell edge, the finest grid that keeps at most a given
number of triangles. Everything is whole-array numpy: no loop over vertices or triangles.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

BISECTIONS = 16
"""Halvings of the cell edge's bracket (log scale, e-fold width ln(2e6) = 14.5) in
`decimate`: the cell found is within 14.5 / 2**16, about 0.02 %, of the finest that fits."""


class Mesh(NamedTuple):
    """A triangle mesh: ``vertices`` (V, 3) m, ``triangles`` (T, 3) indices into them."""

    vertices: FloatArray
    triangles: IntArray


class Decimated(NamedTuple):
    """A mesh after `decimate`: the mesh and the grid cell edge used (m; 0 when the
    original already met the budget and is returned as it was)."""

    mesh: Mesh
    cell: float


def _compact(vertices: FloatArray, triangles: IntArray) -> Mesh:
    """The mesh without vertices no triangle uses (indices renumbered, order kept)."""
    used, inverse = np.unique(triangles, return_inverse=True)
    return Mesh(vertices[used], inverse.reshape(-1, 3).astype(np.int64))


def _merge(vertices: FloatArray, triangles: IntArray, cell: float) -> tuple[FloatArray, IntArray]:
    """The cells' mean vertices and the surviving triangles on them, unused means kept."""
    keys = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
    span = keys.max(axis=0) + 1
    flat = keys[:, 0] + span[0] * (keys[:, 1] + span[1] * keys[:, 2])
    _, member = np.unique(flat, return_inverse=True)
    member = member.reshape(-1)
    counts = np.bincount(member).astype(np.float64)
    means = np.stack(
        [np.bincount(member, weights=vertices[:, c]) / counts for c in range(3)], axis=1
    )
    merged = member[triangles]
    alive = (
        (merged[:, 0] != merged[:, 1])
        & (merged[:, 1] != merged[:, 2])
        & (merged[:, 0] != merged[:, 2])
    )
    merged = merged[alive]
    ordered = np.sort(merged, axis=1)
    size = int(counts.size)
    if size < 2_000_000:  # size**3 fits an int64: one key per vertex set, a fast 1-D unique
        key = (ordered[:, 0] * size + ordered[:, 1]) * size + ordered[:, 2]
        _, first = np.unique(key, return_index=True)
    else:
        _, first = np.unique(ordered, axis=0, return_index=True)
    return means, merged[np.sort(first)]


def cluster(mesh: Mesh, cell: float) -> Mesh:
    """``mesh`` with its vertices merged per grid cell of edge ``cell`` (m, > 0): see the
    module docstring. The triangles keep their orientation (the first of a repeated set)."""
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    triangles = np.asarray(mesh.triangles, dtype=np.int64)
    if vertices.shape[0] == 0 or triangles.shape[0] == 0:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    means, kept = _merge(vertices, triangles, cell)
    if kept.shape[0] == 0:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64))
    return _compact(means, kept)


def decimate(mesh: Mesh, budget: int) -> Decimated:
    """``mesh`` with at most ``budget`` triangles (>= 1): itself if it has no more, else the
    `cluster` of the smallest cell edge (to `BISECTIONS` halvings, log scale, between 1e-6
    of the bounding box's diagonal and twice the diagonal, one cell) that meets the budget."""
    triangles = np.asarray(mesh.triangles, dtype=np.int64)
    if triangles.shape[0] <= budget:
        return Decimated(Mesh(np.asarray(mesh.vertices, np.float64), triangles), 0.0)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    diagonal = float(np.linalg.norm(np.ptp(vertices, axis=0)))
    if not diagonal > 0.0:
        return Decimated(Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int64)), 0.0)
    lo, hi = np.log(1e-6 * diagonal), np.log(2.0 * diagonal)  # hi: one cell, no triangle
    for _ in range(BISECTIONS):  # counts only; the mesh is built once, at the end
        mid = 0.5 * (lo + hi)
        if _merge(vertices, triangles, float(np.exp(mid)))[1].shape[0] <= budget:
            hi = mid
        else:
            lo = mid
    cell = float(np.exp(hi))
    return Decimated(cluster(mesh, cell), cell)
