"""Design optimisation: analytic gradients against finite differences, known optima, infeasible
problems, robust and multi-start options, the design file, bad input."""

import tomllib

import numpy as np
import pytest
import scipy.optimize

import raildyn
from raildyn.errors import InputError
from raildyn.linear.body_labels import label_matches
from raildyn.model.assembly import Model
from raildyn.optimisation import optimise, parse_problem
from raildyn.optimisation.core import Evaluator, train_builders
from raildyn.optimisation.problem import Problem, Variable
from raildyn.optimisation.quantities import parse_quantity
from raildyn.spec.toml_edit import replace_values

from ..conftest import EXAMPLES

RIG = EXAMPLES / "wheelset_rig.toml"
END = {"condition": "restrained", "lateral_stiffness": 2e6, "lateral_damping": 2e5,
       "yaw_stiffness": 5e7, "yaw_damping": 1e6}
RESTRAINED = {f"{e}.{k}": v for e in ("rear_end", "front_end") for k, v in END.items()}


def _fd_check(ev, u, h=1e-6, rtol=1e-4):
    """Analytic df/du, dg/du against central differences of the evaluations."""
    e0 = ev(u)
    for j in range(len(u)):
        up, um = u.copy(), u.copy()
        up[j] += h
        um[j] -= h
        ep, em = ev(up), ev(um)
        fd_f = (ep.f - em.f) / (2 * h)
        fd_g = (ep.g - em.g) / (2 * h)
        scale_f = max(abs(fd_f), 1e-3 * max(1.0, abs(e0.f)))
        assert abs(e0.df[j] - fd_f) <= rtol * scale_f, (j, e0.df[j], fd_f)
        for k in range(len(fd_g)):
            scale = max(abs(fd_g[k]), 1e-3 * np.abs(fd_g).max(), 1e-9)
            assert abs(e0.dg[k, j] - fd_g[k]) <= rtol * scale, (e0.labels[k], j,
                                                                  e0.dg[k, j], fd_g[k])


@pytest.fixture(scope="module")
def five_car():
    return raildyn.load(EXAMPLES / "talgo_like_5.toml")


def test_damping_and_frequency_gradients_equal_central_differences(five_car):
    """ζ_KS per speed (oscillatory and all modes), the frequency band of the carbody lateral
    modes and the log change: analytic gradients (left/right eigenvectors) = central FD to
    1e-4 relative. Variables include a mass (dE/dp ≠ 0) and a contact angle (enters the
    matrices nonlinearly)."""
    prob = {"fixed": RESTRAINED,
            "variables": [
                {"path": "intercar_types.standard.yaw_stiffness", "lower": 2e5, "upper": 1e8,
                 "scale": "log"},
                {"path": "suspensions.air.lateral_damping", "lower": 2e3, "upper": 8e4,
                 "scale": "log"},
                {"path": "cars.intermediate.mass", "lower": 1e4, "upper": 2e4},
                {"path": "contact.gamma0", "lower": 0.05, "upper": 0.3}],
            "objective": {"kind": "damping", "speeds": [20.0, 45.0], "modes": "all"},
            "constraints": [
                {"kind": "damping", "speeds": [15.0, 40.0, 60.0], "minimum": 0.05},
                {"kind": "frequency", "mode": "car lateral", "speed": 30.0, "minimum": 0.3,
                 "maximum": 3.0},
                {"kind": "change", "maximum": 4.0}]}
    problem = parse_problem(prob, five_car)
    ev = Evaluator(problem, train_builders(five_car, problem))
    for u in (np.array([0.35, 0.6, 0.4, 0.3]), np.array([0.7, 0.2, 0.8, 0.6])):
        _fd_check(ev, u)


def test_gradients_with_internal_states_of_series_dampers():
    """The lateral model (thesis §5.7) has series damper strokes as internal states (the
    descriptor's identity block): gradients w.r.t. a damping and a series stiffness (which
    enters Sq, Ss nonlinearly) still equal central differences."""
    lateral = raildyn.load(EXAMPLES / "talgo_like_13_lateral.toml")
    prob = {"variables": [
        {"path": "lateral_model.air_springs.lateral_damping", "lower": 2e3, "upper": 8e4,
         "scale": "log"},
        {"path": "lateral_model.dampers.series_stiffness", "lower": 1e6, "upper": 2e7,
         "scale": "log"}],
        "objective": {"kind": "damping", "speeds": [30.0, 60.0]},
        "constraints": [{"kind": "damping", "speeds": [20.0, 50.0], "minimum": 0.05}]}
    problem = parse_problem(prob, lateral)
    ev = Evaluator(problem, train_builders(lateral, problem))
    assert ev.builders[0](dict(zip(problem.paths, [1e4, 5e6]))).n_internal > 0
    _fd_check(ev, np.array([0.4, 0.5]))
    _fd_check(ev, np.array([0.8, 0.2]))


def test_critical_speed_gradient_equals_central_differences():
    """dV_c/dp from the implicit function σ(V_c, p) = 0 (rig, two parameters)."""
    rig = raildyn.load(RIG)
    prob = {"variables": [
        {"path": "rig.yaw_stiffness", "lower": 1e6, "upper": 1e8, "scale": "log"},
        {"path": "rig.lateral_stiffness", "lower": 5e5, "upper": 8e6, "scale": "log"}],
        "objective": {"kind": "critical_speed", "speeds": "40:200:5", "target": 150.0},
        "constraints": [{"kind": "critical_speed", "speeds": "40:200:5", "minimum": 100.0}]}
    problem = parse_problem(prob, rig)
    ev = Evaluator(problem, train_builders(rig, problem))
    _fd_check(ev, np.array([0.5, 0.5]))
    _fd_check(ev, np.array([0.45, 0.7]))
    assert all(40 < ev(u).values[0] < 200 for u in ([0.5, 0.5], [0.45, 0.7]))   # crossings


def test_critical_speed_of_a_car_with_an_undamped_mode():
    """The Cooperrider car's bogie pitch is undamped (DYTSI's primary has no dampers): its σ
    is round-off, ±1e-14, at every speed. The optimiser's V_c treats it as neutral, as
    raildyn.stability does: on 20–160 m/s it equals the stability sweep's 108.41 m/s (it had
    read the +1e-14 at 20 m/s as "unstable at the lowest speed" and extrapolated to 1e14
    m/s); over 20–100 m/s, stable, the first-order extrapolation from the mode that crosses
    first gives V_c within 1 % of it (the least-stable mode, a speed-independent one, gave
    the range's end with no gradient); the objective is reported in m/s."""
    coop = raildyn.load(EXAMPLES / "cooperrider_car.toml")
    vc_sweep = raildyn.stability(coop, "20:160:1", tolerance=1e-6).critical_speed
    var = [{"path": "secondary_types.cooperrider.cx", "lower": 2e4, "upper": 5e5,
            "scale": "log"}]
    for speeds, rel, text in (("20:160:5", 1e-6, "critical speed found"),
                              ("20:100:5", 1e-2, "stable over the range (V_c extrapolated)")):
        problem = parse_problem({"variables": var, "objective": {
            "kind": "critical_speed", "speeds": speeds}, "constraints": [
            {"kind": "critical_speed", "speeds": speeds, "minimum": 50.0}]}, coop)
        ev = Evaluator(problem, train_builders(coop, problem))
        u = ev.unit([1.66669e5])
        assert ev(u).values[0] == pytest.approx(vc_sweep, rel=rel)
        assert ev.describe_objective(u) == f"V_c {ev(u).values[0]:.4g} m/s, {text}"
    _fd_check(ev, u, rtol=1e-3)


def _sdof(values):
    """One mass on a spring and a damper: m ẍ + c ẋ + k x = 0 (m = 2 kg, k = 800 N/m)."""
    z = np.zeros((1, 1))
    return Model(description=None, coordinate_names=("x",), elements=(),
                 M=np.array([[2.0]]), K=np.array([[800.0]]), D0=np.array([[values["c"]]]),
                 D1=z, G=z, Sf=np.zeros((1, 0)), Sq=np.zeros((0, 1)), Ss=np.zeros((0, 0)),
                 axle_loads=np.zeros(0), geometry=None)


def test_single_dof_damping_for_a_target_damping_ratio():
    """Least change of c with ζ ≥ 0.15: the optimum is ζ = c/(2√(km)) = 0.15 exactly, i.e.
    c = 0.3 √(800·2) = 12 N·s/m, found to 1e-4 from c0 = 4 (ζ = 0.05)."""
    problem = Problem(
        variables=(Variable("c", 0.5, 100.0, "log", 1.0, 4.0),),
        objective=parse_quantity({"kind": "change"}, "objective", "objective"),
        constraints=(parse_quantity({"kind": "damping", "speeds": [10.0], "modes": "all",
                                     "minimum": 0.15}, "constraints[0]", "constraint"),),
        fixed={}, cases=(("nominal", {}),))
    result = optimise(None, problem, builders=[_sdof])
    assert result.status == "converged"
    assert result.values[0] == pytest.approx(12.0, rel=1e-4)
    assert result.constraints["damping (all)"]["value"] == pytest.approx(0.15, rel=1e-4)
    _fd_check(Evaluator(problem, [_sdof]), np.array([0.4]))


def test_history_figure_has_a_margin_panel_only_with_constraints():
    """The history figure's constraint-margin panel is drawn for a constrained problem and
    left out without constraints (it was an empty panel)."""
    from raildyn.plotting.optimisation import plot_optimisation
    damping = {"kind": "damping", "speeds": [10.0], "modes": "all"}
    variables = (Variable("c", 0.5, 100.0, "log", 1.0, 4.0),)
    constrained = Problem(
        variables=variables, objective=parse_quantity({"kind": "change"}, "objective",
                                                      "objective"),
        constraints=(parse_quantity({**damping, "minimum": 0.15}, "constraints[0]",
                                    "constraint"),), fixed={}, cases=(("nominal", {}),))
    free = Problem(variables=variables,
                   objective=parse_quantity(damping, "objective", "objective"),
                   constraints=(), fixed={}, cases=(("nominal", {}),))
    labels = {}
    for name, problem in (("constrained", constrained), ("free", free)):
        fig = plot_optimisation(optimise(None, problem, builders=[_sdof]), "history")
        labels[name] = [ax.get_ylabel() for ax in fig.axes]
    assert len(labels["constrained"]) == 3 and "margin" in labels["constrained"][1]
    assert len(labels["free"]) == 2 and not any("margin" in t for t in labels["free"])
    assert labels["free"][-1] == "|df/du|"


def _rig_yaw_for(vc_target, overrides=None):
    """kψ giving the rig the critical speed V_c, solved independently: brentq on the linear
    stability sweep's critical speed (raildyn.stability); stable up to 200 m/s counts as
    V_c = 200 m/s, above every target here."""
    def vc(k):
        s = raildyn.stability(raildyn.load(RIG, {**(overrides or {}), "rig.yaw_stiffness": k}),
                              "40:200:2", tolerance=1e-7)
        return (s.critical_speed or 200.0) - vc_target
    return scipy.optimize.brentq(vc, 3e6, 2e7, xtol=1.0, rtol=1e-10)


@pytest.mark.parametrize("method", ["SLSQP", "trust-constr"])
def test_rig_yaw_stiffness_for_a_target_critical_speed(method):
    """Least change with V_c ≥ 130 m/s, and the objective 'reach 130 m/s': both find the kψ
    of the independent solution to 1e-4, with either scipy method."""
    k_ref = _rig_yaw_for(130.0)
    rig = raildyn.load(RIG)
    var = [{"path": "rig.yaw_stiffness", "lower": 1e6, "upper": 1e8, "scale": "log"}]
    opt = {"method": method}
    r1 = optimise(rig, {"variables": var, "objective": {"kind": "change"}, "optimiser": opt,
                        "constraints": [{"kind": "critical_speed", "speeds": "40:200:5",
                                         "minimum": 130.0}]})
    r2 = optimise(rig, {"variables": var, "optimiser": opt,
                        "objective": {"kind": "critical_speed", "speeds": "40:200:5",
                                      "target": 130.0}})
    for r in (r1, r2):
        assert r.status == "converged", r.status
        assert r.values[0] == pytest.approx(k_ref, rel=1e-4)
    assert r1.constraints["critical speed"]["value"] == pytest.approx(130.0, rel=2e-5)
    assert r1.nominal_constraints["critical speed"]["value"] == pytest.approx(112.8, abs=0.1)


def test_frequency_band_met_with_the_least_change(five_car):
    """Lowest carbody-lateral frequency at 30 m/s ≥ 0.25 Hz (0.21 Hz nominal) by the air
    springs' lateral stiffness alone: at the optimum `raildyn.modes` of the design, labelled
    on its own, puts the lowest 'car lateral' mode at 0.25 Hz (the constraint is active)."""
    r = optimise(five_car, {"fixed": RESTRAINED,
                            "variables": [{"path": "suspensions.air.lateral_stiffness",
                                           "lower": 2e4, "upper": 1e6, "scale": "log"}],
                            "objective": {"kind": "change"},
                            "constraints": [{"kind": "frequency", "mode": "car lateral",
                                             "speed": 30.0, "minimum": 0.25}]})
    assert r.status == "converged"
    modes = raildyn.modes(raildyn.load(EXAMPLES / "talgo_like_5.toml",
                                       {**RESTRAINED, **r.variables}), 30.0)
    f = [fi for lab, fi in zip(modes.labels, modes.frequencies)
         if label_matches("car lateral", lab) and fi > 1e-3]
    assert min(f) == pytest.approx(0.25, rel=1e-6)
    assert r.nominal_constraints['frequency of "car lateral"']["value"] < 0.22


def test_infeasible_problem_names_its_reason_and_gives_the_least_violating_design():
    """V_c ≥ 130 m/s with kψ ≤ 8e6 N·m/rad cannot be met (V_c grows with kψ; 112.8 m/s at
    1e7): the status names the constraint; the design is the one of least violation, the
    upper bound."""
    rig = raildyn.load(RIG)
    r = optimise(rig, {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                      "upper": 8e6, "scale": "log"}],
                       "objective": {"kind": "change"},
                       "constraints": [{"kind": "critical_speed", "speeds": "40:200:2",
                                        "minimum": 130.0}]})
    assert r.status.startswith("infeasible: 'critical speed' cannot be met"), r.status
    assert r.status.endswith("required V_c >= 130 m/s)")
    assert not r.feasible
    assert r.values[0] == pytest.approx(8e6, rel=1e-6)
    vc_upper = raildyn.stability(raildyn.load(RIG, {"rig.yaw_stiffness": 8e6}), "40:200:1",
                                 tolerance=1e-3).critical_speed
    assert r.constraints["critical speed"]["value"] == pytest.approx(vc_upper, abs=2e-3)
    assert vc_upper < 130.0


def test_robust_design_holds_for_every_conicity():
    """V_c ≥ 120 m/s for contact angles γ0 = 0.12 and 0.18 (new and worn profiles; the second
    given as its Joly conicity): the design is the kψ that the harder case needs (γ0 = 0.18
    lowers V_c), found to 1e-4."""
    from raildyn.contact.linear import joly_equivalent_conicity
    rig = raildyn.load(RIG)
    c = rig.contact
    worn = joly_equivalent_conicity(0.18, c.e0, c.r0, c.rho_wheel, c.rho_rail)
    cases = [{"name": "new", "overrides": {"contact.gamma0": 0.12}},
             {"name": "worn", "conicity": worn}]
    problem = parse_problem({"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                            "upper": 1e8}], "objective": {"kind": "change"},
                             "robust": cases}, rig)
    assert problem.cases[1][1]["contact.gamma0"] == pytest.approx(0.18, rel=1e-12)
    r = optimise(rig, {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                      "upper": 1e8, "scale": "log"}],
                       "objective": {"kind": "change"}, "robust": cases,
                       "constraints": [{"kind": "critical_speed", "speeds": "40:200:5",
                                        "minimum": 120.0}]})
    assert r.status == "converged"
    need = [_rig_yaw_for(120.0, {"contact.gamma0": g}) for g in (0.12, 0.18)]
    assert r.values[0] == pytest.approx(max(need), rel=1e-4)
    assert need[1] > need[0]


def test_multi_start_on_the_executor_reports_the_best_feasible():
    """Three starts (nominal + 2 Latin-hypercube points) in two worker processes: every start
    reaches the single optimum; the reported one is feasible."""
    rig = raildyn.load(RIG)
    r = optimise(rig, {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                      "upper": 1e8, "scale": "log"}],
                       "objective": {"kind": "change"},
                       "constraints": [{"kind": "critical_speed", "speeds": "40:200:5",
                                        "minimum": 130.0}],
                       "optimiser": {"starts": 3, "seed": 1}}, workers=2)
    assert len(r.starts) == 3 and sum(s["reported"] for s in r.starts) == 1
    assert all(s["feasible"] for s in r.starts)
    best = min(s["objective"] for s in r.starts)
    assert r.objective == pytest.approx(best, rel=1e-9)


def test_iteration_limit_is_a_named_status():
    """One SLSQP iteration cannot reach the rig's optimum (its first step overshoots to the
    upper bound, feasible): the status says so instead of 'converged'."""
    rig = raildyn.load(RIG)
    r = optimise(rig, {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                      "upper": 1e8, "scale": "log"}],
                       "objective": {"kind": "change"}, "optimiser": {"max_iterations": 1},
                       "constraints": [{"kind": "critical_speed", "speeds": "40:200:5",
                                        "minimum": 130.0}]})
    assert r.status == "iteration limit reached"
    assert r.feasible and r.values[0] > _rig_yaw_for(130.0) * 1.01


def test_design_file_keeps_the_original_and_loads_back(tmp_path):
    rig = raildyn.load(RIG)
    r = optimise(rig, {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6,
                                      "upper": 1e8, "scale": "log"}],
                       "objective": {"kind": "change"},
                       "constraints": [{"kind": "critical_speed", "speeds": "40:200:5",
                                        "minimum": 125.0}]}, out=tmp_path)
    text = (tmp_path / "wheelset_rig_optimised.toml").read_text()
    original = RIG.read_text()
    kept = [ln for ln in original.splitlines() if "yaw_stiffness" not in ln]
    assert all(ln in text.splitlines() for ln in kept)         # comments and layout kept
    line = next(ln for ln in text.splitlines() if ln.startswith("yaw_stiffness"))
    assert "k_psi, N*m/rad | was 1.0e7; raildyn optimise" in line
    back = raildyn.load(tmp_path / "wheelset_rig_optimised.toml")
    assert back.yaw_stiffness == r.values[0]
    vc = raildyn.stability(back, "60:200:1", tolerance=1e-4).critical_speed
    assert vc >= 125.0 - 1e-3


def test_replace_values_adds_missing_keys_and_tables():
    text = "# top\nname = \"x\"\n\n[a]\nk = 1.0   # stiffness, N/m\n\n[b.c]\nm = 2\n"
    out = replace_values(text, {"a.k": 3.5, "a.d": 0.5, "b.c.m": 4.0, "e.cond": "restrained",
                                "name": "x"}, note="test")
    data = tomllib.loads(out)
    assert data == {"name": "x", "a": {"k": 3.5, "d": 0.5}, "b": {"c": {"m": 4.0}},
                    "e": {"cond": "restrained"}}
    assert "k = 3.5  # stiffness, N/m | was 1.0; test" in out and "# top" in out
    assert 'name = "x"\n' in out and "m = 4.0  # was 2; test" in out   # unchanged: untouched


@pytest.mark.parametrize("change, path, words", [
    ({"variables": [{"path": "rig.yaw_stiffness", "lower": 1e8, "upper": 1e6}]},
     "variables[0].upper", "lower < upper"),
    ({"variables": [{"path": "rig.yaw_stiffness", "lower": 0.0, "upper": 1e6,
                     "scale": "log"}]}, "variables[0].lower", "lower > 0"),
    ({"variables": [{"path": "rig.yaw_stifness", "lower": 1e6, "upper": 1e8}]},
     "variables[0].path", "not in the description"),
    ({"variables": [{"path": "rig.wheels", "lower": 1e6, "upper": 1e8}]},
     "variables[0].path", "numeric"),
    ({"variables": [{"path": "rig.yaw_stiffness", "lower": -1e6, "upper": 1e8}]},
     "variables[0].lower", "not valid"),
    ({"constraints": [{"kind": "critical_speed", "speeds": "40:200:5", "minimum": "high"}]},
     "constraints[0].minimum", "expected a number"),
    ({"constraints": [{"kind": "critical_speed", "speeds": "40:200:5"}]},
     "constraints[0].minimum", "missing"),
    ({"objective": {"kind": "nmv", "speed": 25.0}}, "objective.sensor", "missing"),
    ({"objective": {"kind": "comfort"}}, "objective.kind", "expected one of"),
    ({"optimiser": {"method": "Nelder-Mead"}}, "optimiser.method", "SLSQP"),
    ({"robust": [{"name": "worn", "conicity": 5.0}]}, "robust[0].conicity", "spans"),
    ({"robust": [{"name": "worn", "overrides": {"contact.gama0": 0.2}}]},
     "robust 'worn': contact.gama0", "unknown key"),
    ({"fixed": {"rig.mass": "heavy"}}, "fixed: rig.mass", "expected a number"),
])
def test_bad_problems_raise_input_errors_naming_the_field(change, path, words):
    rig = raildyn.load(RIG)
    prob = {"variables": [{"path": "rig.yaw_stiffness", "lower": 1e6, "upper": 1e8}],
            "objective": {"kind": "change"}, **change}
    with pytest.raises(InputError) as exc:
        parse_problem(prob, rig)
    assert exc.value.path == path and words in exc.value.message, (exc.value.path,
                                                                   exc.value.message)


def test_response_rms_and_mean_comfort_gradients_equal_central_differences(five_car):
    """The linear-response quantities (raildyn.optimisation.response): r.m.s. of a floor
    acceleration (plain and EN 12299 Wd-weighted) and of a wheel–rail force, and the N_MV of a
    sensor on B176-high at 25 m/s — adjoint gradients (one LU per frequency, the state-space
    matrices' central differences) = central FD of the recomputed response to 1e-4 relative."""
    prob = {"fixed": RESTRAINED,
            "variables": [
                {"path": "intercar_types.standard.yaw_stiffness", "lower": 2e5, "upper": 1e8,
                 "scale": "log"},
                {"path": "suspensions.air.lateral_damping", "lower": 2e3, "upper": 8e4,
                 "scale": "log"},
                {"path": "suspensions.air.vertical_damping", "lower": 5e3, "upper": 1e5,
                 "scale": "log"}],
            "objective": {"kind": "nmv", "sensor": "car3.mid", "speed": 25.0},
            "constraints": [
                {"kind": "rms", "output": "car3.mid.ay", "speed": 25.0, "maximum": 1.0},
                {"kind": "rms", "output": "car2.front.az", "speed": 25.0, "weighting": "Wb",
                 "maximum": 1.0},
                {"kind": "rms", "output": "gear3.wheel_rail_lateral_force", "speed": 25.0,
                 "track_psd": "FRA-6", "maximum": 1e5}]}
    problem = parse_problem(prob, five_car)
    ev = Evaluator(problem, train_builders(five_car, problem))
    _fd_check(ev, np.array([0.4, 0.5, 0.5]), h=1e-5)


def test_response_objective_lowers_the_comfort_index(five_car):
    """Minimising N_MV of the mid-car sensor over the air-spring lateral and vertical damping
    (restrained 5-car set, 25 m/s, B176-high, ζ ≥ 0.02 kept): the optimum is below the nominal
    N_MV, and the design re-analysed with raildyn.response gives the reported value (the
    response quantity is the linear response's N_MV without the 95th-percentile factor)."""
    from raildyn.indicators.comfort import mean_comfort_from_psd
    prob = {"fixed": RESTRAINED,
            "variables": [
                {"path": "suspensions.air.lateral_damping", "lower": 2e3, "upper": 8e4,
                 "scale": "log"},
                {"path": "suspensions.air.vertical_damping", "lower": 5e3, "upper": 1e5,
                 "scale": "log"}],
            "objective": {"kind": "nmv", "sensor": "car3.mid", "speed": 25.0},
            "constraints": [{"kind": "damping", "speeds": [25.0], "minimum": 0.02}]}
    res = optimise(five_car, prob, progress=False)
    assert res.status == "converged"
    assert res.objective < res.nominal_objective
    design = raildyn.load(EXAMPLES / "talgo_like_5.toml",
                          {**RESTRAINED, **dict(zip(res.paths, res.values))})
    r = raildyn.response(design, 25.0, track_psd="B176-high")
    assert mean_comfort_from_psd(*r.sensor_psd("car3.mid")) == pytest.approx(
        res.objective, rel=1e-6)
