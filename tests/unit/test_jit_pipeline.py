"""shockenv's cached kernels compile without LLVM's loop vectorizer, and only they (shockenv._jit)."""

import re

import numba
import numpy as np
import pytest
from numba.core import config

from shockenv._jit import NJIT, NJIT_UNCACHED

#: packed double-precision arithmetic (SSE or AVX spelling): what vectorised loops are made of
PACKED = re.compile(r"\bv?(?:mul|add|fmadd\w*)pd\b")


def _axpy(a, x, y):
    for i in range(x.shape[0]):
        y[i] += a * x[i]


def _packed_ops(dispatcher) -> int:
    x, y = np.arange(64.0), np.ones(64)
    dispatcher(2.0, x, y)
    np.testing.assert_array_equal(y, 1.0 + 2.0 * np.arange(64.0))
    (sig,) = dispatcher.signatures
    return len(PACKED.findall(dispatcher.inspect_asm(sig)))


def test_a_shockenv_kernel_compiles_its_loops_scalar():
    before = config.LOOP_VECTORIZE
    assert _packed_ops(numba.njit(**dict(NJIT, cache=False))(_axpy)) == 0
    assert config.LOOP_VECTORIZE == before  # set only while the kernel compiled


def test_other_numba_code_keeps_the_vectorizer():
    if not config.LOOP_VECTORIZE:
        pytest.skip("NUMBA_LOOP_VECTORIZE=0 in this process: no vectorizer to keep")
    assert _packed_ops(numba.njit(error_model="numpy")(_axpy)) > 0
    # the kernels that take compiled functions (never cached: the rig's) keep numba's pipeline
    assert _packed_ops(numba.njit(**NJIT_UNCACHED)(_axpy)) > 0


def test_a_function_taking_kernel_compiled_inside_a_kernel_takes_its_setting():
    inner = numba.njit(**NJIT_UNCACHED)(_axpy)

    def outer(a, x, y):
        inner(a, x, y)

    outer = numba.njit(**dict(NJIT, cache=False))(outer)
    x, y = np.arange(64.0), np.ones(64)
    outer(2.0, x, y)  # compiles inner inside outer's compile, as the env's ROS2 steps are
    (sig,) = inner.signatures
    assert len(PACKED.findall(inner.inspect_asm(sig))) == 0
    assert len(PACKED.findall(outer.inspect_asm(outer.signatures[0]))) == 0
