"""A software prefetch for writing, callable from the compiled loops.

``compiled._build`` writes each evaluation point's row of the operators at the row's place,
which for points visited cell by cell is a scattered place in arrays of 10⁷ values and more.
Asking for the cache lines of a row a few points before they are written overlaps the memory
traffic with the solves in between (``benchmarks/bench_mls.py --profile`` measures the pass
with and without its scattered writes).  A prefetch never faults: an address outside an array
only wastes the hint.
"""

from __future__ import annotations

from llvmlite import binding, ir
from numba.core import cgutils, types
from numba.extending import intrinsic

# LLVM names the intrinsic by its pointer type: opaque pointers ("p0") from LLVM 15 on
_NAME = "llvm.prefetch.p0" if binding.llvm_version_info[0] >= 15 else "llvm.prefetch.p0i8"


@intrinsic
def prefetch_write(typingctx, array, index):
    """Hint that ``array[index]`` (a 1D array, an integer index) will be written soon."""
    if not (
        isinstance(array, types.Array) and array.ndim == 1 and isinstance(index, types.Integer)
    ):
        return None
    sig = types.void(array, index)

    def codegen(context, builder, signature, args):
        array_type = signature.args[0]
        ary = context.make_array(array_type)(context, builder, args[0])
        ptr = cgutils.get_item_pointer(context, builder, array_type, ary, [args[1]])
        byte_ptr = ir.PointerType(ir.IntType(8))
        i32 = ir.IntType(32)
        fn = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.VoidType(), [byte_ptr, i32, i32, i32]), _NAME
        )
        # rw = 1 (a write), locality = 3 (keep in every cache level), cache type = 1 (data)
        builder.call(
            fn, [builder.bitcast(ptr, byte_ptr), ir.Constant(i32, 1), ir.Constant(i32, 3),
                 ir.Constant(i32, 1)],
        )  # fmt: skip
        return context.get_dummy_value()

    return sig, codegen
