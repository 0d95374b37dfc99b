"""Scratch arrays on the stack of the compiled function that makes them.

:func:`stack_buffer` is the laws' (a pointer, for ``numba.carray``; the law interface exports
it from :mod:`smigc.laws.context`). :func:`stack_array` is for kernels compiled without numba's reference counting
(``_nrt=False``, see :func:`smigc.engine.loop.fly`): there ``np.empty`` is impossible, and even
``numba.carray`` is refused, but an array whose data lives on the caller's stack and whose
memory-info pointer is null needs no reference counting at all (numba's increments and
decrements skip a null pointer, so it is also safe in ordinary code).
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.core.errors import TypingError
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

_F8_ARRAY = types.Array(types.float64, 1, "C")


def _constant_size(n, name: str) -> int:
    """The literal size of a stack scratch request, or a typing error naming the function."""
    if not isinstance(n, types.IntegerLiteral) or n.literal_value < 1:
        raise TypingError(f"{name}(n): n must be a constant positive integer")
    return n.literal_value


def _alloca_doubles(builder, size: int):
    """``size`` float64 on the stack of the function being compiled (its entry block)."""
    return cgutils.alloca_once(builder, ir.DoubleType(), size=ir.Constant(ir.IntType(64), size))


@intrinsic
def stack_buffer(typingctx, n):
    """A buffer of ``n`` float64 (a constant) on the calling function's stack, as a pointer.

    ``numba.carray(stack_buffer(54), (6, 3, 3))`` is a scratch array without the heap
    allocation (about 30 ns) that ``np.empty`` costs at every law step (the law interface
    exports it as ``smigc.laws.context.stack_buffer``). It lives until the function that
    called ``stack_buffer`` returns: never keep it in the law's state or return it. Its
    contents start undefined, as ``np.empty``'s.
    """
    size = _constant_size(n, "stack_buffer")

    def codegen(context, builder, signature, args):
        return _alloca_doubles(builder, size)

    return types.CPointer(types.float64)(n), codegen


@intrinsic
def stack_array(typingctx, n):
    """A float64 array of ``n`` elements (a compile-time constant) on the calling function's stack.

    Its contents start undefined, as ``np.empty``'s. It lives until the function that called
    ``stack_array`` returns: never return it, store it, or keep a view of it beyond that.
    ``stack_array(16).reshape((4, 4))`` gives a 2-D one.
    """
    size = _constant_size(n, "stack_array")

    def codegen(context, builder, signature, args):
        data = _alloca_doubles(builder, size)
        ary = make_array(_F8_ARRAY)(context, builder)
        intp = context.get_value_type(types.intp)
        populate_array(
            ary,
            data=data,
            shape=[ir.Constant(intp, size)],
            strides=[ir.Constant(intp, 8)],
            itemsize=ir.Constant(intp, 8),
            meminfo=None,
        )
        return ary._getvalue()

    return _F8_ARRAY(n), codegen
