"""Arrays without reference counts for a compiled hot loop: borrowed views (:func:`borrow`) and
scratch buffers on the stack (:func:`scratch`).

numba counts the references of every array it gets from Python or allocates: each time a record
of arrays (a :class:`~roughnav.sim.records.WorldRecord`, :class:`~roughnav.sim.records.Sensing`,
...) is bound to a variable of a kernel or passed on, every array in it is counted up and later
down, with atomic (``lock``-prefixed) instructions. LLVM's reference-count pruning removes few of
them in code as branchy as the controller's step, so they cost about a third of a decision
(measured: 0.75 us per decision of the bare kernels, 0.51 us with borrowed views, the same
results bit for bit). A view whose owner slot (``meminfo``) is empty is not counted, which is
what numba itself does for its ephemeral views; :func:`borrow` makes such views.

Use it at the top of a compiled function, on the arguments: the caller (Python) owns the arrays
and keeps them alive for the call. A borrowed view must never outlive the call: do not return
it, store it, or box it back to Python.

A small buffer a kernel fills and reads within one call (the sonar cones' directions) costs a
heap allocation and its release per call with ``np.empty``; :func:`scratch` puts it on the
stack of the compiled function instead, under the same rule: it must not outlive the call.
"""

from __future__ import annotations

from typing import Any

from numba import types
from numba.core import cgutils
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array


def _borrowed(context: Any, builder: Any, ty: Any, value: Any) -> Any:
    if isinstance(ty, types.Array):
        src = make_array(ty)(context, builder, value=value)
        view = make_array(ty)(context, builder)
        populate_array(view, data=src.data, shape=src.shape, strides=src.strides,
                       itemsize=src.itemsize, meminfo=None)
        return view._getvalue()
    if isinstance(ty, types.BaseTuple):  # NamedTuples too: each field borrowed
        fields = [_borrowed(context, builder, t, builder.extract_value(value, i))
                  for i, t in enumerate(ty.types)]  # type: ignore[attr-defined]  # (numba's tuple types all define .types; its stub of the base does not)
        return context.make_tuple(builder, ty, fields)
    return value


@intrinsic
def borrow(typingctx: Any, value: Any) -> Any:
    """``value`` with every array in it (an array, or a tuple / NamedTuple of arrays and scalars,
    nested) replaced by a view of the same data, type and shape that is not reference-counted.
    Other values are returned as they are. Call it from ``@numba.njit`` code only."""

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        return _borrowed(context, builder, signature.args[0], args[0])

    return value(value), codegen


@intrinsic
def scratch(typingctx: Any, rows: Any, cols: Any) -> Any:
    """An uninitialised C-contiguous float64 array of shape (``rows``, ``cols``), both constants
    (literal integers or module-level integer constants), on the stack of the compiled function
    that calls it: no allocation, no reference count. It lives until that function returns (a
    call in a loop reuses the same memory): never return, store or box it. Call it from
    ``@numba.njit`` code only."""
    if not (isinstance(rows, types.IntegerLiteral) and isinstance(cols, types.IntegerLiteral)):
        return None  # numba then reports that no signature matched
    n, m = rows.literal_value, cols.literal_value
    array_type = types.Array(types.float64, 2, "C")

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        data = cgutils.alloca_once(builder, context.get_data_type(types.float64), size=n * m)
        itemsize = context.get_abi_sizeof(context.get_data_type(types.float64))

        def intp(v: int) -> Any:
            return context.get_constant(types.intp, v)

        view = make_array(array_type)(context, builder)
        populate_array(view, data=data, shape=cgutils.pack_array(builder, [intp(n), intp(m)]),
                       strides=cgutils.pack_array(builder, [intp(m * itemsize), intp(itemsize)]),
                       itemsize=intp(itemsize), meminfo=None)
        return view._getvalue()

    return array_type(rows, cols), codegen
