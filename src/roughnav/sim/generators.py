"""numpy Generators handed to compiled code by address, for a loop that draws from many of them
on every call: :func:`addresses` (Python, once per Generator) and :func:`generator_at`
(compiled).

numba draws from a ``numpy.random.Generator`` with numpy's own algorithms (the same numbers, and
the Generator's state advances alike), but unboxing one on every call costs about 8 us: it looks
up the bit generator's ctypes interface and casts its function pointers each time. The batched
env draws from N Generators per step, so it reads those addresses once (:func:`addresses`, a
row of a ``uintp`` table) and rebuilds numba's Generator value from a row inside the compiled
loop (:func:`generator_at`), which costs nothing.

The table's rows point into the bit generators' memory: the caller must keep each Generator alive
while its row is used, rebuild a row when it replaces a Generator, and rebuild the whole table in
a copy or an unpickled object (addresses belong to one process).
"""

from __future__ import annotations

import ctypes
from typing import Any

import numpy as np
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

#: numba's fields of a bit generator, in the order of a table row
_FIELDS = ("state_address", "state", "fnptr_next_uint64", "fnptr_next_uint32",
           "fnptr_next_double", "bit_generator")
N_FIELDS = len(_FIELDS)


def addresses(rng: np.random.Generator) -> np.ndarray:
    """The row of ``rng`` (uintp, :data:`N_FIELDS`): what numba reads from its bit generator's
    ctypes interface when it unboxes the Generator."""
    c = rng.bit_generator.ctypes

    def address(pointer: Any) -> int:
        return ctypes.cast(pointer, ctypes.c_void_p).value or 0

    return np.array([c.state_address, c.state.value, address(c.next_uint64),
                     address(c.next_uint32), address(c.next_double), c.bit_generator.value],
                    dtype=np.uintp)


@intrinsic
def generator_at(typingctx: Any, table: Any, i: Any) -> Any:
    """The Generator of row ``i`` of ``table`` (uintp (N, :data:`N_FIELDS`), rows made by
    :func:`addresses`), as numba's ``np.random.Generator`` value: ``.random()``,
    ``.standard_normal()`` ... draw from (and advance) that Generator. Call it from
    ``@numba.njit`` code only, on a row that holds a live Generator's addresses."""
    if not (isinstance(table, types.Array) and table.ndim == 2 and table.layout == "C"
            and table.dtype == types.uintp and isinstance(i, types.Integer)):
        return None
    generator = types.NumPyRandomGeneratorType("generator")
    bit_generator = types.NumPyRandomBitGeneratorType("bit_generator")

    def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
        rows = context.make_array(table)(context, builder, args[0])
        index = context.cast(builder, args[1], i, types.intp)
        row = cgutils.get_item_pointer(context, builder, table, rows,
                                       [index, context.get_constant(types.intp, 0)])
        bits = cgutils.create_struct_proxy(bit_generator)(context, builder)
        for k, name in enumerate(_FIELDS):
            setattr(bits, name, builder.load(cgutils.gep(builder, row, k)))
        value = cgutils.create_struct_proxy(generator)(context, builder)
        value.bit_generator = bits._getvalue()  # parent and owner slot empty: nothing counted
        return value._getvalue()

    return generator(table, i), codegen
