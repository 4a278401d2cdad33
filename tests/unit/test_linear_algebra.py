"""The fast solver's LU factorisation and solve (``shockenv.solvers.fast``).

The models' state counts (4, 5, 8, 9, 12, 13) have kernels compiled for their size, whose loops
unroll; every other size runs the same code with the size read at run time. Both must solve the
system, and the sized kernels must give the bytes of the general one (the physics' recorded
runs, tests/physics/test_mount.py, rely on it).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shockenv.solvers import fast

SIZED = (4, 5, 8, 9, 12, 13)


def _system(n: int, seed: int, density: float) -> tuple[np.ndarray, np.ndarray]:
    """A sparse-ish matrix like ``I - gamma h J`` (dominant entries anywhere, so pivoting acts)
    and a right-hand side."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n)) * (rng.random((n, n)) < density)
    a += np.diag(rng.uniform(0.5, 2.0, n))
    a[rng.integers(n), :] *= 1e4  # a stiff row: its entries outweigh the diagonal below them
    return a, rng.normal(size=n)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 14), seed=st.integers(0, 2**31), density=st.floats(0.1, 1.0))
def test_the_factors_solve_the_system(n, seed, density):
    a, b = _system(n, seed, density)
    lu, piv, x = a.copy(), np.zeros(n, dtype=np.int64), b.copy()
    assert fast.lu_factor(lu, piv) == fast.OK
    fast.lu_solve(lu, piv, x)
    want = np.linalg.solve(a, b)
    assert np.allclose(x, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


@settings(max_examples=40, deadline=None)
@given(n=st.sampled_from(SIZED), seed=st.integers(0, 2**31), density=st.floats(0.1, 1.0))
def test_the_sized_kernels_give_the_general_kernels_bytes(n, seed, density):
    a, b = _system(n, seed, density)
    sized, general = a.copy(), a.copy()
    piv_s, piv_g = np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64)
    assert fast.lu_factor(sized, piv_s) == fast._factor(general, piv_g, n) == fast.OK
    assert np.array_equal(piv_s, piv_g) and sized.tobytes() == general.tobytes()
    x_s, x_g = b.copy(), b.copy()
    fast.lu_solve(sized, piv_s, x_s)
    fast._solve(general, piv_g, x_g, n)
    assert x_s.tobytes() == x_g.tobytes()


@pytest.mark.parametrize("n", [3, *SIZED])
def test_a_singular_matrix_is_reported(n):
    a, _ = _system(n, 0, 0.5)
    a[:, n // 2] = 0.0  # a zero column: no pivot for it
    assert fast.lu_factor(a, np.zeros(n, dtype=np.int64)) == fast.SINGULAR
