"""The fast solver's LU factorisation and solve (``shockenv.solvers.fast``), and the
factorisation of the iteration matrix ``W = I - gamma h J`` (unpivoted while its pivots stay near
their diagonal entries, else pivoted).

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


# --- the iteration matrix: unpivoted while it is safe ----------------------------------------------

def _factor_w(jac: np.ndarray, gh: float) -> tuple[int, np.ndarray, np.ndarray]:
    n = jac.shape[0]
    w, piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
    return fast.factor_iteration_matrix(jac, gh, w, piv), w, piv


def _solved(w: np.ndarray, piv: np.ndarray, b: np.ndarray) -> np.ndarray:
    x = b.copy()
    fast.lu_solve(w, piv, x)
    return x


@settings(max_examples=80, deadline=None)
@given(n=st.integers(1, 14), seed=st.integers(0, 2**31), density=st.floats(0.1, 1.0),
       gh=st.floats(1e-8, 1e-2))
def test_the_iteration_matrix_factors_solve_its_system_on_either_path(n, seed, density, gh):
    """Whatever path the factorisation takes (a stiff row makes some need pivoting), the factors
    solve ``(I - gh J) x = b``."""
    a, b = _system(n, seed, density)
    jac = a * 1e3
    st_, w, piv = _factor_w(jac, gh)
    assert st_ == fast.OK
    want = np.linalg.solve(np.eye(n) - gh * jac, b)
    assert np.allclose(_solved(w, piv, b), want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_a_zero_diagonal_entry_takes_the_pivoted_path():
    """``W = [[0, 1], [1, 0]]``: no unpivoted elimination exists; the rows are exchanged."""
    gh = 1e-3
    jac = np.array([[1.0 / gh, -1.0 / gh], [-1.0 / gh, 1.0 / gh]])  # I - gh J = [[0, 1], [1, 0]]
    st_, w, piv = _factor_w(jac, gh)
    assert st_ == fast.OK and piv[0] == 1
    assert np.allclose(_solved(w, piv, np.array([2.0, 3.0])), [3.0, 2.0])


def test_a_small_pivot_of_an_unsafe_order_takes_the_pivoted_path():
    """``[[eps, 1], [1, 1]]`` eliminated in its own order leaves a pivot 1 - 1/eps, far beyond
    its diagonal entry 1: the factorisation pivots instead, and the solution is accurate."""
    eps, gh = 1e-12, 1.0
    w_want = np.array([[eps, 1.0], [1.0, 1.0]])
    jac = (np.eye(2) - w_want) / gh
    st_, w, piv = _factor_w(jac, gh)
    assert st_ == fast.OK and piv[0] == 1
    b = np.array([1.0, 2.0])
    assert np.allclose(_solved(w, piv, b), np.linalg.solve(w_want, b), rtol=1e-12)


@pytest.mark.parametrize("n", [3, *SIZED])
def test_a_singular_iteration_matrix_is_reported(n):
    a, _ = _system(n, 0, 0.5)
    a[:, n // 2] = 0.0
    a[n // 2, n // 2] = 1.0  # W's column n // 2 is then zero: singular on either path
    assert _factor_w(a, 1.0)[0] == fast.SINGULAR


@settings(max_examples=40, deadline=None)
@given(n=st.sampled_from(SIZED), seed=st.integers(0, 2**31), gh=st.floats(1e-8, 1e-3))
def test_the_sized_iteration_matrix_kernels_give_the_general_kernels_bytes(n, seed, gh):
    rng = np.random.default_rng(seed)
    jac = rng.normal(size=(n, n)) * 1e2
    sized_w, sized_piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
    general_w, general_piv = np.zeros((n, n)), np.zeros(n, dtype=np.int64)
    assert fast._unpivoted_w(jac, gh, sized_w, sized_piv) == fast._factor_w(jac, gh, general_w, general_piv, n)
    assert sized_w.tobytes() == general_w.tobytes() and np.array_equal(sized_piv, general_piv)


@pytest.mark.parametrize("fidelity", ["full", "reduced"])
def test_the_models_iteration_matrices_take_the_unpivoted_path_and_solve_to_rounding(fidelity):
    """Along an episode on a rough road with random valve commands, the quarter car's ``W`` at
    steps of 1e-6 to 1e-3 s is factorised without pivoting (else the fast path would be dead
    code) and its solves agree with LAPACK's to rounding, measured in the states' own scales."""
    import gymnasium as gym

    from shockenv.damper import Damper
    from shockenv.envs import kernel as kn
    from shockenv.vehicle import quarter_car as qc

    env = gym.make("MonoShock-v0", fidelity=fidelity,
                   overrides=["road.classes=[D]", "road.class_weights=[1.0]", "road.speed_range_mps=[25,30]"])
    env.reset(seed=3)
    core = env.unwrapped._core
    n = core.n_states
    rhs = qc.car_rhs_full if fidelity == "full" else qc.car_rhs_reduced
    scales = np.concatenate([kn.CAR_STATE_SCALES, Damper(core.config.damper, fidelity).state_scales])
    u, f, jac = np.zeros(4), np.zeros(n), np.zeros((n, n))
    rng = np.random.default_rng(0)
    for _ in range(150):
        env.step(env.action_space.sample())
        kn._command(core.cs[0], core.cmd_map, u)
        assert rhs(core.ys[0].copy(), core.roads[0][0, :2].copy(), core.p, u, f, jac, True) == fast.OK
        for h in (1e-6, 2.5e-4, 1e-3):
            gh = fast.GAMMA * h
            st_, w, piv = _factor_w(jac, gh)
            assert st_ == fast.OK and np.array_equal(piv, np.arange(n))
            b = rng.normal(size=n) / scales
            want = np.linalg.solve(np.eye(n) - gh * jac, b)
            assert np.max(np.abs(_solved(w, piv, b) - want) / scales) <= 1e-12 * np.max(np.abs(want) / scales)
