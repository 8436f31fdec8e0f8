"""The compiled force laws of the element kinds, dispatched by number for the topology kernel.

Each law is registered with its kind in a module of :mod:`raildyn.model.kinds`
(:func:`raildyn.model.kinds.law`: a numba function, its internal states per element, its
parameter layout, its equation and source); this module numbers them (:data:`LAW_IDS`, a hash of
each law's name) and builds :func:`element_law`, the dispatcher the kernel
(:mod:`raildyn.simulation.topology_kernel`) calls with the law's number, the element's local
deflections d and rates ḋ (the rows of its linear element, ``docs/architecture.md``), its
parameters (:func:`law_parameters`) and its internal states. A law writes the local forces f
(the force on body a is −f along each local coordinate, ``d = r_a − r_b``) and the
internal-state rates. The dispatcher is generated from :data:`raildyn.model.kinds.LAWS`, so
no list here is edited when a kind brings a new law.

The linear matrices a kind's ``build`` returns are the Jacobians of its law at rest
(``d = ḋ = 0``, internal states at rest; tests/unit/test_topology_kernel.py checks it kind by
kind). The laws (each module's docstring gives its equation and source):

* ``linear`` (:mod:`raildyn.model.kinds.linear`; spring_damper, coupler,
  rotational_spring_damper, anti_roll_bar, air_spring_pair, track_restraint,
  frame_restraint): f_i = k_i d_i + c_i ḋ_i;
* ``series_damper`` (:mod:`raildyn.model.kinds.series`; series_damper,
  rotational_series_damper): a spring in series with a damper whose force–velocity curve is
  a piecewise-linear table or a slope with blow-off, one internal state;
* ``bump_stop`` (:mod:`raildyn.model.kinds.bump_stop`);
* ``nishimura_air_springs`` (:mod:`raildyn.model.kinds.air_springs`): two Nishimura air
  springs on the vertical and roll, two internal states.

Numba caches each compiled function against its own file only. The dispatcher's cache key
holds a stamp of the laws (their numbers, names and modules' source), so it is recompiled
when they change; the kernel's own cached compilations (``__pycache__`` of
:mod:`raildyn.simulation`) are not: after a law module is added they still carry the former
dispatcher. So the kernel freezes :data:`LAW_STAMP` in its own cached code as well, and
:class:`raildyn.simulation.topology_system.TopologySystem` compares the two and drops the
kernel's cached compilations when they differ; failing that, a law number the compiled
dispatcher does not know gives NaN forces, never silently none (a law's number is its
name's, not its rank, so the others keep theirs).
"""

from __future__ import annotations

import hashlib
import inspect
import math
import zlib

import numba
import numpy as np

from .kinds import KINDS, LAWS
from .kinds.series import blow_off_velocity

__all__ = [
    "LAW_IDS",
    "LAW_PARAMETERS",
    "LAW_STAMP",
    "LAW_STATES",
    "blow_off_velocity",
    "dispatcher_source",
    "element_law",
    "law_parameters",
]

def _law_id(name: str) -> int:
    # a number fixed by the law's name, not by its rank: adding a law module never renumbers
    # the others (a kernel compiled before the addition still dispatches them right)
    return zlib.crc32(name.encode()) & 0x3FFFFFFF


LAW_IDS: dict[str, int] = {name: _law_id(name) for name in LAWS}
"""Kernel number of each compiled law (``ElementKind.law``), a hash of its name;
``wheel_rail_contact`` is the kernel's own contact code."""

if len(set(LAW_IDS.values())) != len(LAW_IDS):
    raise ImportError("two compiled laws' names hash to the same kernel number; rename one")

LAW_PARAMETERS: dict[str, str] = {name: L.parameters for name, L in LAWS.items()}
"""Parameter layout of each law, with units."""

LAW_STATES: dict[str, int] = {name: L.states for name, L in LAWS.items()}
"""Internal states per element of each law."""

for _k in KINDS.values():
    if _k.law != "wheel_rail_contact" and _k.law not in LAWS:
        raise ImportError(f"element kind {_k.name!r} names the compiled law {_k.law!r}, "
                          f"which no module of raildyn.model.kinds registers")


def law_parameters(element, params: dict, kind: str) -> np.ndarray:
    """The flat parameter vector of one element (of :mod:`raildyn.model.elements`) of element
    kind ``kind`` for its law (``ElementKind.parameters``).

    ``params`` are the connection's validated parameters (its kind's fields)."""
    k = KINDS[kind]
    if k.parameters is None:
        raise ValueError(f"element kind {kind!r} has no compiled law")
    return np.asarray(k.parameters(element, params), dtype=float)


def dispatcher_source(ids) -> str:
    """Python source of the dispatcher over the laws numbered ``ids`` (functions
    ``_law_0 …``, in that order): one branch per law number, NaN forces for any other."""
    lines = ["def _make(_stamp):",
             "    def element_law(law, d, dd, m, par, p0, s, s0, f, sdot):",
             "        if _stamp == 0:",
             "            return"]
    for i, n in enumerate(ids):
        lines.append(f"        {'if' if i == 0 else 'elif'} law == {n}:")
        lines.append(f"            _law_{i}(d, dd, m, par, p0, s, s0, f, sdot)")
    lines += ["        else:" if len(ids) else "        if True:",
              "            for i in range(m):",
              "                f[i] = math.nan",
              "    return element_law", ""]
    return "\n".join(lines)


def _stamp(laws) -> int:
    """A 62-bit hash of the laws (numbers, names, the source of their modules): a closure
    constant of the dispatcher, so part of numba's cache key, which otherwise holds only the
    dispatcher's bytecode (the same for any laws of the same count)."""
    h = hashlib.sha256()
    for L in laws:
        h.update(f"{_law_id(L.name)} {L.name} {L.function.py_func.__module__}".encode())
        try:
            h.update(inspect.getsource(inspect.getmodule(L.function.py_func)).encode())
        except (OSError, TypeError):       # no source (a frozen install): the law's bytecode
            h.update(L.function.py_func.__code__.co_code)
    return int.from_bytes(h.digest()[:8], "little") >> 2 or 1


def _dispatcher(laws=None, cache=True):
    """The compiled dispatcher over ``laws`` (default every registered law)."""
    laws = list(LAWS.values()) if laws is None else list(laws)
    # compiled under this file's name, so that numba caches it here
    namespace = {"math": math, "__name__": __name__}
    namespace.update({f"_law_{i}": L.function for i, L in enumerate(laws)})
    exec(compile(dispatcher_source([_law_id(L.name) for L in laws]), __file__, "exec"),
         namespace)
    fn = namespace["_make"](_stamp(laws))
    fn.__doc__ = _DOC
    return numba.njit(cache=cache)(fn)


_DOC = """Local forces ``f[:m]`` and internal-state rates ``sdot[s0:]`` of one element.

    Parameters
    ----------
    law : int
        :data:`LAW_IDS`.
    d, dd : ndarray
        Local deflections and rates (first ``m`` entries) [m or rad, m/s or rad/s].
    par : ndarray
        All elements' parameters; this element's from ``p0`` (:data:`LAW_PARAMETERS`).
    s, sdot : ndarray
        Internal states and their rates; this element's from ``s0``.
    """

element_law = _dispatcher()

LAW_STAMP: int = _stamp(LAWS.values())
"""The registered laws' stamp (:func:`_stamp`). A compiled kernel that freezes it (a global
is a compile-time constant for numba) tells whether its cached code predates the laws
(``raildyn.simulation.topology_kernel.law_stamp``)."""
