"""Arrays borrowed from their owner for the length of a compiled call, without numba's reference counts.

numba counts the references to every array it holds (its NRT meminfo): each row, slice or
array argument taken inside compiled code is an atomic increment and a decrement, called
through a function pointer. The solver's loops take several hundred such views per control
step or rig interval, and their counting cost about a third of the time of a kernel entered
from Python (the parallel batch and the env's arena never paid it: numba builds the arrays of
a parallel loop's body without a meminfo, and ``envs.arena`` views are ``carray`` views).
"""

from __future__ import annotations

from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def borrowed(typingctx, array):
    """``array`` without its meminfo, for a compiled kernel (``njit``) that holds it only while
    its caller, which owns it, waits: the views taken from it skip the reference counts. The
    numbers are the same bit for bit; a borrowed array must not outlive the call (returned,
    stored or captured), since nothing then keeps its memory alive."""
    def codegen(context, builder, signature, args):
        src = context.make_array(signature.args[0])(context, builder, value=args[0])
        dst = context.make_array(signature.return_type)(context, builder)
        for name in ("parent", "nitems", "itemsize", "data", "shape", "strides"):
            setattr(dst, name, getattr(src, name))
        dst.meminfo = cgutils.get_null_value(dst.meminfo.type)
        return dst._getvalue()

    return array(array), codegen
