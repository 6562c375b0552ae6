"""The 4-4-...-4-5 knot spline as an affine map of the knots, its exact objectives and extremes."""
