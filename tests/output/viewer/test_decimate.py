"""Vertex clustering keeps a mesh where it was: every kept vertex is the mean of original
vertices of one grid cell, so within the cell's diagonal of them; the budget is met; and
what is already within budget is left as it was."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from jerkplan.output.viewer.decimate import Mesh, cluster, decimate

DIAGONAL = float(np.sqrt(3.0))
"""A cell's diagonal in cell edges: the farthest two points of one cell can be."""
ROUND = 1e-12
"""m: the means' round-off on these ~1 m meshes (~1e-16 m) with room."""


def _sphere(rings: int, segments: int, rng: np.random.Generator) -> Mesh:
    """A unit UV sphere, its vertices jittered along the surface (they stay on it)."""
    theta = np.linspace(0.0, np.pi, rings + 1)[1:-1]
    phi = 2.0 * np.pi * np.arange(segments) / segments
    t, p = np.meshgrid(theta, phi, indexing="ij")
    t = t + rng.uniform(-0.2, 0.2, t.shape) * np.pi / rings
    p = p + rng.uniform(-0.2, 0.2, p.shape) * 2.0 * np.pi / segments
    ring = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1).reshape(-1, 3)
    vertices = np.concatenate([[[0.0, 0.0, 1.0]], ring, [[0.0, 0.0, -1.0]]])
    k = lambda i, j: 1 + (i * segments + j % segments)  # noqa: E731
    tris: list[tuple[int, int, int]] = []
    for j in range(segments):
        tris.append((0, k(0, j), k(0, j + 1)))
        tris.append((len(vertices) - 1, k(rings - 2, j + 1), k(rings - 2, j)))
        for i in range(rings - 2):
            tris += [
                (k(i, j), k(i + 1, j), k(i + 1, j + 1)),
                (k(i, j), k(i + 1, j + 1), k(i, j + 1)),
            ]
    return Mesh(vertices, np.array(tris, dtype=np.int64))


def _valid(mesh: Mesh) -> None:
    """Indices in range, every vertex used, no triangle with a repeated corner."""
    t = mesh.triangles
    assert t.min() >= 0 and t.max() < mesh.vertices.shape[0]
    assert np.unique(t).size == mesh.vertices.shape[0]
    assert np.all((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2]))


def _near(points: NDArray[np.float64], to: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each of ``points``' distance to the nearest of ``to`` (m)."""
    return np.asarray(cKDTree(to).query(points)[0])


@pytest.mark.parametrize("seed", range(5))
def test_every_kept_vertex_is_within_a_cell_diagonal_of_the_original(seed: int) -> None:
    rng = np.random.default_rng(seed)
    mesh = _sphere(int(rng.integers(30, 60)), int(rng.integers(40, 80)), rng)
    cell = float(rng.uniform(0.05, 0.3))
    out = cluster(mesh, cell)
    _valid(out)
    assert out.triangles.shape[0] < mesh.triangles.shape[0]
    assert _near(out.vertices, mesh.vertices).max() <= DIAGONAL * cell + ROUND
    # the original lies on the unit sphere, so every kept vertex is that close to it too
    radius = np.linalg.norm(out.vertices, axis=1)
    assert np.abs(radius - 1.0).max() <= DIAGONAL * cell + ROUND
    # and every original vertex has a kept vertex nearby (its cell's, or a neighbour's
    # where its cell's triangles all collapsed): two diagonals, observed about one
    assert _near(mesh.vertices, out.vertices).max() <= 2.0 * DIAGONAL * cell


@pytest.mark.parametrize("budget", [50, 400, 2000])
def test_the_budget_is_met_and_used(budget: int) -> None:
    mesh = _sphere(50, 70, np.random.default_rng(7))
    out = decimate(mesh, budget)
    _valid(out.mesh)
    assert 0 < out.mesh.triangles.shape[0] <= budget
    assert cluster(mesh, out.cell).triangles.shape == out.mesh.triangles.shape
    # and the budget is used: on a smooth surface the count falls nearly continuously with
    # the cell, so the finest cell that fits keeps close to the budget
    assert out.mesh.triangles.shape[0] >= 0.8 * budget
    assert _near(out.mesh.vertices, mesh.vertices).max() <= DIAGONAL * out.cell + ROUND


def test_a_mesh_within_budget_is_kept_as_it_is() -> None:
    mesh = _sphere(10, 12, np.random.default_rng(3))
    out = decimate(mesh, mesh.triangles.shape[0])
    assert out.cell == 0.0
    np.testing.assert_array_equal(out.mesh.vertices, mesh.vertices)
    np.testing.assert_array_equal(out.mesh.triangles, mesh.triangles)


def test_two_triangles_in_one_cell_vanish_and_a_square_of_cells_keeps_its_shape() -> None:
    """By hand: a unit square as two triangles, in one cell of edge 2, collapses to nothing;
    a 2 x 2 grid of unit squares (3 x 3 vertices, 8 triangles) with cells of edge 1.5
    (from its corner: cells [0, 1.5) and [1.5, 3) a side) keeps the corner cells' means
    (0.5, 0.5), (2, 0.5), (0.5, 2), (2, 2) and two triangles, the square between them."""
    square = Mesh(
        np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), np.array([[0, 1, 2], [0, 2, 3]])
    )
    assert cluster(square, 2.0).triangles.shape == (0, 3)
    xy = np.array([[x, y, 0.0] for y in range(3) for x in range(3)])
    quads = [
        (3 * y + x, 3 * y + x + 1, 3 * y + x + 4, 3 * y + x + 3) for y in range(2) for x in range(2)
    ]
    tris = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    out = cluster(Mesh(xy, tris), 1.5)
    got = sorted(map(tuple, np.round(out.vertices, 12).tolist()))
    assert got == [(0.5, 0.5, 0.0), (0.5, 2.0, 0.0), (2.0, 0.5, 0.0), (2.0, 2.0, 0.0)]
    assert out.triangles.shape == (2, 3)
    corners = out.vertices[out.triangles]
    edges = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = 0.5 * float(np.linalg.norm(edges, axis=1).sum())
    assert area == pytest.approx(1.5 * 1.5, abs=1e-12)  # the square of the four means
