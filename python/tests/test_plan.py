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
    close(result.report, expected)
    # the arrays are the report's path
    path = expected["path"]
    for name in ("time_h", "depth_m", "speed_m_s", "fill_fraction", "p_oct_kw", "p_hd_kw", "p_cd_kw", "p_net_kw"):
        np.testing.assert_array_equal(getattr(result, name), [p[name] for p in path])
    np.testing.assert_array_equal(result.in_envelope, [p["in_envelope"] for p in path])
    assert result.mean_net_power_kw == pytest.approx(expected["mean_net_power_kw"], rel=1e-12)
    assert np.mean(result.p_net_kw) == pytest.approx(result.mean_net_power_kw, rel=1e-9)


def test_plan_to_xarray_and_pandas():
    result = octcd.plan()
    ds = result.to_xarray()
    assert ds["p_net_kw"].attrs["units"] == "kW"
    assert ds.sizes["time_h"] == result.steps
    frame = result.to_pandas()
    assert list(frame.columns)[:2] == ["time_h", "depth_m"] and len(frame) == result.steps
    assert result.design == octcd.Design.base()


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
    assert run.best.design == octcd.Design._from_json(want["best"]["design"])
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
