"""The differentiable inner loop: soft's gradient, scipy on it, and the OpenMDAO component."""

import numpy as np
import pytest
import scipy.optimize

import octcd

BASE = octcd.Design.base().to_array(octcd.PAPER_VARS)


@pytest.fixture(scope="module")
def field(data):
    return octcd.read_currents(data["csv"])


@pytest.mark.parametrize("objective", ["power", "power_to_weight"])
def test_the_gradient_is_the_finite_difference(field, objective):
    x = BASE * np.array([0.9, 0.95, 0.8])
    value, gradient = octcd.soft(field, x, objective=objective)
    for i in range(3):
        h = 1e-4 * x[i]
        up, down = x.copy(), x.copy()
        up[i] += h
        down[i] -= h
        fd = (octcd.soft(field, up, objective=objective)[0] - octcd.soft(field, down, objective=objective)[0]) / (2 * h)
        assert gradient[i] == pytest.approx(fd, rel=1e-4, abs=1e-9 * abs(value)), (i, gradient, fd)


def test_soft_agrees_with_plan_soft(field):
    design = octcd.Design(19.0, 650.0, 30.0)
    value, gradient = octcd.soft(field, design, vars=["d", "pg", "nu", "cable"])
    result = octcd.plan(field, design, planner="soft")
    assert value == result.soft_kw
    assert gradient[0] == result.gradient["d_kw_per_m"]
    assert gradient.shape == (4,)


def test_a_planners_soft_is_softs(field):
    held = octcd.Planner(field, planner="dp")
    points = [BASE * np.array([0.9, 0.95, 0.8]), BASE, BASE * np.array([1.05, 0.5, 0.3])]
    for x in points + points[::-1]:  # the kept workspace leaks nothing between calls
        for objective in ("power", "power_to_weight"):
            value, gradient = held.soft(x, objective=objective)
            want_value, want_gradient = octcd.soft(field, x, objective=objective)
            assert value == want_value
            np.testing.assert_array_equal(gradient, want_gradient)
    value, gradient = held.soft(octcd.Design(19.0, 650.0, 30.0, 800.0), vars="cable,d")
    want = octcd.soft(field, octcd.Design(19.0, 650.0, 30.0, 800.0), vars=["cable", "d"])
    assert value == want[0] and list(gradient) == list(want[1])


def test_a_planner_shared_by_threads_gives_each_its_own_answer(field):
    from concurrent.futures import ThreadPoolExecutor

    held = octcd.Planner(field)
    points = [BASE * (0.5 + 0.05 * i) for i in range(12)]
    serial = [held.soft(x) for x in points]
    with ThreadPoolExecutor(2) as pool:
        threaded = list(pool.map(held.soft, points))
    for (value, gradient), (want, want_gradient) in zip(threaded, serial):
        assert value == want
        np.testing.assert_array_equal(gradient, want_gradient)


def negated(field):
    """-S/m_t and its gradient, in units of the baseline (scipy minimizes): the field put on
    the planning grid once, by a Planner."""
    held = octcd.Planner(field)

    def fun(u):
        value, gradient = held.soft(u * BASE, objective="power_to_weight")
        return -value * 1e6, -gradient * BASE * 1e6

    return fun


def test_scipy_lbfgsb_and_the_polish_reach_octcds_optimum(field):
    box = [(0.1, 1.1)] * 3
    found = scipy.optimize.minimize(negated(field), np.ones(3), jac=True, method="L-BFGS-B", bounds=box)
    assert found.success, found.message
    polished = octcd.polish(field, found.x * BASE)
    own = octcd.optimize(field, "lbfgs").best.best
    assert polished.best.power_to_weight_kw_per_kg == pytest.approx(own.power_to_weight_kw_per_kg, rel=1e-4)


def test_openmdao_slsqp_reaches_the_same_optimum_and_its_partials_check(field, tmp_path, monkeypatch):
    om = pytest.importorskip("openmdao.api")
    monkeypatch.chdir(tmp_path)  # OpenMDAO writes its reports beside the working folder
    from octcd.openmdao import PlannerComp

    prob = om.Problem()
    prob.model.add_subsystem("turbine", PlannerComp(field=field), promotes=["*"])
    for name, base in zip(octcd.PAPER_VARS, BASE):
        prob.model.add_design_var(name, lower=0.1 * base, upper=1.1 * base, ref=base)
    prob.model.add_objective("P_per_m_t", ref=-1e-4)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-10, maxiter=200, disp=False)
    prob.setup(force_alloc_complex=False)
    prob.run_driver()
    x = np.array([prob.get_val(n)[0] for n in octcd.PAPER_VARS])
    polished = octcd.polish(field, x)
    own = octcd.optimize(field, "lbfgs").best.best
    assert polished.best.power_to_weight_kw_per_kg == pytest.approx(own.power_to_weight_kw_per_kg, rel=1e-4)

    # the analytic partials against finite differences, at a point inside the box
    prob.set_val("d", 18.0)
    prob.set_val("pg", 150.0)
    prob.set_val("nu", 0.4 * BASE[2])
    prob.run_model()
    from openmdao.utils.assert_utils import assert_check_partials

    data = prob.check_partials(out_stream=None, method="fd", form="central", step=1e-5, step_calc="rel")
    assert_check_partials(data, atol=1e-8, rtol=1e-4)


def test_openmdao_exact_power(field, tmp_path, monkeypatch):
    om = pytest.importorskip("openmdao.api")
    monkeypatch.chdir(tmp_path)
    from octcd.openmdao import PlannerComp

    prob = om.Problem()
    prob.model.add_subsystem("turbine", PlannerComp(field=field, power="exact", planner="dp"), promotes=["*"])
    prob.setup()
    prob.run_model()
    exact = octcd.plan(field, planner="dp")
    assert prob.get_val("P")[0] == exact.mean_net_power_kw
    assert prob.get_val("P_per_m_t")[0] == exact.power_to_weight_kw_per_kg
