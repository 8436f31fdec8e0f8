"""The direct CVODE backend (:mod:`raildyn.simulation.cvode_direct`) for the topology kernel.

The kernel's named data is one numba structref (:class:`raildyn.simulation.topology_kernel.
KernelStruct`): a pointer to its memory block. The descriptor handed to CVODE as
``user_data`` has the header of :mod:`~raildyn.simulation.cvode_direct` (state count, band
storage of the Jacobian, the N_Vector data offset) and, in one more slot, that pointer; the
``cfunc`` callbacks rebuild the structure from it (taking a reference for the duration of the
call) and run :func:`~raildyn.simulation.topology_kernel.rhs` and
:func:`~raildyn.simulation.topology_kernel.jacobian` on CVODE's own vectors and band
matrix — no Python between output times. The :class:`~raildyn.simulation.topology_system.
TopologySystem` keeps the structure alive while CVODE runs.
"""

from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

from . import cvode_direct as cd
from . import topology_kernel as tk

__all__ = ["callbacks", "descriptor"]

_H_STRUCT = cd._H_ZERO + 1          # header slot holding the structure's address
_DESC_LEN = cd._HEADER


@intrinsic
def _address_of(typingctx, st):
    """The address of a structref's memory block (int64)."""
    sig = types.int64(st)

    def codegen(context, builder, signature, args):
        proxy = cgutils.create_struct_proxy(signature.args[0])(context, builder, value=args[0])
        return builder.ptrtoint(proxy.meminfo, ir.IntType(64))
    return sig, codegen


@numba.njit(cache=True)
def struct_address(st):
    """Address of the memory block of ``st`` (valid while its Python proxy lives)."""
    return _address_of(st)


@intrinsic
def _from_address(typingctx, addr):
    """The kernel structure (:data:`~raildyn.simulation.topology_kernel.STRUCT_TYPE`) at an
    address from :func:`struct_address` (a new reference: released when the callback
    returns)."""
    struct_type = tk.STRUCT_TYPE
    sig = struct_type(types.int64)

    def codegen(context, builder, signature, args):
        st = cgutils.create_struct_proxy(struct_type)(context, builder)
        st.meminfo = builder.inttoptr(args[0], st.meminfo.type)
        value = st._getvalue()
        context.nrt.incref(builder, struct_type, value)
        return value
    return sig, codegen


@lru_cache(maxsize=1)
def callbacks():
    """(rhs, jac) cfuncs with CVODE's signatures for the kernel structure
    (:data:`~raildyn.simulation.topology_kernel.STRUCT_TYPE`, the one type of every
    structure); compiled once and cached on disk. Like the train kernel's
    (:func:`raildyn.simulation.cvode_direct._callbacks`) they close over the kernel sources'
    stamp only, an integer that is part of numba's cache key: numba checks a cached cfunc
    against its own file, and the stamp makes an edit of the kernel's sources recompile them.
    A kernel error returns -1 (CVODE then stops with a named failure)."""
    stamp = cd._kernel_source_stamp()

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64),
                 cache=True)
    def rhs(t, y, ydot, user_data):
        if stamp == 0:
            return -1
        d = numba.carray(cd._i64_ptr(user_data), (_DESC_LEN,))
        n = d[cd._H_NSTATES]
        D = _from_address(d[_H_STRUCT])
        zero = d[cd._H_ZERO]
        x = cd._nvector(d, y, n)
        xd = cd._nvector(d, ydot, n)
        try:
            tk.rhs(t, x, D, xd, zero, zero != 0)
        except Exception:
            return -1
        return 0

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64,
                             types.int64, types.int64, types.int64, types.int64), cache=True)
    def jac(t, y, fy, jmat, user_data, tmp1, tmp2, tmp3):
        if stamp == 0:
            return -1
        d = numba.carray(cd._i64_ptr(user_data), (_DESC_LEN,))
        if jmat != d[cd._H_JMAT]:
            return -1
        n = d[cd._H_NSTATES]
        D = _from_address(d[_H_STRUCT])
        J = numba.carray(cd._f64_ptr(d[cd._H_JDATA]), (n, d[cd._H_LDIM]))
        x = cd._nvector(d, y, n)
        try:
            tk.jacobian(t, x, D, J, d[cd._H_SMU], d[cd._H_HB])
        except Exception:
            return -1
        return 0

    return rhs, jac


def descriptor(system, keep) -> np.ndarray:
    """The int64 descriptor of a TopologySystem (header of cvode_direct, the structure's
    address); ``keep`` collects what must stay alive while CVODE runs."""
    if numba.typeof(system._kd) != tk.STRUCT_TYPE:
        raise TypeError(f"kernel structure of type {numba.typeof(system._kd)}, not the "
                        "kernel's STRUCT_TYPE")
    keep.append(system._kd)
    d = np.zeros(_DESC_LEN, dtype=np.int64)
    d[cd._H_NSTATES] = system.n_states
    d[cd._H_HB] = system.cvode_half_band
    d[_H_STRUCT] = struct_address(system._kd)
    return d
