"""``_nrt.borrowed``: the same memory, shape and strides as its owner, without a meminfo."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from shockenv._nrt import borrowed


@intrinsic
def _has_meminfo(typingctx, array):
    def codegen(context, builder, signature, args):
        arr = context.make_array(signature.args[0])(context, builder, value=args[0])
        null = cgutils.get_null_value(arr.meminfo.type)
        return builder.icmp_unsigned("!=", arr.meminfo, null)

    return types.boolean(array), codegen


@njit
def _meminfo_of(a):
    return _has_meminfo(a), _has_meminfo(borrowed(a)), _has_meminfo(borrowed(a)[0])


@njit
def _scale_rows(a, factor):
    """Multiply each row of ``a`` by ``factor`` through views of the borrowed array; return its sum
    as read through them."""
    b = borrowed(a)
    total = 0.0
    for i in range(b.shape[0]):
        row = b[i]
        row *= factor
        total += row.sum()
    return total, b.shape, b.strides


def test_a_borrowed_array_has_no_meminfo_and_neither_have_its_views() -> None:
    assert _meminfo_of(np.zeros((3, 2))) == (True, False, False)


@settings(max_examples=40, deadline=None)
@given(rows=st.integers(1, 6), cols=st.integers(1, 5), step=st.integers(1, 3), transpose=st.booleans(),
       factor=st.floats(-3.0, 3.0, allow_nan=False))
def test_borrowed_views_read_and_write_the_owners_memory(rows: int, cols: int, step: int, transpose: bool,
                                                         factor: float) -> None:
    owner = np.arange(rows * step * cols, dtype=float).reshape(rows * step, cols)
    a = owner[::step].T if transpose else owner[::step]  # strided and non-contiguous layouts too
    expected = a * factor
    total, shape, strides = _scale_rows(a, factor)
    np.testing.assert_array_equal(a, expected)  # written in place, in the owner
    np.testing.assert_array_equal(owner[::step], expected.T if transpose else expected)
    assert total == pytest.approx(expected.sum(), rel=1e-12, abs=1e-12)
    assert shape == a.shape and strides == a.strides
