"""Views of a flat buffer inside the compiled kernels, without numba's reshape helper.

``view(buf, at, shape)`` is the C-contiguous array of ``shape`` on a 1-d C buffer from element
``at`` (unchecked: the caller keeps it inside ``buf``); ``cut``/``cut1`` return such a view and
the offset after it, so a sequence of arrays is laid out by cutting one after the other.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import types
from numba.core import cgutils
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array


@intrinsic
def view(typingctx: object, buf: types.Type, at: types.Type, shape: types.Type) -> object:
    """The C-contiguous array of ``shape`` (a tuple of ints) on ``buf`` (1-d, C) from element
    ``at``; unchecked (the caller keeps it inside ``buf``). Unlike a slice and ``reshape`` it
    calls no helper."""
    if not (isinstance(buf, types.Array) and buf.ndim == 1 and buf.layout == "C"
            and isinstance(at, types.Integer) and isinstance(shape, types.UniTuple)
            and isinstance(shape.dtype, types.Integer)):
        return None
    out_type = types.Array(buf.dtype, shape.count, "C")

    def codegen(context, builder, signature, args):
        src = make_array(signature.args[0])(context, builder, args[0])
        intp = context.get_value_type(types.intp)
        dims = [builder.sext(d, intp) if d.type.width < intp.width else d
                for d in cgutils.unpack_tuple(builder, args[2])]
        itemsize = context.get_abi_sizeof(context.get_data_type(buf.dtype))
        strides, step = [], intp(itemsize)
        for d in reversed(dims):
            strides.insert(0, step)
            step = builder.mul(step, d)
        offset = context.cast(builder, args[1], signature.args[1], types.intp)
        out = make_array(out_type)(context, builder)
        populate_array(out, data=builder.gep(src.data, [offset]), shape=dims, strides=strides,
                       itemsize=src.itemsize, meminfo=src.meminfo)
        return impl_ret_borrowed(context, builder, out_type, out._getvalue())

    return out_type(buf, at, shape), codegen


@numba.njit(inline="always")
def cut(buf: np.ndarray, at: int, rows: int, cols: int) -> tuple[np.ndarray, int]:
    """The (rows, cols) view of ``buf`` from offset ``at``, and the offset after it."""
    return view(buf, at, (rows, cols)), at + rows * cols


@numba.njit(inline="always")
def cut1(buf: np.ndarray, at: int, size: int) -> tuple[np.ndarray, int]:
    """The (size,) view of ``buf`` from offset ``at``, and the offset after it."""
    return view(buf, at, (size,)), at + size
