"""Outputs of a nonlinear run on a topology model (consists) as an xarray Dataset with units.

The topology kernel (:mod:`raildyn.simulation.topology_kernel`) measures every body in the
track frame at its own station s_b = s_rear + x_b + V t. The Dataset
(:class:`raildyn.results.simulation.Simulation` reads it like a Talgo run's,
:mod:`raildyn.simulation.output`) holds:

* ``body_motion`` (time, body, dof): every body's degrees of freedom y, z [m], roll, pitch,
  yaw [rad] in its track frame (NaN for a dof the body does not have), with ``body_kind``
  and ``body_station`` (x along the train [m]) as coordinates;
* per running gear (the contact bodies, dimension ``rodal`` for the summary's sake, rear to
  front, named by ``running_gear_body``): lateral displacement u [m] (in the track frame,
  and relative to the rails: ``rodal_lateral_displacement_to_rail``, as a Talgo run's),
  vertical w [m], roll θ, yaw ψ = angle of attack [rad], a_nc at the gear [m/s²], ΣY and the
  Prud'homme limit 10 kN + P/3 [N] (:mod:`raildyn.contact.criteria`);
* per wheel: Q, Y, N, contact angle, creepages, creep forces, Hertz semi-axes (the kernel's
  diagnostics columns, :data:`raildyn.simulation.nonlinear.DIAG_WHEEL`), Y/Q and the Nadal
  limit (the profile's flange angle and the run's μ, EN 14363 practice), ΔQ/Q;
* per carbody (bodies of kind ``car``, dimension ``car``, rear to front): roll, yaw, pitch
  [rad], lateral displacement [m], ``car_lateral_acceleration`` and
  ``car_vertical_acceleration`` (the mid sensor's), ``perceived_lateral_acceleration``
  a_nc + g φ (quasi-static, eq. 3.9);
* ``sensor_acceleration`` (time, sensor, axis): the carbody sensors of
  :func:`raildyn.model.sensors.topology_sensors` (each carbody's centre and the floor above
  its rearmost and foremost running gears, 1 m above its floor, named after the body) or
  the run's :class:`~raildyn.model.sensors.BodySensor` list.

Sensor kinematics (rigid body, the markers' small-motion kinematics of
:mod:`raildyn.model.topology`): a point (x, y, z) from the body's centre of mass moves by
d_y = y_b + ψ x − φ z, d_z = z_b + φ y − χ x; its accelerations are those of the body's
degrees of freedom b̈ = T′ q̈ + b̈_off (the kernel's frame offsets, module docstring of
:mod:`raildyn.simulation.topology_kernel`). The specific force in car axes adds the frame's:
lateral f_y = (d̈_y + a_nc) cos φ + f_z0 sin φ ≈ d̈_y + a_nc + g φ, vertical
f_z − g = d̈_z − (d̈_y + a_nc) sin φ + f_z0 cos φ − g, with f_z0 = g cos αx − V²κ sin αx
(:mod:`raildyn.simulation.sensors`, the Talgo runs' convention). Neglected as there: the
frames' angular velocities in the point's motion and the longitudinal acceleration.
"""

from __future__ import annotations

import numpy as np

from ..contact import criteria as safety
from ..model.sensors import carbodies, resolve_body_sensors, sensor_stem
from ..model.topology import BODY_DOFS

__all__ = ["topology_dataset", "body_states", "body_sensor_accelerations", "DOF_UNITS",
           "add_coupling_outputs"]

DOF_UNITS = {"y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad"}
AXES = ("lateral", "vertical")


def body_states(system, run: dict):
    """Body degrees of freedom b and their accelerations b̈ at every output point.

    Parameters
    ----------
    system : TopologySystem
    run : dict
        Output of :func:`raildyn.simulation.integrate.integrate`.

    Returns
    -------
    b, bdd : ndarray (n_time, n_body_dofs)
        In the reduction's order (``system.reduction.index``) [m, rad], [m/s², rad/s²];
        b̈ = T′ q̈ + b̈_off (exact for the bodies without contact; a contact body's z and roll
        accelerations are left out, their Γ″ u̇² terms not rebuilt).
    """
    t = np.asarray(run["t"], float)
    _, acc, _ = system.unpack(np.asarray(run["xdot"], float))
    nb = system.data.nb
    b = np.zeros((t.size, nb))
    boff = np.zeros((t.size, nb))
    for k in range(t.size):
        system.diagnostics(t[k], run["x"][k])       # fills the kernel's body work arrays
        b[k] = system.data.w_b
        boff[k] = system.data.w_boffdd
    bdd = acc @ system._Tp.T + boff if t.size else boff
    return b, bdd


def _frames(system, t):
    """Frame kinematics at every body's station: (a_nc, f_z0, cant) each (n_time, n_bodies)."""
    from ..track.kinematics import frame_kinematics
    bodies = system.reduction.topology.bodies
    s0 = system.rear_position + np.array([b.x for b in bodies], float)
    g = system.data.gravity
    fk = frame_kinematics(system.alignment, s0, system.speed, t, g)
    fz0 = g * np.cos(fk.cant) - system.speed * fk.yaw_rate * np.sin(fk.cant)
    return fk.uncompensated_acceleration, fz0, fk.cant


def body_sensor_accelerations(system, b, bdd, frames, sensors) -> np.ndarray:
    """Specific force of every :class:`~raildyn.model.sensors.BodySensor` in car axes
    (module docstring): (n_time, n_sensors, 2), lateral f_y and vertical f_z − g [m/s²]."""
    red = system.reduction
    names = [bb.name for bb in red.topology.bodies]
    anc, fz0, _ = frames
    g = system.data.gravity
    out = np.zeros((b.shape[0], len(sensors), 2))

    def col(arr, body, dof):
        i = red.index.get((body, dof))
        return arr[:, i] if i is not None else np.zeros(arr.shape[0])

    for i, s in enumerate(sensors):
        k = names.index(s.body)
        phi = col(b, s.body, "roll")
        ay = col(bdd, s.body, "y") + col(bdd, s.body, "yaw") * s.x - col(bdd, s.body, "roll") * s.z
        az = col(bdd, s.body, "z") + col(bdd, s.body, "roll") * s.y - col(bdd, s.body, "pitch") * s.x
        py = ay + anc[:, k]
        pz = az + fz0[:, k]
        out[:, i, 0] = py * np.cos(phi) + pz * np.sin(phi)
        out[:, i, 1] = -py * np.sin(phi) + pz * np.cos(phi) - g
    return out


def topology_dataset(system, run: dict, sensors=None):
    """xarray Dataset of a topology run (module docstring).

    Parameters
    ----------
    system : TopologySystem
    run : dict
        Output of :func:`raildyn.simulation.integrate.integrate`.
    sensors : list, optional
        Carbody sensors (:func:`raildyn.model.sensors.resolve_body_sensors`); default the
        ends and centre of every carbody, 1 m above its floor; ``[]`` none.
    """
    import xarray as xr
    red = system.reduction
    topo = red.topology
    bodies = list(topo.bodies)
    names = [bb.name for bb in bodies]
    t = np.asarray(run["t"], float)
    V = system.speed
    g = system.data.gravity
    W, R = np.asarray(run["wheel"], float), np.asarray(run["rodal"], float)
    b, bdd = body_states(system, run)
    frames = _frames(system, t) if t.size else (np.zeros((0, len(bodies))),) * 3
    anc_b = frames[0]

    motion = np.full((t.size, len(bodies), len(BODY_DOFS)), np.nan)
    for (body, dof), i in red.index.items():
        motion[:, names.index(body), BODY_DOFS.index(dof)] = b[:, i]

    gears = list(system.contact_bodies)
    gear_y = [red.index[(name, "y")] for name in gears]
    s_gear = system.s0
    lead = float(np.max(s_gear))
    loads = np.asarray(system.model.axle_loads, float)
    Q, Y = W[..., 0], W[..., 1]
    q0 = 0.5 * loads[None, :, None]
    nadal = np.full((len(gears), 2), float(safety.nadal_limit(system.nadal_angle,
                                                              system.friction)))
    cars = carbodies(topo)
    ci = [names.index(c.name) for c in cars]
    car_roll = motion[:, ci, 2]
    car_anc = anc_b[:, ci]
    sens = resolve_body_sensors(topo, sensors)
    acc = body_sensor_accelerations(system, b, bdd, frames, sens)
    sname = [s.name for s in sens]
    # each carbody's own mid sensor (named after it: "powercar1.mid" on "power car 1")
    mid = [sname.index(f"{sensor_stem(c.name)}.mid") if f"{sensor_stem(c.name)}.mid" in sname
           else -1 for c in cars]
    car_lat = np.stack([acc[:, m, 0] if m >= 0 else np.full(t.size, np.nan) for m in mid], 1) \
        if cars else np.zeros((t.size, 0))
    car_vert = np.stack([acc[:, m, 1] if m >= 0 else np.full(t.size, np.nan) for m in mid],
                        1) if cars else np.zeros((t.size, 0))
    dims_w = ("time", "rodal", "wheel")

    def var(dims, data, units, long):
        return (dims, np.asarray(data, float), {"units": units, "long_name": long})

    wheel_cols = [("normal_force", 2, "N", "N, normal contact force"),
                  ("contact_angle", 3, "rad", "contact angle γ"),
                  ("longitudinal_creepage", 4, "1", "ξx"),
                  ("lateral_creepage", 5, "1", "ξy"),
                  ("spin_creepage", 6, "1/m", "ξsp"),
                  ("longitudinal_creep_force", 7, "N", "X"),
                  ("lateral_creep_force", 8, "N", "T, in the contact plane"),
                  ("spin_creep_moment", 9, "N*m", "M about the contact normal"),
                  ("contact_semi_axis_a", 10, "m", "Hertz a (rolling direction)"),
                  ("contact_semi_axis_b", 11, "m", "Hertz b (lateral)")]
    data_vars = {
        "body_motion": var(("time", "body", "dof"), motion, "m or rad (see dof_units)",
                           "degrees of freedom of every body in the track frame at its "
                           "station: y, z [m], roll, pitch, yaw [rad]; NaN: not a dof of "
                           "that body"),
        "rodal_lateral_displacement": var(("time", "rodal"), b[:, gear_y], "m",
                                          "running gear's lateral displacement u in the "
                                          "track frame at its station"),
        "rodal_lateral_displacement_to_rail": var(("time", "rodal"), R[:, :, 4], "m",
                                                  "u relative to the (perturbed) rail: "
                                                  "u − y_a + r0 θc on irregular track, "
                                                  "u − y_k on a kink (else u)"),
        "rodal_vertical_displacement": var(("time", "rodal"), R[:, :, 0], "m",
                                           "running gear's vertical w (contact constraint)"),
        "rodal_roll": var(("time", "rodal"), R[:, :, 1], "rad", "running gear's roll θ"),
        "rodal_yaw": var(("time", "rodal"), R[:, :, 2], "rad",
                         "running gear's yaw ψ relative to the track at its station"),
        "angle_of_attack": var(("time", "rodal"), R[:, :, 2], "rad",
                               "yaw of the running gear relative to the rail (= rodal_yaw)"),
        "uncompensated_acceleration": var(("time", "rodal"), R[:, :, 3], "m/s^2",
                                          "a_nc at the running gear, + to the left "
                                          "(eq. 5.27)"),
        "sum_lateral_force": var(("time", "rodal"), safety.sum_lateral_force(Y[:, :, 0],
                                                                              Y[:, :, 1]),
                                 "N", "ΣY, lateral force of the running gear on the track"),
        "prudhomme_limit": var(("rodal",), safety.prudhomme_limit(loads), "N",
                               "10 kN + P/3 (Prud'homme), P the static axle load"),
        "vertical_force": var(dims_w, Q, "N", "Q, vertical wheel force"),
        "lateral_force": var(dims_w, Y, "N", "Y, lateral wheel force on the rail, + towards "
                             "the field side"),
        "y_over_q": var(dims_w, safety.y_over_q(Y, Q), "1", "Y/Q, Y positive towards the "
                        "field side (the flanging wheel pushing its rail outwards)"),
        "nadal_limit": var(("rodal", "wheel"), nadal, "1",
                           "Nadal limit (tan γ − μ)/(1 + μ tan γ), γ the profile's largest "
                           "contact angle (flange angle), μ the run's (EN 14363 practice)"),
        "delta_q_over_q": var(dims_w, safety.delta_q_over_q(Q, q0), "1",
                              "ΔQ/Q = (Q0 − Q)/Q0, positive when the wheel is unloaded"),
        "coupling_offset": var(("rodal",), lead - s_gear, "m",
                               "distance of the running gear behind the leading one: its "
                               "track position is distance − offset"),
        "car_roll": var(("time", "car"), car_roll, "rad",
                        "carbody roll relative to the track frame at its centre"),
        "car_yaw": var(("time", "car"), motion[:, ci, 4], "rad",
                       "carbody yaw relative to the track at its centre"),
        "car_pitch": var(("time", "car"), motion[:, ci, 3], "rad", "carbody pitch"),
        "car_lateral_displacement": var(("time", "car"), motion[:, ci, 0], "m",
                                        "carbody centre of mass, lateral"),
        "car_lateral_acceleration": var(("time", "car"), car_lat, "m/s^2",
                                        "lateral specific force in car axes at the mid "
                                        "sensor (1 m above the floor, car centre): "
                                        "ÿ + a_nc + g φ"),
        "car_vertical_acceleration": var(("time", "car"), car_vert, "m/s^2",
                                         "vertical specific force in car axes at the mid "
                                         "sensor, static g removed"),
        "perceived_lateral_acceleration": var(("time", "car"), car_anc + g * car_roll,
                                              "m/s^2", "a_nc + g φ at the car centre, "
                                              "quasi-static (eq. 3.9)"),
        "car_offset": var(("car",), [lead - (system.rear_position + c.x) for c in cars], "m",
                          "distance of the carbody centre behind the leading running gear"),
    }
    for name, k, unit, long in wheel_cols:
        data_vars[name] = var(dims_w, W[..., k], unit, long)
    ds = xr.Dataset(
        data_vars=data_vars,
        coords={
            "time": ("time", t, {"units": "s"}),
            "distance": ("time", lead + V * t, {"units": "m", "long_name": "position of the "
                                                "leading running gear"}),
            "body": ("body", names),
            "body_kind": ("body", [bb.kind for bb in bodies]),
            "body_station": ("body", np.array([bb.x for bb in bodies], float),
                             {"units": "m", "long_name": "x of the body's centre of mass "
                              "from the consist's rear"}),
            "dof": ("dof", list(BODY_DOFS)),
            "dof_units": ("dof", [DOF_UNITS[d] for d in BODY_DOFS]),
            "rodal": ("rodal", np.arange(1, len(gears) + 1)),
            "running_gear_body": ("rodal", gears),
            "car": ("car", np.arange(1, len(cars) + 1)),
            "car_body": ("car", [c.name for c in cars]),
            "wheel": ("wheel", np.array(["left", "right"])),
        },
        attrs={"speed": float(V), "train": str(getattr(system.model.description, "name", "")),
               "track": system.track.name, "contact": system.contact,
               "creep_law": system.creep_law_name, "friction": float(system.friction),
               "nadal_angle": float(system.nadal_angle), "kernel": "topology",
               "model_notes": "; ".join(system.model.notes),
               "conventions": "x forward, y left, z up; bodies, running gears and cars "
                              "numbered from the rear; wheel forces are those of the rail on "
                              "the wheel unless stated"},
    )
    if sens:
        ds = ds.assign_coords(
            sensor=("sensor", sname), axis=("axis", list(AXES)),
            sensor_body=("sensor", [s.body for s in sens]),
            sensor_x=("sensor", np.array([s.x for s in sens], float),
                      {"units": "m", "long_name": "ahead of the body's centre of mass"}),
            sensor_y=("sensor", np.array([s.y for s in sens], float),
                      {"units": "m", "long_name": "left of the body's centre of mass"}),
            sensor_z=("sensor", np.array([s.z for s in sens], float),
                      {"units": "m", "long_name": "above the body's centre of mass"}))
        ds["sensor_acceleration"] = (("time", "sensor", "axis"), acc, {
            "units": "m/s^2",
            "long_name": "specific force at the sensor in car axes: lateral (+ left, a_nc "
                         "seen through the roll included) and vertical (+ up, static g "
                         "removed)"})
    _, _, s = system.unpack(np.asarray(run["x"], float))
    if s.shape[-1]:
        ds["internal_states"] = (("time", "internal"), np.asarray(s, float),
                                 {"units": "m", "long_name": "series-element states"})
    laws = getattr(system, "wheel_creep_laws", ())
    if any(law != system.creep_law_name for pair in laws for law in pair):
        # [nonlinear.creep_laws] gave some wheels their own law (attrs creep_law: the others')
        ds["wheel_creep_law"] = (("rodal", "wheel"), np.array(laws, dtype=str),
                                 {"long_name": "creep law of each wheel"})
    return ds


def add_coupling_outputs(ds, system, run: dict):
    """``ds`` of a Talgo set's topology run with the Talgo run's coupling variables
    (:mod:`raildyn.simulation.output`): ``coupling_lateral_displacement`` and
    ``coupling_vertical_displacement`` (time, coupling) [m], coupling E_j relative to the
    track under it.

    The set's coordinates y_j, z_j are coupling E_j's displacements written in the frame of
    its car (:func:`raildyn.model.builders.talgo.talgo_topology`: car j's rear, the last car's
    front), the frame at the car's centre s_c (module docstring of
    :mod:`raildyn.simulation.topology_kernel`). In the frame at the coupling's own station
    s_j the track centre line lies Y = ∫_{s_c}^{s_j} (αz(s) − αz(s_c)) ds to the side of the
    car frame's (½ κ (s_j − s_c)² on an arc; Simpson's rule, exact on arcs and clothoids), so
    y_j(track) = y_j − Y; the cant terms cancel for a point on the articulation line (the
    frames roll about the track centre line, the car's reference height is the articulation
    line's depth below its centre of mass); z_j is unchanged (no vertical curvature).
    """
    from ..track.alignment import heading
    names = list(system.model.coordinate_names)
    topo = system.reduction.topology
    ys = [i for i, nm in enumerate(names) if nm.startswith("y") and nm[1:].isdigit()]
    zs = [i for i, nm in enumerate(names) if nm.startswith("z") and nm[1:].isdigit()]
    n = len(ys)
    t = np.asarray(run["t"], float)
    q, _, _ = system.unpack(np.asarray(run["x"], float))
    cars = carbodies(topo)
    gears = [bb for bb in topo.bodies if bb.kind == "rodal"]
    V = system.speed
    yy = np.array(q[:, ys], float, copy=True)
    for j in range(n):
        car = cars[min(j, n - 2)]
        s_c = system.rear_position + car.x + V * t
        s_j = system.rear_position + gears[j].x + V * t
        s_m = 0.5 * (s_c + s_j)
        # (compiled: the Python form took 0.45 s for a 6 s run of the 13-car set)
        ang = heading(system.alignment, np.concatenate([s_c, s_m, s_j])).reshape(3, -1)
        yy[:, j] -= (s_j - s_c) / 6.0 * (4.0 * (ang[1] - ang[0]) + (ang[2] - ang[0]))
    ds = ds.assign_coords(coupling=("coupling", np.arange(1, n + 1)))
    ds["coupling_lateral_displacement"] = (("time", "coupling"), yy, {
        "units": "m", "long_name": "lateral displacement y of coupling E_j relative to the "
        "track under it"})
    ds["coupling_vertical_displacement"] = (("time", "coupling"), np.asarray(q[:, zs], float),
                                            {"units": "m", "long_name": "vertical "
                                             "displacement z of coupling E_j"})
    return ds
