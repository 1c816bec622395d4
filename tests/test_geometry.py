"""anigeo._geometry: the one 2-D cross product, against numpy's."""

import numpy as np

from anigeo._geometry import cross, orient


def test_cross_and_orient_match_numpy():
    rng = np.random.default_rng(0)
    a, b, c = rng.normal(size=(3, 50, 2))
    np.testing.assert_allclose(
        cross(a, b), np.cross(np.pad(a, ((0, 0), (0, 1))), np.pad(b, ((0, 0), (0, 1))))[:, 2]
    )
    np.testing.assert_allclose(orient(a, b, c), np.linalg.det(np.stack([b - a, c - a], axis=1)))
    # Counter-clockwise in the (x0, x1) plane is positive; collinear is zero.
    assert orient([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]) > 0
    assert orient([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]) == 0
