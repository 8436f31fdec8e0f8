"""raildyn's topology in the neutral description of :mod:`tests.peer.exudyn_model`.

Test helper code. The bodies, markers and connections of a raildyn topology become Exudyn
bodies, springs and joints, each from the element's own parameters (never from raildyn's
assembled matrices), so the comparison checks the whole chain: marker kinematics, constraint
elimination, element kinds and the assembly.

Mapping (raildyn → neutral):

* a body → a body at (Body.x, 0, Body.height) with its mass and inertias; the longitudinal
  motion and every degree of freedom the body does not have are held;
* a marker → the global point body position + marker offset;
* ``spring_damper``, ``coupler`` → a translational spring along the global axes;
* ``rotational_spring_damper`` → a rotational spring (roll, pitch, yaw);
  ``anti_roll_bar`` → a rotational spring on roll;
* ``air_spring_pair`` → two translational springs (lateral and vertical) at ±c across;
* ``series_damper`` → its series stiffness along its axis (the undamped eigenproblem of
  raildyn's (M, K) holds the damper locked: its stiffness is in K);
* ``bump_stop`` at zero clearance → a spring (otherwise nothing);
* ``track_restraint`` → a lateral spring and a yaw spring to the ground;
* articulation constraints (``Constraint.joint``) → joints on y and z (raildyn writes no
  longitudinal equation);
* ``"track"`` → the ground. Wheel–rail contact and the contact constraints cannot be mapped:
  hold the wheels first (:func:`raildyn.model.builders.hold_wheels`).
"""

from __future__ import annotations

import numpy as np

from raildyn.model.topology import BODY_DOFS, FRAME, TRACK

from .exudyn_model import Body, Joint, Spring

_HELD_ALWAYS = ("x",)


def _point(body, marker_name):
    m = body.marker(marker_name)
    return (body.x + m.x, m.y, body.height + m.z)


def neutral_description(topology):
    """``(bodies, springs, joints)`` of a raildyn topology without contact constraints."""
    if any(c.kind == "contact" for c in topology.constraints):
        raise ValueError("hold the wheels first: contact constraints have no peer")
    if any(c.kind not in ("joint",) for c in topology.constraints):
        raise ValueError("only articulation joints can be mapped")
    by_name = {b.name: b for b in topology.bodies}
    bodies = []
    for b in topology.bodies:
        held = frozenset(_HELD_ALWAYS + tuple(d for d in BODY_DOFS if d not in b.dofs))
        # a held rotation's inertia does not matter (raildyn gives a wheelset's pitch none)
        inertia = tuple(i if (i > 0 or r not in held) else 1.0
                        for i, r in zip(b.inertia, ("roll", "pitch", "yaw")))
        bodies.append(Body(b.name, b.mass, inertia, (b.x, 0.0, b.height), held))
    springs = []
    for c in topology.connections:
        a = by_name[c.body_a]
        pa = _point(a, c.marker_a) if c.marker_a else (a.x, 0.0, a.height)
        ground = c.body_b in (TRACK, FRAME)
        b_name = None if ground else c.body_b
        pb = pa if ground else _point(by_name[c.body_b], c.marker_b)
        p = c.params
        if c.kind in ("spring_damper", "coupler"):
            springs.append(Spring(c.name, c.body_a, pa, b_name, pb,
                                  (p["kx"], p["ky"], p["kz"]), (p["cx"], p["cy"], p["cz"])))
        elif c.kind == "rotational_spring_damper":
            springs.append(Spring(c.name, c.body_a, pa, b_name, pb, (0.0, 0.0, 0.0),
                                  rotational_stiffness=(p["k_roll"], p["k_pitch"], p["k_yaw"]),
                                  rotational_damping=(p["c_roll"], p["c_pitch"], p["c_yaw"])))
        elif c.kind == "anti_roll_bar":
            springs.append(Spring(c.name, c.body_a, pa, b_name, pb, (0.0, 0.0, 0.0),
                                  rotational_stiffness=(p["k_roll"], 0.0, 0.0)))
        elif c.kind == "air_spring_pair":
            k = (0.0, p["lateral_stiffness"], p["vertical_stiffness"])
            d = (0.0, p["lateral_damping"], p["vertical_damping"])
            for side in (1.0, -1.0):
                off = np.array([0.0, side * p["semi_spacing"], 0.0])
                springs.append(Spring(f"{c.name} {side:+.0f}", c.body_a,
                                      tuple(np.add(pa, off)), b_name, tuple(np.add(pb, off)),
                                      k, d))
        elif c.kind == "series_damper":
            k = [0.0, 0.0, 0.0]
            k["xyz".index(p["axis"])] = p["series_stiffness"]
            springs.append(Spring(c.name, c.body_a, pa, b_name, pb, tuple(k)))
        elif c.kind == "bump_stop":
            if p["clearance"] == 0.0:
                k = [0.0, 0.0, 0.0]
                k["xyz".index(p["axis"])] = p["stiffness"]
                springs.append(Spring(c.name, c.body_a, pa, b_name, pb, tuple(k)))
        elif c.kind in ("track_restraint", "frame_restraint"):
            springs.append(Spring(c.name, c.body_a, pa, None, pa,
                                  (0.0, p["lateral_stiffness"], 0.0),
                                  (0.0, p["lateral_damping"], 0.0),
                                  rotational_stiffness=(0.0, 0.0, p["yaw_stiffness"]),
                                  rotational_damping=(0.0, 0.0, p["yaw_damping"])))
        else:
            raise ValueError(f"connection {c.name!r}: kind {c.kind!r} has no peer mapping")
    joints, seen = [], set()
    for c in topology.constraints:
        if c.joint is None or c.joint in seen:
            continue
        seen.add(c.joint)
        ba, ma, bb, mb = c.joint
        pa, pb = _point(by_name[ba], ma), _point(by_name[bb], mb)
        if not np.allclose(pa, pb, atol=1e-9):
            raise ValueError(f"joint {c.name!r}: its markers are at {pa} and {pb}, not one "
                             "point")
        joints.append(Joint(c.name.rsplit(" ", 1)[0], ba, bb, pa, axes=("y", "z")))
    return bodies, springs, joints


def raildyn_undamped_frequencies(model) -> np.ndarray:
    """Undamped natural frequencies of raildyn's (M, K) [Hz], ascending, zero modes out."""
    import scipy.linalg
    w2 = scipy.linalg.eigh(model.K, model.M, eigvals_only=True)
    f = np.sqrt(np.clip(w2, 0.0, None)) / (2.0 * np.pi)
    return np.sort(f[f > 1e-3])
