"""Every exception type, and Ctrl-C."""

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import octcd


def test_bad_input_is_a_value_error_with_the_command_lines_line(cli, octcd_bin):
    with pytest.raises(ValueError) as e:
        octcd.plan(depths=1)
    done = subprocess.run([str(octcd_bin), "plan", "--depths", "1"], capture_output=True, text=True)
    assert done.returncode == 2
    assert done.stderr.strip() == f"octcd: {e.value}"
    with pytest.raises(ValueError, match="--planner"):
        octcd.plan(planner="fastest")
    with pytest.raises(ValueError, match="rotor diameter d `-3.0` must be a positive"):
        octcd.plan(design=octcd.Design(-3.0))
    with pytest.raises(ValueError, match="--vars"):
        octcd.soft(None, [1.0], vars=["diameter"])


def test_absurd_arrays_are_value_errors():
    times = np.arange(4.0)
    z = np.array([0.0, 100.0, 300.0])
    with pytest.raises(ValueError, match="10 m/s"):
        octcd.plan(octcd.CurrentField(times, z, np.full((4, 3), 1e6)))
    with pytest.raises(ValueError, match="strictly increase"):
        octcd.CurrentField(times[::-1], z, np.ones((4, 3)))
    with pytest.raises(ValueError, match="shape"):
        octcd.CurrentField(times, z, np.ones((3, 4)))
    with pytest.raises(ValueError, match="finite"):
        octcd.CurrentField(times, z, np.full((4, 3), np.inf))


def test_files_that_cannot_be_read_are_os_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        octcd.read_currents(tmp_path / "missing.nc")
    with pytest.raises(OSError):
        octcd.read_currents(tmp_path)
    bad = tmp_path / "bad.csv"
    bad.write_text("time,depth_m,speed_m_s\nyesterday,10,1\n")
    with pytest.raises(ValueError, match="bad.csv, line 2"):
        octcd.read_currents(bad)
    # a scenario as a data file
    missing = tmp_path / "missing.toml"
    for call in (lambda: octcd.plan(scenario=missing), lambda: octcd.Planner(scenario=missing),
                 lambda: octcd.soft(None, scenario=missing), lambda: octcd.mass(scenario=missing),
                 lambda: octcd.optimize(None, "nelder-mead", scenario=missing)):
        with pytest.raises(FileNotFoundError, match="missing.toml: cannot read the file"):
            call()
    with pytest.raises(IsADirectoryError):
        octcd.plan(scenario=tmp_path)


def run_python(code, timeout=120, **kwargs):
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kwargs)


def test_a_computation_that_cannot_fit_is_a_runtime_error():
    # Half a million steps planned under an address-space limit 200 MB above what the process
    # holds: refused before the planner's tables are allocated, as the command line's exit 1.
    child = run_python("""
        import resource, numpy as np, octcd
        steps = 500_000
        field = octcd.CurrentField(np.arange(steps, dtype=float), np.array([0.0, 400.0]),
                                   np.full((steps, 2), 1.5))
        held = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        resource.setrlimit(resource.RLIMIT_AS, (held + (200 << 20), resource.RLIM_INFINITY))
        try:
            octcd.plan(field)
        except RuntimeError as e:
            print("RuntimeError:", e)
    """)
    out, err = child.communicate(timeout=120)
    assert out.startswith("RuntimeError:") and "limit" in out, (out, err)


def test_ctrl_c_stops_a_long_call_with_keyboard_interrupt():
    child = run_python("""
        import sys, octcd
        print("started", flush=True)
        try:
            octcd.optimize(method="ga", population=200, generations=100000)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(0)
        print("finished")
    """)
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.5)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    out, err = child.communicate(timeout=60)
    assert out.strip() == "interrupted", (out, err)
    assert time.monotonic() - sent < 10
    assert "panicked" not in err


def test_the_gil_is_released_during_a_long_call():
    import threading

    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    thread = threading.Thread(target=tick)
    thread.start()
    try:
        octcd.optimize(method="lbfgs")
    finally:
        stop.set()
        thread.join()
    assert len(ticks) > 5
