"""plan, mass, optimize, certify and sensitivity against the command line on the same data."""

import json

import numpy as np
import pytest

import octcd


def close(a, b, path=""):
    """Two JSON values equal, numbers to 1e-12 relative (the command line prints them as
    read back from text)."""
    if isinstance(a, dict):
        assert set(a) == set(b), f"{path}: {set(a) ^ set(b)}"
        for k in a:
            close(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{path}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-12, abs=1e-12), path
    else:
        assert a == b, path


@pytest.mark.parametrize("planner", ["mpc", "dp", "soft", "relaxed"])
def test_plan_equals_the_command_line(data, cli, planner):
    design = octcd.Design(18.5, 640.0, 30.0)
    field = octcd.read_currents(data["csv"])
    result = octcd.plan(field, design, planner=planner, depths=13, report=True)
    expected = json.loads(cli("plan", "--currents", data["csv"], "--design", "18.5,640,30",
                              "--planner", planner, "--depths", "13", "--json"))
    for report in (result.report, expected):
        report.pop("timing_s")
        for key in ("solve_s",):
            report.get("solver", {}).pop(key, None)
            for part in ("bound", "smoothed"):
                report.get("solver", {}).get(part, {}).pop(key, None)
    got_path, path = result.report.pop("path"), expected.pop("path")
    close(result.report, expected)
    # the report's path is the command line's as columns, and the arrays are those columns
    assert set(got_path) == set(path[0])
    for name, column in got_path.items():
        assert list(column) == [p[name] for p in path], name
    for name in ("time_h", "depth_m", "speed_m_s", "fill_fraction", "p_oct_kw", "p_hd_kw", "p_cd_kw", "p_net_kw"):
        np.testing.assert_array_equal(getattr(result, name), [p[name] for p in path])
    np.testing.assert_array_equal(result.in_envelope, [p["in_envelope"] for p in path])
    assert got_path["in_envelope"].dtype == bool
    assert result.mean_net_power_kw == pytest.approx(expected["mean_net_power_kw"], rel=1e-12)
    assert np.mean(result.p_net_kw) == pytest.approx(result.mean_net_power_kw, rel=1e-9)


@pytest.mark.parametrize("planner", ["mpc", "dp", "soft"])
def test_a_planner_plans_each_design_as_plan_does(data, planner):
    field = octcd.read_currents(data["csv"])
    held = octcd.Planner(field, planner=planner, depths=13)
    assert held.design == octcd.Design.base()
    designs = [octcd.Design(18.5, 640.0, 30.0), octcd.Design(21.0, 500.0, 22.0, 700.0), octcd.Design()]
    for design in designs + designs[::-1]:  # the kept soft DP workspace leaks nothing between calls
        got = held.plan(design, report=True)
        want = octcd.plan(field, design, planner=planner, depths=13, report=True)
        for report in (got.report, want.report):
            report.pop("timing_s")
        got_path, want_path = got.report.pop("path"), want.report.pop("path")
        assert got.report == want.report
        assert got_path.keys() == want_path.keys()
        for name in got_path:
            np.testing.assert_array_equal(got_path[name], want_path[name])
        assert got.summary == got.report | {"timing_s": got.summary["timing_s"]}
        np.testing.assert_array_equal(got.p_net_kw, want.p_net_kw)
        assert got.design == design
    # the values of d, pg, nu, the cable the planner's
    assert held.plan([18.5, 640.0, 30.0]).mean_net_power_kw == held.plan(designs[0]).mean_net_power_kw
    with_cable = octcd.Planner(field, octcd.Design(cable_length_m=700.0), planner=planner, depths=13)
    assert with_cable.plan([21.0, 500.0, 22.0]).design == designs[1]


def test_a_planner_refuses_a_bad_design_naming_it():
    held = octcd.Planner()
    with pytest.raises(ValueError, match=r"^design: rotor_diameter_m must be between"):
        held.plan(octcd.Design(-3.0))
    with pytest.raises(ValueError, match=r"^design: tank_volume_m3"):
        held.soft([20.0, 700.0, float("nan")])
    with pytest.raises(ValueError, match=r"^design: 2 values for the 3 variables d,pg,nu$"):
        held.soft([20.0, 700.0])
    with pytest.raises(ValueError, match=r"^objective: `power` or `power_to_weight`, not `mass`$"):
        held.soft(objective="mass")


def test_plan_keeps_its_planner_and_reads_a_changed_scenario_again(data, tmp_path):
    field = octcd.read_currents(data["csv"])
    scenario = tmp_path / "scenario.toml"
    scenario.write_text("[planner]\ndepth_count = 9\n")
    assert octcd.plan(field, scenario=scenario).depths == 9
    assert octcd.plan(field, scenario=scenario).depths == 9
    assert len(field._planners) == 1
    scenario.write_text("[planner]\ndepth_count = 13\n")
    assert octcd.plan(field, scenario=scenario).depths == 13
    scenario.write_text("[planner]\ndepth_count = 1\n")
    with pytest.raises(ValueError, match="depth_count"):
        octcd.plan(field, scenario=scenario)
    scenario.unlink()
    with pytest.raises(FileNotFoundError):
        octcd.plan(field, scenario=scenario)
    for depths in range(5, 12):
        assert octcd.plan(field, depths=depths).depths == depths
    assert len(field._planners) == 4  # the oldest dropped
    assert octcd.soft(field, None)[0] == octcd.Planner(field, planner="soft").soft()[0]


def test_plan_to_xarray_and_pandas():
    result = octcd.plan()
    assert result.time.dtype == np.dtype("datetime64[ns]")
    assert result.time[0] == np.datetime64("2017-09-01T00:00", "ns")
    np.testing.assert_array_equal((result.time - result.time[0]) / np.timedelta64(1, "h"), result.time_h)
    ds = result.to_xarray()
    assert ds["p_net_kw"].attrs["units"] == "kW" and ds["depth_m"].attrs["units"] == "m"
    assert ds.sizes["time"] == result.steps and ds["time"].dtype == np.dtype("datetime64[ns]")
    assert ds.attrs["mean_net_power_kw"] == result.mean_net_power_kw
    frame = result.to_pandas()
    assert frame.index.name == "time" and list(frame.columns)[:2] == ["time_h", "depth_m"]
    assert len(frame) == result.steps and frame.attrs["units"]["p_net_kw"] == "kW"
    assert result.design == octcd.Design.base()


def test_a_missing_package_is_an_import_error_naming_it(monkeypatch):
    import sys

    result = octcd.plan(depths=5)
    monkeypatch.setitem(sys.modules, "pandas", None)
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(ImportError, match="needs pandas"):
        result.to_pandas()
    with pytest.raises(ImportError, match="needs xarray"):
        result.to_xarray()
    assert type(octcd.plan(depths=5)) is type(result)


def test_a_record_without_a_clock_keeps_hours():
    hours = np.arange(48.0)
    z = np.array([0.0, 100.0, 200.0, 300.0])
    field = octcd.CurrentField(hours, z, np.full((48, 4), 1.4))
    result = octcd.plan(field, depths=5)
    assert result.time.dtype == np.float64
    np.testing.assert_array_equal(result.time, result.time_h)
    assert result.to_xarray()["time"].attrs["units"] == "hours since the start"


def test_results_are_typed_objects_with_real_attributes():
    result = octcd.plan(planner="soft", depths=9)
    for name in ("mean_net_power_kw", "power_to_weight_kw_per_kg", "time", "p_net_kw", "soft_kw", "gradient",
                 "design", "mass", "to_xarray", "to_pandas", "work_s"):
        assert name in dir(result), name
    assert isinstance(result.mean_net_power_kw, float) and isinstance(result.steps, int)
    assert result.soft_kw is not None and result.bound_kw is None
    assert set(result.gradient) == {f"{v.name}_kw_per_{v.unit.lower()}" for v in octcd._design.TABLE}
    assert result.summary["soft_kw"] == result.soft_kw and result.report is None
    assert type(result) is octcd.PlanResult


def test_mass_equals_the_command_line(cli):
    expected = json.loads(cli("mass", "--design", "18,650,25,900", "--json"))
    got = octcd.mass(octcd.Design(18, 650, 25, 900))
    assert got.total_kg == expected["total"]
    assert got.rotor_kg == expected["rotor"] and got.cable_kg == expected["cable"]
    assert octcd.mass().total_kg == json.loads(cli("mass", "--json"))["total"]


def test_optimize_equals_the_command_line(data, cli):
    field = octcd.read_currents(data["csv"])
    result = octcd.optimize(field, "lbfgs", depths=9)
    expected = json.loads(cli("optimize", "--currents", data["csv"], "--method", "lbfgs", "--depths", "9", "--json"))
    run, want = result.runs[0], expected["runs"][0]
    assert run.best.design == octcd.Design.from_dict(want["best"]["design"])
    assert run.best.power_to_weight_kw_per_kg == want["best"]["power_to_weight_kw_per_kg"]
    assert run.inner_evaluations == want["inner_evaluations"]
    assert set(run.history) == {"evaluations", "wall_s", "best_power_to_weight_kw_per_kg"}
    assert np.all(np.diff(run.history["best_power_to_weight_kw_per_kg"]) >= 0)
    assert result.best is run
    assert len(result.to_pandas()) == 1 and len(run.history_frame()) == len(run.history["wall_s"])


def test_certify_and_sensitivity_equal_the_command_line(data, cli):
    field = octcd.read_currents(data["csv"])
    cert = octcd.certify(field, vars=["d"], tolerance=0.01, depths=9)
    expected = json.loads(cli("certify", "--currents", data["csv"], "--vars", "d", "--tolerance", "0.01", "--depths", "9", "--json"))
    assert cert.upper_bound_kw_per_kg == expected["upper_bound_kw_per_kg"]
    assert cert.best.power_to_weight_kw_per_kg == expected["best"]["power_to_weight_kw_per_kg"]
    assert cert.converged and cert.gap <= 0.01 and cert.boxes == expected["boxes"]
    sens = octcd.sensitivity(field, span=0.1, points=3, depths=9)
    expected = json.loads(cli("sensitivity", "--currents", data["csv"], "--span", "0.1", "--points", "3", "--depths", "9", "--json"))
    close([p for p in sens.report["points"]], expected["points"])
    assert len(sens.to_pandas()) == len(expected["points"])


def test_plan_result_has_the_held_depth_as_an_attribute():
    # Bug (issue 31, last pass): `report["hold_depth_m"]` existed, the attribute did not,
    # although every other number of `plan --json` is one.
    held = octcd.plan(planner="hold", hold_depth=60.0, report=True)
    assert held.hold_depth_m == held.report["hold_depth_m"] == 60.0
    assert "hold_depth_m" in dir(held)
    assert octcd.plan().hold_depth_m is None


def test_a_turbine_held_at_one_depth_is_co_designed_as_the_command_line(cli):
    # Issue 30: optimize, certify and sensitivity took no hold_depth and refused hold; the
    # fixed-depth co-design is the command line's, value for value, and the soft DP (the
    # gradient methods' surrogate) plans the one depth held.
    run = octcd.optimize(method="lbfgs", planner="hold", hold_depth=80.0)
    expected = json.loads(cli("optimize", "--method", "lbfgs", "--planner", "hold", "--hold-depth", "80", "--json"))
    assert run.report["hold_depth_m"] == expected["hold_depth_m"] == 80.0
    assert run.runs[0].best.power_to_weight_kw_per_kg == expected["runs"][0]["best"]["power_to_weight_kw_per_kg"]
    cert = octcd.certify(vars=["nu"], tolerance=0.01, planner="hold", hold_depth=80.0)
    assert cert.converged and cert.best.power_to_weight_kw_per_kg <= cert.upper_bound_kw_per_kg
    sens = octcd.sensitivity(points=3, planner="hold", hold_depth=80.0)
    assert sens.report["hold_depth_m"] == 80.0
    value_kw, gradient = octcd.Planner(planner="hold", hold_depth=80.0).soft()
    assert value_kw > 0.0 and len(gradient) == 3
