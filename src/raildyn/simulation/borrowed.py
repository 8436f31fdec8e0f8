"""Borrowed array views for the compiled kernels: the hot path without reference counting.

Numba counts references to every array it passes or binds: a function taking arrays
increments each one's count on entry and decrements it on exit, with an atomic instruction
each, unless its optimiser proves the pair useless — which it does only in straight-line
code. The kernels' helpers branch, so every call of an element law (six arrays) cost twelve
atomic operations; on the 13-car set between power cars they were about a fifth of a
right-hand side (atomic counting switched off: 59 → 46 µs).

:func:`borrowed` gives a view of an array with no owner (null ``meminfo``): the same data,
shape and strides, whose reference counting compiles to nothing. It is valid only while the
array it was taken from is alive — in the kernels, the arrays of the kernel structure, which
the caller holds for the whole call. Never return one, store one, or keep one past the
call. Anything that is not an array is returned unchanged, so a structure's fields can be
read through it whatever their type.
"""

from __future__ import annotations

from numba.core import cgutils, types
from numba.extending import intrinsic

__all__ = ["borrowed"]


@intrinsic
def borrowed(typingctx, value):
    """An ownerless view of the array ``value`` (module docstring); other values unchanged."""
    sig = value(value)
    if not isinstance(value, types.Array):
        def identity(context, builder, signature, args):
            return args[0]
        return sig, identity

    def codegen(context, builder, signature, args):
        src = context.make_array(signature.args[0])(context, builder, value=args[0])
        out = context.make_array(signature.return_type)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(out, name, getattr(src, name))
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        return out._getvalue()
    return sig, codegen
