"""A conventional car on two two-axle bogies with solid wheelsets, built in the tests with the
topology API (``raildyn.model.topology``): 1 carbody, 2 bogie frames, 4 wheelsets; primary
suspension per axlebox and secondary per side as linear spring–dampers, linear wheel–rail
contact. Representative passenger-car parameters (of the order of the Manchester benchmark
vehicle's; nothing here is tuned to a result)."""

from dataclasses import dataclass

from raildyn.contact.linear import joly_geometry
from raildyn.model.builders import model_from_topology
from raildyn.model.kinds import check_params
from raildyn.model.topology import Body, Connection, Constraint, Coordinate, Marker, Topology
from raildyn.model.track_inputs import track_rows
from raildyn.spec.train import LinearContact

CONTACT = LinearContact(r0=0.46, e0=0.75, gamma0=0.05, rho_wheel=1.0, rho_rail=0.3,
                        f11=8.0e6, f22=7.0e6, f23=1.0e4, f33=50.0)
CAR_LENGTH = 24.0            # m
PIVOT = 9.5                  # m, bogie pivot from the car's centre
SEMI_WHEELBASE = 1.28        # m
SPRING_Y = 1.0               # m, lateral half-distance of the springs
H_CAR, H_BOGIE = 1.8, 0.6    # m, centres of mass above the rail


@dataclass(frozen=True)
class Description:
    name: str = "test bogie car"
    source: str | None = None


def _sd(name, a, ma, b, mb, station, **k):
    params = check_params("spring_damper", {**{f"{p}{x}": 0.0 for p in "kc" for x in "xyz"},
                                            **k}, name)
    return Connection(name, "spring_damper", a, ma, b, mb, params=params, station=station)


def bogie_car_topology(primary_kx=3.0e7, bogie2_yaw_inertia=3.1e3) -> Topology:
    """``primary_kx`` [N/m]: one value, or one per wheelset (rear to front); the bogie frames'
    yaw inertia [kg·m²] of bogie 2. Bodies ``car 1``, ``bogie 1``/``2`` (rear, front),
    ``wheelset 1``–``4`` (from the rear); independent coordinates: every body's own free degrees of freedom (the wheelsets' roll and
    vertical follow the contact)."""
    x_car = 0.5 * CAR_LENGTH
    x_bogie = (x_car - PIVOT, x_car + PIVOT)
    sides = (("left", SPRING_Y), ("right", -SPRING_Y))
    car = Body("car 1", "car", 32000.0, (5.6e4, 1.97e6, 1.97e6), x=x_car, height=H_CAR,
               markers=tuple(Marker(f"sec {k + 1} {s}", (-PIVOT, PIVOT)[k], y, 0.9 - H_CAR)
                             for k in range(2) for s, y in sides)
               + (Marker("rear", -0.5 * CAR_LENGTH, 0.0, 0.0),
                  Marker("front", 0.5 * CAR_LENGTH, 0.0, 0.0)))
    bogies, wheelsets = [], []
    for k in range(2):
        bogies.append(Body(
            f"bogie {k + 1}", "bogie", 2600.0, (1.7e3, 1.5e3, (3.1e3, bogie2_yaw_inertia)[k]),
            x=x_bogie[k], height=H_BOGIE,
            markers=tuple(Marker(f"sec {s}", 0.0, y, 0.9 - H_BOGIE) for s, y in sides)
            + tuple(Marker(f"prim {a + 1} {s}", (-SEMI_WHEELBASE, SEMI_WHEELBASE)[a], y,
                           CONTACT.r0 - H_BOGIE) for a in range(2) for s, y in sides)))
        for a in range(2):
            j = 2 * k + a
            wheelsets.append(Body(
                f"wheelset {j + 1}", "wheelset", 1800.0, (1.1e3, 0.0, 1.1e3),
                dofs=("y", "z", "roll", "yaw"), station=j,
                x=x_bogie[k] + (-SEMI_WHEELBASE, SEMI_WHEELBASE)[a], height=CONTACT.r0,
                spin_inertia=170.0, wheel_radius=CONTACT.r0,
                markers=tuple(Marker(f"box {s}", 0.0, y, 0.0) for s, y in sides)))
    geo = joly_geometry(CONTACT.gamma0, CONTACT.e0, CONTACT.r0, CONTACT.rho_wheel,
                        CONTACT.rho_rail)
    kx = tuple(primary_kx) if hasattr(primary_kx, "__len__") else (primary_kx,) * 4
    constraints, coords, conns = [], [], []
    for j, w in enumerate(wheelsets):
        rows = track_rows(j, 4, geo, CONTACT.e0, CONTACT.r0)
        constraints.append(Constraint(f"contact {j + 1} vertical", (((w.name, "z"), 1.0),),
                                      rows["level"], kind="contact"))
        constraints.append(Constraint(
            f"contact {j + 1} roll", (((w.name, "roll"), 1.0), ((w.name, "y"), -geo.roll_slope)),
            rows["theta"], kind="contact"))
        coords += [Coordinate(f"{w.name} {d}", (((w.name, d), 1.0),), "m" if d == "y" else "rad")
                   for d in ("y", "yaw")]
        conns.append(Connection(f"contact {j + 1}", "wheel_rail_contact", w.name, "", "track",
                                station=j))
    for b in [car] + bogies:
        coords += [Coordinate(f"{b.name} {d}", (((b.name, d), 1.0),),
                              "m" if d in ("y", "z") else "rad") for d in b.dofs]
    for k, bg in enumerate(bogies):
        for s, _ in sides:
            conns.append(_sd(f"secondary {k + 1} {s}", car.name, f"sec {k + 1} {s}", bg.name,
                             f"sec {s}", 2 * k, kx=1.6e5, ky=1.6e5, kz=4.3e5, cy=3.0e4,
                             cz=2.0e4, cx=6.0e4))
            for a in range(2):
                w = wheelsets[2 * k + a]
                conns.append(_sd(f"primary {w.name} {s}", bg.name, f"prim {a + 1} {s}", w.name,
                                 f"box {s}", 2 * k + a, kx=kx[2 * k + a], ky=4.0e6, kz=1.2e6,
                                 cz=4.0e3))
    return Topology((car, *bogies, *wheelsets), tuple(conns), tuple(constraints),
                    tuple(coords), 4)


def bogie_car_model(**kw):
    geo = joly_geometry(CONTACT.gamma0, CONTACT.e0, CONTACT.r0, CONTACT.rho_wheel,
                        CONTACT.rho_rail)
    return model_from_topology(Description(), bogie_car_topology(**kw), contact=CONTACT,
                               geometry=geo, solid=(True,) * 4, gravity=9.81)
