import numpy as np
import pytest

from packings import compatibility_matrix
from packings.geometry import minimum_image


def _lengths(pos, box, i, j):
    d = minimum_image(pos[j] - pos[i], box)
    return np.linalg.norm(d, axis=1)


def test_C_is_the_derivative_of_bond_lengths():
    """delta l = C delta r to first order: the finite difference error is O(h^2)."""
    rng = np.random.default_rng(1)
    box = np.array([7.0, 5.0])
    pos = rng.uniform(0, 1, (12, 2)) * box
    i, j = np.triu_indices(12, 1)
    C = compatibility_matrix(pos, box, i, j)
    assert C.shape == (len(i), 24)
    assert np.all(np.diff(C.indptr) == 4)
    dr = rng.normal(size=(12, 2))
    for h in (1e-4, 1e-5):
        fd = (_lengths(pos + h * dr, box, i, j) - _lengths(pos - h * dr, box, i, j)) / (2 * h)
        # central difference error ~ h^2 |dr|^3 / l^2; l >= ~0.01 here
        l_min = _lengths(pos, box, i, j).min()
        assert np.allclose(C @ dr.ravel(), fd, atol=10 * h**2 * 8 / l_min**2)


def test_com_rows_and_particle_subset():
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    box = np.array([np.inf, np.inf])
    C = compatibility_matrix(pos, box, [0, 0], [1, 2], particles=[0, 1, 2], com_rows=True)
    dense = C.toarray()
    assert np.allclose(dense[-2], [1, 0, 1, 0, 1, 0])
    assert np.allclose(dense[-1], [0, 1, 0, 1, 0, 1])
    # uniform translations are in the kernel of the bond rows
    assert np.allclose(dense[:2] @ np.tile([1.0, 0.0], 3), 0)
    with pytest.raises(ValueError, match="carries no degrees of freedom"):
        compatibility_matrix(pos, box, [0], [2], particles=[0, 1])
