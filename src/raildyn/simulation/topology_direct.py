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


def _from_address(struct_type):
    """An intrinsic turning an address from :func:`struct_address` back into the structure
    (a new reference: released when the callback returns)."""
    @intrinsic
    def from_address(typingctx, addr):
        sig = struct_type(types.int64)

        def codegen(context, builder, signature, args):
            st = cgutils.create_struct_proxy(struct_type)(context, builder)
            st.meminfo = builder.inttoptr(args[0], st.meminfo.type)
            value = st._getvalue()
            context.nrt.incref(builder, struct_type, value)
            return value
        return sig, codegen
    return from_address


@lru_cache(maxsize=4)
def callbacks(struct_type):
    """(rhs, jac) cfuncs with CVODE's signatures for kernel structures of ``struct_type``
    (compiled once per process and type; the kernel they call is numba's cached code)."""
    from_address = _from_address(struct_type)
    i64p = cd._i64_ptr
    f64p = cd._f64_ptr
    nvector = cd._nvector
    H_N, H_Z, H_JD, H_LD, H_SMU, H_JM, H_HB = (cd._H_NSTATES, cd._H_ZERO, cd._H_JDATA,
                                               cd._H_LDIM, cd._H_SMU, cd._H_JMAT, cd._H_HB)

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64))
    def rhs(t, y, ydot, user_data):
        d = numba.carray(i64p(user_data), (_DESC_LEN,))
        n = d[H_N]
        D = from_address(d[_H_STRUCT])
        zero = d[H_Z]
        x = nvector(d, y, n)
        xd = nvector(d, ydot, n)
        try:
            tk.rhs(t, x, D, xd, zero, zero != 0)
        except Exception:
            return -1
        return 0

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64,
                             types.int64, types.int64, types.int64, types.int64))
    def jac(t, y, fy, jmat, user_data, tmp1, tmp2, tmp3):
        d = numba.carray(i64p(user_data), (_DESC_LEN,))
        if jmat != d[H_JM]:
            return -1
        n = d[H_N]
        D = from_address(d[_H_STRUCT])
        J = numba.carray(f64p(d[H_JD]), (n, d[H_LD]))
        x = nvector(d, y, n)
        try:
            tk.jacobian(t, x, D, J, d[H_SMU], d[H_HB])
        except Exception:
            return -1
        return 0

    return rhs, jac


def descriptor(system, keep) -> np.ndarray:
    """The int64 descriptor of a TopologySystem (header of cvode_direct, the structure's
    address); ``keep`` collects what must stay alive while CVODE runs."""
    keep.append(system._kd)
    d = np.zeros(_DESC_LEN, dtype=np.int64)
    d[cd._H_NSTATES] = system.n_states
    d[cd._H_HB] = system.cvode_half_band
    d[_H_STRUCT] = struct_address(system._kd)
    return d
