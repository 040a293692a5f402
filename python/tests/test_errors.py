"""The exceptions of octcd.errors, raised where the object is built, in Python's words."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from conftest import default_sigint, run

import octcd
from octcd.errors import ComputationError, DataError, InputError, LimitError, OctcdError, SolverError


def test_the_hierarchy_refines_the_builtins():
    assert issubclass(InputError, OctcdError) and issubclass(InputError, ValueError)
    assert issubclass(DataError, ValueError) and issubclass(LimitError, MemoryError)
    assert issubclass(SolverError, RuntimeError) and issubclass(ComputationError, RuntimeError)


def test_a_bad_parameter_names_its_keyword(cli, octcd_bin):
    with pytest.raises(InputError) as e:
        octcd.plan(depths=1)
    assert e.value.param == "depths"
    done = run([str(octcd_bin), "plan", "--depths", "1"], capture_output=True, text=True)
    # the same rule and words as the command line's, the parameter named as Python names it
    assert done.returncode == 2
    assert done.stderr.strip() == f"octcd: --{e.value}"
    with pytest.raises(InputError, match="dp, mpc, relaxed, soft") as e:
        octcd.plan(planner="fastest")
    assert e.value.param == "planner"
    with pytest.raises(InputError, match="rotor diameter d `-3.0` must be a positive|rotor_diameter_m") as e:
        octcd.plan(design=octcd.Design(-3.0))
    assert e.value.param == "design"
    with pytest.raises(InputError, match="vars") as e:
        octcd.soft(None, [1.0], vars=["diameter"])
    assert e.value.param == "vars"


def test_arguments_are_refused_where_the_object_is_built():
    times, z = np.arange(4.0), np.array([0.0, 100.0, 300.0])
    speeds = np.ones((4, 3))
    with pytest.raises(InputError) as e:
        octcd.CurrentField(times, z, speeds, step_minutes=-5)
    assert e.value.param == "step_minutes"
    with pytest.raises(InputError) as e:
        octcd.CurrentField(times, z, speeds, max_gap=-1)
    assert e.value.param == "max_gap" and "invalid digit" not in str(e.value)
    with pytest.raises(InputError) as e:
        octcd.Planner(depths=1)
    assert e.value.param == "depths"
    with pytest.raises(InputError) as e:
        octcd.Planner(horizon=0)
    assert e.value.param == "horizon"


def test_values_the_command_line_could_not_pass(tmp_path):
    # a comma in a column name, a scenario whose name starts with a dash
    data = tmp_path / "commas.csv"
    data.write_text("t,z,spd,m/s\n" + "".join(
        f"2020-01-01T{h:02d}:00:00Z,{z},{1.0 + 0.01 * h}\n" for h in range(6) for z in (0, 200, 400)))
    data.write_text('t,z,"spd,m/s"\n' + data.read_text().split("\n", 1)[1])
    field = octcd.read_currents(data, columns={"time": "t", "depth": "z", "speed": "spd,m/s"})
    assert field.speed_m_s.shape == (6, 3)
    scenario = tmp_path / "-s.toml"
    scenario.write_text("[planner]\ndepth_count = 9\n")
    assert octcd.plan(scenario=scenario).depths == 9


def test_absurd_arrays_are_data_errors():
    times = np.arange(4.0)
    z = np.array([0.0, 100.0, 300.0])
    with pytest.raises(DataError, match="10 m/s"):
        octcd.plan(octcd.CurrentField(times, z, np.full((4, 3), 1e6)))
    with pytest.raises(DataError, match="strictly increase"):
        octcd.CurrentField(times[::-1], z, np.ones((4, 3)))
    with pytest.raises(InputError, match="shape"):
        octcd.CurrentField(times, z, np.ones((3, 4)))
    with pytest.raises(DataError, match="finite"):
        octcd.CurrentField(times, z, np.full((4, 3), np.inf))


def test_read_currents_of_dash_is_refused_instead_of_reading_pythons_stdin():
    # Bug (issue 31, last pass): "-" went to the Rust reader as the command line's stdin and
    # read the Python process's stdin (here empty: "stdin: the file is empty").
    with pytest.raises(ValueError, match="stdin") as raised:
        octcd.read_currents("-")
    assert isinstance(raised.value, InputError) and raised.value.param == "path"


def test_files_that_cannot_be_read_are_os_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        octcd.read_currents(tmp_path / "missing.nc")
    with pytest.raises(OSError):
        octcd.read_currents(tmp_path)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,depth_m,speed_m_s\nyesterday,10,1\n")
    with pytest.raises(DataError, match="bad.csv, line 2"):
        octcd.read_currents(bad)
    broken = tmp_path / "broken.toml"
    broken.write_text("[planner\n")
    with pytest.raises(DataError, match="broken.toml"):
        octcd.plan(scenario=broken)
    missing = tmp_path / "missing.toml"
    for call in (lambda: octcd.plan(scenario=missing), lambda: octcd.Planner(scenario=missing),
                 lambda: octcd.soft(None, scenario=missing), lambda: octcd.mass(scenario=missing),
                 lambda: octcd.optimize(None, "nelder-mead", scenario=missing)):
        with pytest.raises(FileNotFoundError, match="missing.toml: cannot read the file"):
            call()
    with pytest.raises(IsADirectoryError):
        octcd.plan(scenario=tmp_path)


# Bad keywords of every function: each refused with an octcd error (or Python's own TypeError
# for a keyword the function does not take), none naming a command-line flag.
BAD_CALLS = {
    "plan depths": lambda: octcd.plan(depths=1),
    "plan horizon": lambda: octcd.plan(horizon=-1),
    "plan planner": lambda: octcd.plan(planner="fast"),
    "plan design": lambda: octcd.plan(design=[20.0, -700.0, 30.0]),
    "plan design length": lambda: octcd.plan(design=[20.0]),
    "plan smoothing": lambda: octcd.plan(temperature_kw=-1.0),
    "plan relaxed weight": lambda: octcd.plan(planner="relaxed", weight_penalty_kw=float("nan")),
    "soft vars": lambda: octcd.soft(None, [1.0], vars=["x"]),
    "soft objective": lambda: octcd.soft(None, objective="mass"),
    "soft fill": lambda: octcd.soft(None, fill_smoothing=-1.0),
    "Planner depths": lambda: octcd.Planner(depths=1000000),
    "CurrentField step": lambda: octcd.CurrentField(np.arange(3.0), np.array([0.0, 400.0]), np.ones((3, 2)), step_minutes=0),
    "CurrentField gap": lambda: octcd.CurrentField(np.arange(3.0), np.array([0.0, 400.0]), np.ones((3, 2)), max_gap=10**9),
    "read_currents site": lambda: octcd.read_currents("x.nc", site=(95.0, 0.0)),
    "read_currents columns": lambda: octcd.read_currents("x.csv", columns={"colour": "c"}),
    "read_currents positive": lambda: octcd.read_currents("x.csv", depth_positive="sideways"),
    "mass design": lambda: octcd.mass([20.0, 700.0, -1.0]),
    "optimize method": lambda: octcd.optimize(method="newton"),
    "optimize surrogate unused": lambda: octcd.optimize(method="ga", surrogate="qp", generations=1),
    "optimize population unused": lambda: octcd.optimize(method="lbfgs", population=10),
    "optimize population": lambda: octcd.optimize(method="ga", population=1),
    "optimize threads": lambda: octcd.optimize(method="ga", threads=0),
    "optimize bounds": lambda: octcd.optimize(method="lbfgs", bounds={"d": (30.0, 10.0)}),
    "optimize bounds name": lambda: octcd.optimize(method="lbfgs", bounds={"diameter": (10.0, 30.0)}),
    "optimize design outside": lambda: octcd.optimize(method="lbfgs", bounds={"d": (10.0, 15.0)}),
    "optimize exact planner": lambda: octcd.optimize(method="lbfgs", planner="soft"),
    "certify tolerance": lambda: octcd.certify(tolerance=2.0),
    "certify boxes": lambda: octcd.certify(max_boxes=0),
    "certify time": lambda: octcd.certify(time_limit_s=-1.0),
    "certify seed_from": lambda: octcd.certify(seed_from=["newton"]),
    "certify surrogate unused": lambda: octcd.certify(surrogate="qp"),
    "sensitivity span": lambda: octcd.sensitivity(span=2.0),
    "sensitivity points": lambda: octcd.sensitivity(points=1),
    "polish vars": lambda: octcd.polish(None, [20.0], vars=["y"]),
    "polish design": lambda: octcd.polish(None, [20.0, 700.0]),
    "sweep_site certify": lambda: octcd.sweep_site(None, 0.0, 0.0, certify_tolerance=0.1),
    "sweep_site method": lambda: octcd.sweep_site(None, 0.0, 0.0, method="all"),
    "sweep_site depths": lambda: octcd.sweep_site(None, 0.0, 0.0, depths=1),
    "sweep bounds": lambda: octcd.sweep(_region(), bounds={"d": (1.0, float("inf"))}),
    "sweep shard-like threads": lambda: octcd.sweep_site(None, 0.0, 0.0, threads=-1),
    "from_xarray site": lambda: octcd.CurrentField.from_xarray(_region(), site=(95.0, 0.0)),
    "Planner.plan design": lambda: octcd.Planner().plan([20.0, 700.0, -1.0]),
    "Planner.soft vars": lambda: octcd.Planner().soft([20.0], vars=["cable", "x"]),
    "Design.from_array vars": lambda: octcd.Design.from_array([1.0], vars=["q"]),
}


def _region():
    """A 2 x 2 region of 4 hourly profiles (xarray)."""
    xr = pytest.importorskip("xarray")
    speed = np.full((4, 3, 2, 2), 1.2)
    times = np.datetime64("2020-01-01T00:00", "ns") + np.arange(4) * np.timedelta64(3600, "s")
    return xr.Dataset(
        {"speed": (("time", "depth", "lat", "lon"), speed, {"units": "m s-1", "standard_name": "sea_water_speed"})},
        coords={"time": times, "depth": ("depth", [0.0, 200.0, 400.0], {"units": "m", "positive": "down"}),
                "lat": ("lat", [26.0, 26.1], {"units": "degrees_north"}),
                "lon": ("lon", [-79.9, -79.8], {"units": "degrees_east"})},
    )


@pytest.mark.parametrize("name", sorted(BAD_CALLS))
def test_no_message_names_a_command_line_flag(name):
    with pytest.raises((OctcdError, OSError)) as e:
        BAD_CALLS[name]()
    assert "--" not in str(e.value), str(e.value)
    if isinstance(e.value, InputError) and e.value.param is not None:
        assert str(e.value).startswith(e.value.param) or e.value.param in str(e.value), str(e.value)


def popen_python(code):
    """A Python child running ``code``, with SIGINT's default restored in it (a shell that
    ignores SIGINT would pass the ignoring on, issue 30)."""
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_sigint)


def test_a_computation_that_cannot_fit_is_a_limit_error():
    # Half a million steps planned under an address-space limit 200 MB above what the process
    # holds: refused before the planner's tables are allocated, as the command line's exit 1.
    child = popen_python("""
        import resource, numpy as np, octcd
        steps = 500_000
        field = octcd.CurrentField(np.arange(steps, dtype=float), np.array([0.0, 400.0]),
                                   np.full((steps, 2), 1.5))
        held = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        resource.setrlimit(resource.RLIMIT_AS, (held + (200 << 20), resource.RLIM_INFINITY))
        try:
            octcd.plan(field)
        except octcd.errors.LimitError as e:
            assert isinstance(e, MemoryError)
            print("LimitError:", e)
    """)
    try:
        out, err = child.communicate(timeout=120)
    finally:
        child.kill()
        child.wait()
    assert out.startswith("LimitError:") and "limit" in out, (out, err)


def test_the_gil_is_released_during_a_long_call():
    import threading
    import time

    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    thread = threading.Thread(target=tick)
    thread.start()
    started = time.monotonic()
    try:
        # The GA, about 300 generations: a call of some tenths of a second on any machine
        # (L-BFGS on the embedded record became too short to tell).
        octcd.optimize(method="ga", generations=300)
    finally:
        took_s = time.monotonic() - started
        stop.set()
        thread.join()
    # A thread running beside the whole call ticks about took_s / 0.01 times; one waiting for
    # the GIL, once or twice.
    assert len(ticks) > max(5, 0.25 * took_s / 0.01), (len(ticks), took_s)
