"""SUNDIALS CVODE driven directly, with the compiled model kernel as its callbacks.

scikit-sundae (the project's SUNDIALS dependency) calls a Python function for every
right-hand-side and Jacobian evaluation. For the nonlinear train model the kernel takes about
20 µs per call and the Python round trip (wrapping CVODE's vectors as arrays, dispatching ~30
arguments) adds several µs to each of the thousands of calls per simulated second; it also
keeps CVODE's Jacobian-reuse setting out of reach. This module loads the SUNDIALS libraries
that the installed scikit-sundae ships (the same build: CVODE 7.x, BDF, band linear solver)
with :mod:`ctypes` and registers numba ``cfunc`` callbacks that run
:func:`raildyn.simulation.nonlinear.rhs_core` and :func:`~raildyn.simulation.nonlinear.jac_core`
on CVODE's own memory: no Python runs between two output times.

The kernel's arrays reach the callbacks through CVODE's ``user_data`` pointer: an int64
descriptor with each array's address and shape (:func:`_descriptor`), kept alive by the
:class:`DirectCVODE` object. The layouts read from C (the data pointer of a serial N_Vector,
the band matrix storage) are checked against SUNDIALS' own accessors when the library is
loaded (:func:`available`); if anything does not match, :func:`available` says why and
:func:`raildyn.simulation.integrate.integrate` falls back to scikit-sundae (same method,
same results within the tolerances; tested).
"""

from __future__ import annotations

import ctypes
import glob
import importlib.util
import os
from functools import lru_cache

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

from . import nonlinear as _nl

__all__ = ["DirectCVODE", "available"]

CV_BDF = 2
CV_NORMAL = 1
# return flags of cvode.h (SUNDIALS 7); CVodeGetReturnFlagName would allocate the string
_FLAG_NAMES = {
    0: "CV_SUCCESS", 1: "CV_TSTOP_RETURN", 2: "CV_ROOT_RETURN", 99: "CV_WARNING",
    -1: "CV_TOO_MUCH_WORK", -2: "CV_TOO_MUCH_ACC", -3: "CV_ERR_FAILURE", -4: "CV_CONV_FAILURE",
    -5: "CV_LINIT_FAIL", -6: "CV_LSETUP_FAIL", -7: "CV_LSOLVE_FAIL", -8: "CV_RHSFUNC_FAIL",
    -9: "CV_FIRST_RHSFUNC_ERR", -10: "CV_REPTD_RHSFUNC_ERR", -11: "CV_UNREC_RHSFUNC_ERR",
    -12: "CV_RTFUNC_FAIL", -13: "CV_NLS_INIT_FAIL", -14: "CV_NLS_SETUP_FAIL",
    -15: "CV_CONSTR_FAIL", -16: "CV_NLS_FAIL", -20: "CV_MEM_FAIL", -21: "CV_MEM_NULL",
    -22: "CV_ILL_INPUT", -23: "CV_NO_MALLOC", -24: "CV_BAD_K", -25: "CV_BAD_T",
    -26: "CV_BAD_DKY", -27: "CV_TOO_CLOSE",
}
_FLAG_MEANING = {
    -1: "the solver took the maximum number of internal steps before the next output time",
    -2: "the solver could not satisfy the accuracy demanded (tolerances too tight)",
    -3: "error test failures occurred too many times, or with the minimum step",
    -4: "Newton convergence failures occurred too many times, or with the minimum step",
    -6: "the linear solver's setup (Jacobian, band factorisation) failed",
    -7: "the linear solver's solve failed",
    -8: "the right-hand side failed in an unrecoverable manner (an error in the model kernel)",
}

_HEADER = 16          # int64 slots before the array records
_SLOT = 5             # address, ndim, shape[0], shape[1], shape[2]
_ARRAYS = ("fp", "ip", "cars", "rods", "gstart", "gcoef", "ends", "ld_v", "ld_f", "s0",
           "ta0", "ta1", "ta2", "ta3", "ta4", "ta5", "ta6", "ta7", "tab_c", "mband0", "perm",
           "pos_q", "pos_v", "pos_s", "work", "diag_w", "diag_r", "typ", "st_start",
           "q_station", "s_station", "state_kind", "state_index", "jw", "xp", "scalars")
_INDEX = {name: i for i, name in enumerate(_ARRAYS)}
# header slots
# (_H_ZERO holds 0: passing it instead of a literal 0 / False keeps the kernel's argument types
# those of the Python calls, so that numba reuses their compiled code)
(_H_NSTATES, _H_BW, _H_LAW, _H_HB, _H_REACH, _H_JDATA, _H_LDIM, _H_SMU, _H_JMAT, _H_NVOFF,
 _H_ZERO) = range(11)


class _Lib:
    """The loaded libraries with the prototypes used here."""

    def __init__(self, core, cvode, index_type):
        self.core, self.cvode = core, cvode
        vp, i, d = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
        idx, lg = index_type, ctypes.c_long
        self.index_type = index_type

        def proto(lib, name, res, *args):
            f = getattr(lib, name)
            f.restype = res
            f.argtypes = list(args)
            setattr(self, name, f)

        proto(core, "SUNContext_Create", i, vp, ctypes.POINTER(vp))
        proto(core, "SUNContext_Free", i, ctypes.POINTER(vp))
        proto(core, "SUNContext_ClearErrHandlers", i, vp)
        proto(core, "N_VDestroy", None, vp)
        proto(core, "N_VGetArrayPointer", vp, vp)
        proto(core, "SUNLinSolFree", i, vp)
        proto(core, "SUNMatDestroy", None, vp)
        proto(cvode, "N_VMake_Serial", vp, idx, vp, vp)
        proto(cvode, "SUNBandMatrix", vp, idx, idx, idx, vp)
        proto(cvode, "SUNBandMatrix_Data", vp, vp)
        proto(cvode, "SUNBandMatrix_LDim", idx, vp)
        proto(cvode, "SUNBandMatrix_StoredUpperBandwidth", idx, vp)
        proto(cvode, "SUNLinSol_Band", vp, vp, vp, vp)
        proto(cvode, "CVodeCreate", vp, i, vp)
        proto(cvode, "CVodeInit", i, vp, vp, d, vp)
        proto(cvode, "CVodeSVtolerances", i, vp, d, vp)
        proto(cvode, "CVodeSetLinearSolver", i, vp, vp, vp)
        proto(cvode, "CVodeSetJacFn", i, vp, vp)
        proto(cvode, "CVodeSetUserData", i, vp, vp)
        proto(cvode, "CVodeSetMaxOrd", i, vp, i)
        proto(cvode, "CVodeSetMaxNumSteps", i, vp, lg)
        proto(cvode, "CVodeSetMaxStep", i, vp, d)
        proto(cvode, "CVodeSetJacEvalFrequency", i, vp, lg)
        proto(cvode, "CVode", i, vp, d, vp, ctypes.POINTER(d), i)
        proto(cvode, "CVodeFree", None, ctypes.POINTER(vp))
        for name in ("CVodeGetNumSteps", "CVodeGetNumRhsEvals", "CVodeGetNumJacEvals",
                     "CVodeGetNumErrTestFails", "CVodeGetNumNonlinSolvConvFails",
                     "CVodeGetNumLinSolvSetups", "CVodeGetNumNonlinSolvIters"):
            proto(cvode, name, i, vp, ctypes.POINTER(lg))


def _index_type(package_dir):
    """sunindextype of the scikit-sundae build (its ``c_config.pxi``)."""
    try:
        with open(os.path.join(package_dir, "c_config.pxi")) as fh:
            text = fh.read()
    except OSError:
        return None
    if "ctypedef int sunindextype" in text:
        return ctypes.c_int
    if "ctypedef long sunindextype" in text or "ctypedef long long sunindextype" in text:
        return ctypes.c_int64
    return None


@lru_cache(maxsize=1)
def _load():
    """(library, None) or (None, reason)."""
    try:
        import sksundae.cvode  # noqa: F401  (loads the shared libraries)
    except Exception as exc:  # pragma: no cover - scikit-sundae is a core dependency
        return None, f"scikit-sundae is not importable: {exc}"
    spec = importlib.util.find_spec("sksundae")
    pkg = os.path.dirname(spec.origin)
    libdir = os.path.join(os.path.dirname(pkg), "scikit_sundae.libs")
    core = sorted(glob.glob(os.path.join(libdir, "libsundials_core*.so*")))
    cvode = sorted(glob.glob(os.path.join(libdir, "libsundials_cvode*.so*")))
    if not core or not cvode:
        return None, f"no SUNDIALS shared libraries found in {libdir}"
    itype = _index_type(pkg)
    if itype is None:
        return None, "the sunindextype of the scikit-sundae build is unknown"
    try:
        lib = _Lib(ctypes.CDLL(core[0], mode=ctypes.RTLD_GLOBAL),
                   ctypes.CDLL(cvode[0], mode=ctypes.RTLD_GLOBAL), itype)
    except (OSError, AttributeError) as exc:
        return None, f"the SUNDIALS libraries do not load as expected: {exc}"
    off = _check_layouts(lib)
    if isinstance(off, str):
        return None, off
    if off != (8 if itype is ctypes.c_int else 16):
        return None, (f"the N_Vector data pointer is at offset {off}, not where a "
                      f"{itype.__name__} index type puts it")
    lib.nvector_data_offset = off
    return lib, None


def _check_layouts(lib):
    """Offset of the data pointer inside a serial N_Vector's content, checked against
    N_VGetArrayPointer; or a string saying what did not match."""
    ctx = ctypes.c_void_p()
    if lib.SUNContext_Create(None, ctypes.byref(ctx)) != 0:
        return "SUNContext_Create failed"
    try:
        buf = np.zeros(7)
        v = lib.N_VMake_Serial(7, buf.ctypes.data, ctx)
        try:
            data = lib.N_VGetArrayPointer(v)
            if data != buf.ctypes.data:
                return "N_VMake_Serial does not wrap the given memory"
            content = ctypes.c_void_p.from_address(v).value
            for off in (8, 16):
                if ctypes.c_void_p.from_address(content + off).value == data:
                    return off
            return "the serial N_Vector content layout is not the expected one"
        finally:
            lib.N_VDestroy(v)
    finally:
        lib.SUNContext_Free(ctypes.byref(ctx))


def available():
    """``(True, "")`` if CVODE can be driven directly here, else ``(False, reason)``."""
    lib, why = _load()
    return lib is not None, (why or "")


# ---------------------------------------------------------------------------------------------
# compiled callbacks

(_FP, _IP, _CARS, _RODS, _GSTART, _GCOEF, _ENDS, _LDV, _LDF, _S0, _TA0, _TA1, _TA2, _TA3, _TA4,
 _TA5, _TA6, _TA7, _TABC, _MBAND, _PERM, _POSQ, _POSV, _POSS, _WORK, _DIAGW, _DIAGR, _TYP, _STSTART,
 _QST, _SST, _SKIND, _SINDEX, _JW, _XP, _SCAL) = range(len(_ARRAYS))
_DESC_LEN = _HEADER + _SLOT * len(_ARRAYS)


def _pointer_intrinsic(item):
    """An intrinsic turning an int64 address into a pointer to ``item`` values."""
    @intrinsic
    def as_pointer(typingctx, addr):
        sig = types.CPointer(item)(types.int64)

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], context.get_value_type(signature.return_type))
        return sig, codegen
    return as_pointer


_f64_ptr = _pointer_intrinsic(types.float64)
_i64_ptr = _pointer_intrinsic(types.int64)


@numba.njit(cache=True, inline="always")
def _f1(d, k):
    o = _HEADER + _SLOT * k
    return numba.carray(_f64_ptr(d[o]), (d[o + 2],))


@numba.njit(cache=True, inline="always")
def _f2(d, k):
    o = _HEADER + _SLOT * k
    return numba.carray(_f64_ptr(d[o]), (d[o + 2], d[o + 3]))


@numba.njit(cache=True, inline="always")
def _f3(d, k):
    o = _HEADER + _SLOT * k
    return numba.carray(_f64_ptr(d[o]), (d[o + 2], d[o + 3], d[o + 4]))


@numba.njit(cache=True, inline="always")
def _i1(d, k):
    o = _HEADER + _SLOT * k
    return numba.carray(_i64_ptr(d[o]), (d[o + 2],))


@numba.njit(cache=True, inline="always")
def _nvector(d, vec, n):
    """The data of a serial N_Vector: vec -> content (its first field) -> data pointer."""
    content = numba.carray(_i64_ptr(vec), (1,))[0]
    return numba.carray(_f64_ptr(numba.carray(_i64_ptr(content + d[_H_NVOFF]), (1,))[0]), (n,))


@numba.njit(cache=True, inline="always")
def _track(d):
    # ta7: the rails' irregularity splines (raildyn.simulation.excitation), 3-D
    return (_f1(d, _TA0), _f1(d, _TA1), _f1(d, _TA2), _f1(d, _TA3), _f1(d, _TA4), _f1(d, _TA5),
            _f1(d, _TA6), _f3(d, _TA7))


def _kernel_source_stamp() -> int:
    """A 62-bit hash of the source of the packages whose compiled functions the callbacks
    run. Numba decides whether a cached cfunc is stale from its own file only; the stamp, a
    closure constant of the cfuncs, is part of their cache key, so that editing the kernel
    (``nonlinear.py``, the creep laws, the track geometry, …) recompiles them instead of running
    the old kernel on the new work-array layout."""
    import hashlib
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    h = hashlib.sha256()
    for sub in ("simulation", "contact", "track", "model"):
        for path in sorted(glob.glob(os.path.join(root, sub, "**", "*.py"), recursive=True)):
            with open(path, "rb") as fh:
                h.update(fh.read())
    return int.from_bytes(h.digest()[:8], "little") >> 2 or 1


@lru_cache(maxsize=1)
def _callbacks():
    """(rhs, jac) numba cfuncs with CVODE's signatures (pointers passed as int64, the same
    registers on the platforms SUNDIALS wheels exist for); compiled once, cached on disk.
    Apart from the source stamp (an integer constant) they refer to module globals only: a
    closure variable holding an object would change numba's cache key in every process.
    A kernel error returns -1 (CVODE then stops with a named failure) instead of passing
    for success."""
    stamp = _kernel_source_stamp()

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64),
                 cache=True)
    def rhs(t, y, ydot, user_data):
        if stamp == 0:
            return -1
        d = numba.carray(_i64_ptr(user_data), (_DESC_LEN,))
        n = d[_H_NSTATES]
        sc = _f1(d, _SCAL)
        # (the arguments are gathered before the try block: numba does not compile a call
        # with this many arguments inside one)
        args = (t, _nvector(d, y, n), _f1(d, _FP), _i1(d, _IP), _f2(d, _CARS), _f2(d, _RODS),
                _i1(d, _GSTART), _f2(d, _GCOEF), _f2(d, _ENDS), _f1(d, _LDV), _f1(d, _LDF),
                _f1(d, _S0), _track(d), sc[0], sc[1], _f3(d, _TABC), _f2(d, _MBAND),
                d[_H_BW], _i1(d, _PERM), _i1(d, _POSQ), _i1(d, _POSV), _i1(d, _POSS),
                d[_H_LAW], _nvector(d, ydot, n), _f2(d, _WORK), _f3(d, _DIAGW),
                _f2(d, _DIAGR), d[_H_ZERO], d[_H_ZERO] != 0)
        try:
            _nl.rhs_core(*args)
        except Exception:
            return -1
        return 0

    @numba.cfunc(types.int32(types.float64, types.int64, types.int64, types.int64,
                             types.int64, types.int64, types.int64, types.int64), cache=True)
    def jac(t, y, fy, jmat, user_data, tmp1, tmp2, tmp3):
        if stamp == 0:
            return -1
        d = numba.carray(_i64_ptr(user_data), (_DESC_LEN,))
        if jmat != d[_H_JMAT]:
            return -1          # not the matrix whose storage the descriptor describes
        n = d[_H_NSTATES]
        sc = _f1(d, _SCAL)
        J = numba.carray(_f64_ptr(d[_H_JDATA]), (n, d[_H_LDIM]))
        args = (t, _nvector(d, y, n), _f1(d, _FP), _i1(d, _IP), _f2(d, _CARS), _f2(d, _RODS),
                _i1(d, _GSTART), _f2(d, _GCOEF), _f2(d, _ENDS), _f1(d, _LDV), _f1(d, _LDF),
                _f1(d, _S0), _track(d), sc[0], sc[1], _f3(d, _TABC), _f2(d, _MBAND),
                d[_H_BW], _i1(d, _PERM), _i1(d, _POSQ), _i1(d, _POSV), _i1(d, _POSS),
                d[_H_LAW], _f2(d, _WORK), _f3(d, _DIAGW), _f2(d, _DIAGR), J, d[_H_HB],
                _f1(d, _TYP), _i1(d, _STSTART), _i1(d, _QST), _i1(d, _SST), _i1(d, _SKIND),
                _i1(d, _SINDEX), d[_H_REACH], _f2(d, _JW), _f1(d, _XP), d[_H_SMU])
        try:
            _nl.jac_core(*args)
        except Exception:
            return -1
        return 0

    return rhs, jac


def _descriptor(system, keep):
    """The int64 descriptor of ``system``'s kernel arrays (``keep`` collects what must stay
    alive while CVODE runs)."""
    a = system.arrays
    jd = system._jac_data
    arrays = dict(fp=a["fp"], ip=a["ip"], cars=a["cars"], rods=a["rods"], gstart=a["gstart"],
                  gcoef=a["gcoef"], ends=a["ends"], ld_v=a["ld_v"], ld_f=a["ld_f"],
                  s0=a["s0"], tab_c=a["tab_c"], mband0=a["mband0"], perm=a["perm"],
                  pos_q=a["pos_q"], pos_v=a["pos_v"], pos_s=a["pos_s"], work=system._work,
                  diag_w=system._diag_w, diag_r=system._diag_r, typ=jd["typ"],
                  st_start=jd["st_start"], q_station=jd["q_station"],
                  s_station=jd["s_station"], state_kind=jd["state_kind"],
                  state_index=jd["state_index"], jw=jd["jw"], xp=jd["xp"],
                  scalars=np.array([a["tab_x0"], a["tab_dx"]], dtype=float))
    for k, arr in enumerate(a["track_arrays"]):
        arrays[f"ta{k}"] = arr
    d = np.zeros(_DESC_LEN, dtype=np.int64)
    for name, arr in arrays.items():
        want = np.int64 if name in ("ip", "gstart", "perm", "pos_q", "pos_v", "pos_s",
                                    "st_start", "q_station", "s_station", "state_kind",
                                    "state_index") else np.float64
        if arr.dtype != want or not arr.flags["C_CONTIGUOUS"] or arr.ndim > 3:
            raise TypeError(f"kernel array {name!r}: {arr.dtype}, {arr.ndim}-D, "
                            f"C-contiguous {arr.flags['C_CONTIGUOUS']}; the direct CVODE "
                            "callbacks need C-contiguous int64/float64 arrays")
        keep.append(arr)
        o = _HEADER + _SLOT * _INDEX[name]
        d[o] = arr.ctypes.data
        d[o + 1] = arr.ndim
        d[o + 2:o + 2 + arr.ndim] = arr.shape
    d[_H_NSTATES] = system.n_states
    d[_H_BW] = a["bw"]
    d[_H_LAW] = system.law
    d[_H_HB] = system.half_band
    d[_H_REACH] = jd["reach"]
    return d


class DirectCVODE:
    """CVODE (BDF, band linear solver, the kernel's coloured Jacobian) on a
    :class:`~raildyn.simulation.system.NonlinearSystem`, driven through ctypes.

    Parameters
    ----------
    system : NonlinearSystem
    x0 : ndarray
        Initial state at t = 0.
    rtol : float
    atol : ndarray
        Per-state absolute tolerances.
    max_order : int
        Highest BDF order (1–5).
    max_step : float
        Largest step [s]; 0 for no limit.
    max_num_steps : int
        Internal steps allowed per output interval.
    jacobian_reuse : int
        Steps between Jacobian evaluations when nothing forces one sooner (CVODE's
        ``msbj``; CVODE's own default is 51).

    Use as a context manager (the SUNDIALS memory is freed on exit), or call :meth:`close`.
    """

    def __init__(self, system, x0, *, rtol, atol, max_order=5, max_step=0.0,
                 max_num_steps=20000, jacobian_reuse=51):
        lib, why = _load()
        if lib is None:
            raise RuntimeError(f"direct CVODE is not available: {why}")
        self._lib = lib
        # a system with its own compiled callbacks (raildyn.simulation.topology_system)
        own = getattr(system, "direct_callbacks", None)
        rhs, jac = own() if own is not None else _callbacks()
        self._keep = []
        n = system.n_states
        hb = system.half_band
        self.y = np.array(x0, dtype=float, copy=True)
        if self.y.shape != (n,):
            raise ValueError(f"x0 has shape {self.y.shape}; the system has {n} states")
        self._atol = np.ascontiguousarray(np.broadcast_to(np.asarray(atol, float), (n,)))
        self._ctx = ctypes.c_void_p()
        self._mem = ctypes.c_void_p()
        self._A = self._LS = self._yv = self._av = None
        ok = lib.SUNContext_Create(None, ctypes.byref(self._ctx)) == 0
        try:
            self._check(ok, "SUNContext_Create")
            # failures are reported through the return flags; no printing on stderr
            lib.SUNContext_ClearErrHandlers(self._ctx)
            ctx = self._ctx
            self._yv = lib.N_VMake_Serial(n, self.y.ctypes.data, ctx)
            self._av = lib.N_VMake_Serial(n, self._atol.ctypes.data, ctx)
            self._check(self._yv and self._av, "N_VMake_Serial")
            self._mem = ctypes.c_void_p(lib.CVodeCreate(CV_BDF, ctx))
            self._check(self._mem.value, "CVodeCreate")
            mem = self._mem
            self._flag(lib.CVodeInit(mem, rhs.address, 0.0, self._yv), "CVodeInit")
            self._flag(lib.CVodeSVtolerances(mem, float(rtol), self._av), "CVodeSVtolerances")
            self._A = lib.SUNBandMatrix(n, hb, hb, ctx)
            self._check(self._A, "SUNBandMatrix")
            self._LS = lib.SUNLinSol_Band(self._yv, self._A, ctx)
            self._check(self._LS, "SUNLinSol_Band")
            self._flag(lib.CVodeSetLinearSolver(mem, self._LS, self._A),
                       "CVodeSetLinearSolver")
            self._flag(lib.CVodeSetJacFn(mem, jac.address), "CVodeSetJacFn")
            d = (system.direct_descriptor(self._keep) if own is not None
                 else _descriptor(system, self._keep))
            d[_H_JMAT] = self._A
            d[_H_JDATA] = lib.SUNBandMatrix_Data(self._A)
            d[_H_LDIM] = lib.SUNBandMatrix_LDim(self._A)
            d[_H_SMU] = lib.SUNBandMatrix_StoredUpperBandwidth(self._A)
            d[_H_NVOFF] = lib.nvector_data_offset
            self._desc = d
            self._flag(lib.CVodeSetUserData(mem, d.ctypes.data), "CVodeSetUserData")
            self._flag(lib.CVodeSetMaxOrd(mem, int(max_order)), "CVodeSetMaxOrd")
            self._flag(lib.CVodeSetMaxNumSteps(mem, int(max_num_steps)), "CVodeSetMaxNumSteps")
            self._flag(lib.CVodeSetMaxStep(mem, float(max_step)), "CVodeSetMaxStep")
            self._flag(lib.CVodeSetJacEvalFrequency(mem, int(jacobian_reuse)),
                       "CVodeSetJacEvalFrequency")
        except BaseException:
            self.close()
            raise
        self._tret = ctypes.c_double()

    def _check(self, ok, what):
        if not ok:
            raise RuntimeError(f"{what} failed")

    def _flag(self, flag, what):
        if flag < 0:
            raise RuntimeError(f"{what}: {self.flag_name(flag)}")

    def flag_name(self, flag: int) -> str:
        """The name of a CVODE return flag (cvode.h), with what it means for the common
        failures."""
        name = _FLAG_NAMES.get(int(flag), f"CVODE flag {int(flag)}")
        why = _FLAG_MEANING.get(int(flag))
        return f"{name}: {why}" if why else name

    def advance(self, tout: float):
        """Integrate to ``tout`` (CV_NORMAL: interpolated output). Returns (flag, y), y a
        view of the solver's state (copy it to keep it); flag < 0 is a failure."""
        flag = self._lib.CVode(self._mem, float(tout), self._yv, ctypes.byref(self._tret),
                               CV_NORMAL)
        return flag, self.y

    def stats(self) -> dict:
        """CVODE's counters: steps, rhs evaluations (without the Jacobian's), Jacobian
        evaluations, error-test and convergence failures, linear-solver setups, Newton
        iterations."""
        out = {}
        v = ctypes.c_long()
        for key, name in (("steps", "CVodeGetNumSteps"), ("rhs", "CVodeGetNumRhsEvals"),
                          ("jacobians", "CVodeGetNumJacEvals"),
                          ("error_test_failures", "CVodeGetNumErrTestFails"),
                          ("convergence_failures", "CVodeGetNumNonlinSolvConvFails"),
                          ("linear_setups", "CVodeGetNumLinSolvSetups"),
                          ("newton_iterations", "CVodeGetNumNonlinSolvIters")):
            if getattr(self._lib, name)(self._mem, ctypes.byref(v)) == 0:
                out[key] = int(v.value)
        return out

    def close(self):
        """Free the SUNDIALS memory (idempotent)."""
        lib = self._lib
        if self._mem is not None and self._mem.value:
            lib.CVodeFree(ctypes.byref(self._mem))
        self._mem = None
        if self._LS:
            lib.SUNLinSolFree(self._LS)
        if self._A:
            lib.SUNMatDestroy(self._A)
        for v in (self._yv, self._av):
            if v:
                lib.N_VDestroy(v)
        self._LS = self._A = self._yv = self._av = None
        if self._ctx is not None and self._ctx.value:
            lib.SUNContext_Free(ctypes.byref(self._ctx))
        self._ctx = None
        self._keep = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
