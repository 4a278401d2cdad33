"""Many arrays in two buffers, so that a compiled call takes three arguments instead of dozens.

numba's dispatcher types and unboxes every array argument of every call, about 80 ns each on
this machine: the single env's control step passed 41 arrays, 4-5 µs of its ~55 µs. ``pack``
copies the arrays into one float64 and one int64 buffer, back to back, and returns views of
the buffers in the arrays' shapes, which the Python side keeps using in their place; compiled
code cuts the same views out of the buffers by the array's row in the layout table
(``view1``, ``view2``, ``view3``). A view is C-contiguous either way, so the kernels it is
passed to are the same compiled code as for a separate array.

The views share the buffers only while nobody rebinds them: a pickled or deep-copied view is
an array of its own, so whoever packs must pack again after unpickling (``SimCore``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import carray, njit, types
from numba.extending import intrinsic

from .._jit import NJIT

__all__ = ["Packed", "pack", "view1", "view2", "view3"]

#: layout columns: offset in the array's buffer, number of axes, then the shape (unused axes 1)
L_OFFSET, L_NDIM, L_SHAPE = 0, 1, 2
_MAX_NDIM = 3


@dataclass(frozen=True)
class Packed:
    """The buffers and where each packed array lies in its buffer (row ``k`` for array ``k``)."""

    f64: np.ndarray
    i64: np.ndarray
    layout: np.ndarray  # (arrays, 2 + 3) int64: offset, axes, shape

    @property
    def args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The three arguments a compiled call takes for all packed arrays."""
        return self.f64, self.i64, self.layout


def pack(arrays: Sequence[np.ndarray]) -> tuple[Packed, list[np.ndarray]]:
    """Copy ``arrays`` (float64 or int64, 1-3 axes) into two buffers; the buffers with their
    layout, and a view of the buffers for each array (equal to it, in its shape)."""
    sizes = {np.dtype(np.float64): 0, np.dtype(np.int64): 0}
    layout = np.ones((len(arrays), L_SHAPE + _MAX_NDIM), dtype=np.int64)
    for k, a in enumerate(arrays):
        if not isinstance(a, np.ndarray) or a.dtype not in sizes or not 1 <= a.ndim <= _MAX_NDIM:
            kind = f"{a.dtype} array of {a.ndim} axes" if isinstance(a, np.ndarray) else type(a).__name__
            raise ValueError(f"arrays[{k}] is a {kind}: only float64 and int64 arrays of 1-3 axes pack")
        layout[k, L_OFFSET], layout[k, L_NDIM] = sizes[a.dtype], a.ndim
        layout[k, L_SHAPE:L_SHAPE + a.ndim] = a.shape
        sizes[a.dtype] += a.size
    buffers = {dtype: np.empty(size, dtype=dtype) for dtype, size in sizes.items()}
    views = []
    for k, a in enumerate(arrays):
        start = layout[k, L_OFFSET]
        view = buffers[a.dtype][start:start + a.size].reshape(a.shape)
        view[...] = a
        views.append(view)
    packed = Packed(buffers[np.dtype(np.float64)], buffers[np.dtype(np.int64)], layout)
    return packed, views


@intrinsic
def _address(typingctx, buf, offset):
    """A pointer to element ``offset`` of the 1-D array ``buf`` (for ``numba.carray``)."""
    def codegen(context, builder, signature, args):
        array = context.make_array(signature.args[0])(context, builder, args[0])
        return builder.gep(array.data, [args[1]])
    return types.CPointer(buf.dtype)(buf, offset), codegen


@njit(inline="always", **NJIT)
def _check(layout: np.ndarray, k: int, ndim: int) -> None:
    if layout[k, L_NDIM] != ndim:
        raise ValueError("a packed array was read with the wrong number of axes")


# The views are numba.carray's over the buffer's memory: no reference count to keep (the caller
# holds the buffers for the call), about 5 ns each where slice and reshape took ~25-100 ns.
@njit(inline="always", **NJIT)
def view1(buf: np.ndarray, layout: np.ndarray, k: int) -> np.ndarray:
    """Packed array ``k`` (1 axis) as a view of ``buf``, its dtype's buffer, valid while ``buf`` lives."""
    _check(layout, k, 1)
    return carray(_address(buf, layout[k, L_OFFSET]), layout[k, L_SHAPE])


@njit(inline="always", **NJIT)
def view2(buf: np.ndarray, layout: np.ndarray, k: int) -> np.ndarray:
    """Packed array ``k`` (2 axes) as a view of ``buf``, valid while ``buf`` lives."""
    _check(layout, k, 2)
    return carray(_address(buf, layout[k, L_OFFSET]), (layout[k, L_SHAPE], layout[k, L_SHAPE + 1]))


@njit(inline="always", **NJIT)
def view3(buf: np.ndarray, layout: np.ndarray, k: int) -> np.ndarray:
    """Packed array ``k`` (3 axes) as a view of ``buf``, valid while ``buf`` lives."""
    _check(layout, k, 3)
    return carray(_address(buf, layout[k, L_OFFSET]),
                  (layout[k, L_SHAPE], layout[k, L_SHAPE + 1], layout[k, L_SHAPE + 2]))
