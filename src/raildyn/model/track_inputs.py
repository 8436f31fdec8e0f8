"""How the track irregularities enter a running gear's kinematics (``docs/linear_response.md``)."""

from __future__ import annotations

import numpy as np

from ..contact.linear import JolyGeometry

__all__ = ["INPUT_CHANNELS", "track_rows", "contact_inputs"]

#: Track-irregularity channels the linear model takes under each running gear (the input vector
#: r holds them gear by gear: r[3 j + c]); gauge is left out (``docs/linear_response.md``).
INPUT_CHANNELS = ("alignment", "level", "cross_level")


def track_rows(j: int, n_rodales: int, geometry: JolyGeometry, e0: float,
               r0: float) -> dict[str, np.ndarray]:
    """How the track irregularities under running gear j enter its dependent coordinates.

    Rows over the input vector r (``INPUT_CHANNELS`` per gear, length 3 N), each the input part
    of one kinematic quantity of rodal j (``docs/linear_response.md``):

    * ``"cant"``: track roll θc = c / (2 e0) [rad] of cross level c (contact points at ±e0);
    * ``"u_rel"``: input part of the wheelset's lateral position relative to the track,
      u − y_a + r0 θc (the centre of a wheelset on a canted track sits r0 θc to the low side);
    * ``"theta"``: input part of the rodal roll θ = κ (u − y_a + r0 θc) + θc (Joly, eq. 3.4,
      on the canted track);
    * ``"slope"``: the alignment, whose spatial slope y_a' is the track yaw;
    * ``"level"``: rodal vertical w = z_v (rigid contact; w's quadratic terms are second order).
    """
    rows = {k: np.zeros(3 * n_rodales) for k in ("cant", "u_rel", "theta", "slope", "level")}
    a, v, c = 3 * j, 3 * j + 1, 3 * j + 2
    rows["cant"][c] = 1.0 / (2.0 * e0)
    rows["u_rel"][a] = -1.0
    rows["u_rel"][c] = r0 / (2.0 * e0)
    rows["theta"] = geometry.roll_slope * rows["u_rel"] + rows["cant"]
    rows["slope"][a] = 1.0
    rows["level"][v] = 1.0
    return rows


def contact_inputs(rows: dict[str, np.ndarray], load: float) -> dict[str, np.ndarray]:
    """Input maps of a contact element with local (u, ψ).

    The contact laws act on the position relative to the track, u − y_a + r0 θc, and the yaw
    relative to it, ψ − y_a'; the creep velocities use the relative lateral velocity and the
    absolute yaw rate ψ̇ (the rail is at rest: spin and longitudinal creep see ψ̇/V, and
    lat·(u̇_rel)/V − ψ_rel equals the exact (u̇ + r0 θ̇)/V − ψ). The weight W on a track
    canted by θc has the lateral component −W θc (potential W (½ w_uu u_rel² + u_rel θc)).
    """
    zero = np.zeros_like(rows["u_rel"])
    return dict(E=np.array([rows["u_rel"], zero]), E_slope=np.array([zero, -rows["slope"]]),
                E_rate=np.array([rows["u_rel"], zero]),
                F=np.array([load * rows["cant"], zero]))
