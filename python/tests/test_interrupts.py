"""Ctrl-C stops every long call within 0.2 s of the signal (docs/python.md, "Behaviour").

Each test makes a call far longer than the wait before the signal, sends SIGINT to this
process from a timer thread, and measures only the time from the signal to the
KeyboardInterrupt: on a loaded machine the call's own length varies, not the bound. The tests
run in this process (no child is started), with Python's own SIGINT handler installed for
their length: a test run from a shell that ignores SIGINT (a job in the background) inherits
the ignoring, and would otherwise never see the signal (issue 30).
"""

import os
import signal
import threading
import time

import numpy as np
import pytest

import octcd

# What the issue asks: the work stops within 0.2 s of the signal.
BOUND_S = 0.2
# How long a call runs before the signal: enough to be inside the long work.
WAIT_S = 0.8


@pytest.fixture(autouse=True)
def sigint_raises():
    """Python's KeyboardInterrupt handler for SIGINT during the test, the previous one after."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def interrupted(call, wait_s=WAIT_S):
    """Runs ``call``, sending SIGINT after ``wait_s``; returns the seconds from the signal to
    the KeyboardInterrupt (fails if the call ends first, or raises anything else)."""
    sent = []

    def fire():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(wait_s, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
        raised = time.monotonic()
    finally:
        timer.cancel()
    assert sent, "the call ended before the signal: make it longer"
    return raised - sent[0]


def long_field(steps, bins=41):
    """A record of ``steps`` hourly profiles of ``bins`` depths, speeds varying in both."""
    times = np.arange(steps, dtype=float)
    z = np.linspace(0.0, 400.0, bins)
    t = times[:, None]
    speed = 1.2 * np.exp(-((z[None, :] - 80.0) / 150.0) ** 2) * (1.0 + 0.3 * np.sin(2 * np.pi * t / 12.42))
    return octcd.CurrentField(times, z, speed, name="long")


def test_plan():
    # MPC with a long window: 40 000 steps x 500 x 41^2 = 3e10 transitions, little memory (5000
    # steps ended in 0.64 s, before the signal, once the DP's step ran in AVX-512).
    planner = octcd.Planner(long_field(40_000), planner="mpc", horizon=500, depths=41)
    assert interrupted(planner.plan) < BOUND_S
    # and the next call runs to its end: the interrupt was cleared
    assert octcd.plan(depths=9).steps == 720


def test_soft():
    # 99 000 steps x 100^2 = 1e9 transitions (9.9 M cells, under the 10 M limit): seconds; at
    # 41 depths a fast machine ended the call before the signal.
    planner = octcd.Planner(long_field(99_000), planner="soft", depths=100)
    assert interrupted(planner.soft) < BOUND_S


def test_optimize():
    assert interrupted(lambda: octcd.optimize(method="ga", population=200, generations=100_000)) < BOUND_S


def test_certify():
    def call():
        octcd.certify(tolerance=1e-9, max_boxes=5_000_000, time_limit_s=3600.0, vars=["d", "pg", "nu", "cable"])

    assert interrupted(call) < BOUND_S


def test_sensitivity():
    field = long_field(3000)
    assert interrupted(lambda: octcd.sensitivity(field, points=10_001, planner="dp", depths=41)) < BOUND_S


def column(steps=720):
    xr = pytest.importorskip("xarray")
    field = long_field(steps)
    times = np.datetime64("2020-01-01T00:00", "ns") + np.arange(steps) * np.timedelta64(3600, "s")
    return xr.Dataset(
        {"speed": (("time", "depth"), field.speed_m_s, {"units": "m s-1", "standard_name": "sea_water_speed"})},
        coords={"time": times, "depth": ("depth", field.depths_m, {"units": "m", "positive": "down"})},
    )


def test_sweep_site():
    one = column()
    assert interrupted(lambda: octcd.sweep_site(one, 26.0, -79.8, method="ga", population=200,
                                                generations=100_000)) < BOUND_S


def test_sweep():
    xr = pytest.importorskip("xarray")
    one = column()
    region = xr.concat([xr.concat([one, one], dim="lon"), xr.concat([one, one], dim="lon")], dim="lat")
    region = region.assign_coords(lat=("lat", [26.0, 26.1], {"units": "degrees_north"}),
                                  lon=("lon", [-79.9, -79.8], {"units": "degrees_east"}))
    region = region.transpose("time", "depth", "lat", "lon")
    assert interrupted(lambda: octcd.sweep(region, method="ga", population=200, generations=100_000)) < BOUND_S
