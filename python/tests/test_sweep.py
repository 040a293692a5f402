"""The regional sweep through xarray, serially and on a Dask cluster, against octcd sweep."""

import csv

import numpy as np
import pytest
import xarray as xr

import octcd

# Per-site wall time is the machine's, not the result's.
TIMED = {"wall_s"}


@pytest.fixture(scope="module")
def region(data):
    return xr.open_dataset(data["region"])


@pytest.fixture(scope="module")
def serial(region):
    return octcd.sweep(region, depths=9)


def test_the_serial_sweep_equals_octcd_sweep(serial, region, data, cli, tmp_path):
    out = tmp_path / "sweep"
    cli("sweep", "--currents", data["region"], "--depths", "9", "--out", out, "--threads", "2")
    rows = list(csv.DictReader(open(out / "sites.csv")))
    assert len(rows) == region.sizes["lat"] * region.sizes["lon"]
    words = [w for w, _ in octcd.SWEEP_STATUSES]
    computed = 0
    for row in rows:
        at = dict(lat=int(row["lat_index"]), lon=int(row["lon_index"]))
        assert words[int(serial["status"].isel(**at))] == row["status"]
        computed += row["status"] == "computed"
        for name, _, _ in octcd.SWEEP_QUANTITIES:
            if name in TIMED or name not in row:
                continue
            got = float(serial[name].isel(**at))
            want = float(row[name]) if row[name] != "" else np.nan
            if np.isnan(want):
                assert np.isnan(got), (name, at)
            else:
                assert got == pytest.approx(want, rel=1e-9), (name, at, got, want)
    assert computed >= 1
    assert serial["power_to_weight_w_per_kg"].attrs["units"] == "W kg-1"
    assert serial["status"].attrs["flag_meanings"].split() == words


def test_a_dask_cluster_of_two_processes_gives_the_serial_sweep(serial, region):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:
        with distributed.Client(cluster):
            parallel = octcd.sweep(region.chunk({"lat": 1, "lon": 2}), depths=9).compute()
    for name in ["status"] + [q[0] for q in octcd.SWEEP_QUANTITIES if q[0] not in TIMED]:
        np.testing.assert_array_equal(parallel[name].values, serial[name].values, err_msg=name)


def test_one_site_and_bad_regions(region):
    lat, lon = float(region.lat[1]), float(region.lon[2])
    column = region.sel(lat=lat, lon=lon)
    status, reason, values = octcd.sweep_site(column, lat, lon, depths=9)
    assert status in {w for w, _ in octcd.SWEEP_STATUSES}
    assert set(values) == {q[0] for q in octcd.SWEEP_QUANTITIES}
    with pytest.raises(ValueError, match="no latitude dimension"):
        octcd.sweep(column)
    with pytest.raises(octcd.errors.InputError, match="^depths: ") as e:
        octcd.sweep(region, depths=1)
    assert e.value.param == "depths"
    # A sweep's results are gains of moving in the band: hold, which the outer loop now takes
    # for one record (issue 30), is refused for a sweep as by `octcd sweep`.
    for call in (lambda: octcd.sweep(region, planner="hold"), lambda: octcd.sweep_site(column, lat, lon, planner="hold")):
        with pytest.raises(octcd.errors.InputError, match="not a planner of a band"):
            call()
