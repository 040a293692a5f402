"""Current fields from numpy, xarray and files, and back."""

import pathlib

import numpy as np
import pytest
import xarray as xr

import octcd


def arrays(steps=48, depths=(0.0, 40.0, 80.0, 120.0, 160.0, 200.0, 240.0)):
    times = np.datetime64("2017-09-01T00:00") + np.arange(steps) * np.timedelta64(1, "h")
    z = np.array(depths)
    t = np.arange(steps)[:, None]
    speed = 1.6 * np.exp(-((z[None, :] - 60.0) / 150.0) ** 2) + 0.1 * np.sin(2 * np.pi * t / 12.42)
    return times, z, np.abs(speed)


def test_numpy_round_trip_keeps_every_value():
    times, z, speed = arrays()
    speed[5, 3] = np.nan
    field = octcd.CurrentField(times, z, speed, name="mooring")
    got_t, got_z, got_v = field.profiles()
    np.testing.assert_array_equal(got_t, times.astype("datetime64[ns]"))
    np.testing.assert_array_equal(got_z, z)
    np.testing.assert_array_equal(got_v, speed)
    assert field.name == "mooring"
    assert "48 times × 7 depths" in repr(field)


def test_hours_stay_hours_and_u_v_make_the_speed():
    times, z, speed = arrays()
    hours = np.arange(len(times), dtype=float)
    u, v = 0.6 * speed, 0.8 * speed
    field = octcd.CurrentField(hours, z, u=u, v=v)
    got_t, _, got_v = field.profiles()
    np.testing.assert_array_equal(got_t, hours)
    np.testing.assert_allclose(got_v, speed, rtol=1e-15)


def test_fortran_ordered_and_strided_arrays_are_read_alike():
    times, z, speed = arrays()
    a = octcd.CurrentField(times, z, speed)
    b = octcd.CurrentField(times, z, np.asfortranarray(speed))
    wide = np.zeros((speed.shape[0], 2 * speed.shape[1]))
    wide[:, ::2] = speed
    c = octcd.CurrentField(times, z, wide[:, ::2])
    for other in (b, c):
        np.testing.assert_array_equal(other.speed_m_s, a.speed_m_s)


def test_the_planning_field_is_the_record_on_its_step():
    times, z, speed = arrays()
    t, depths, v, resampling = octcd.CurrentField(times, z, speed).planning()
    assert resampling["as_read"] and resampling["steps"] == 48
    np.testing.assert_array_equal(t, times.astype("datetime64[ns]"))
    np.testing.assert_array_equal(v, speed)


def test_xarray_round_trip_through_the_cf_reader():
    times, z, speed = arrays()
    speed[7, 2] = np.nan
    da = xr.DataArray(
        speed,
        dims=("time", "depth"),
        coords={"time": times, "depth": ("depth", z, {"units": "m", "positive": "down"})},
        name="current_speed",
        attrs={"units": "m s-1", "standard_name": "sea_water_speed"},
    )
    field = octcd.CurrentField.from_xarray(da)
    t, got_z, got_v = field.profiles()
    np.testing.assert_array_equal(t, times.astype("datetime64[ns]"))
    np.testing.assert_array_equal(got_z, z)
    np.testing.assert_array_equal(got_v, speed)
    assert field.provenance["variables"], field.provenance
    # and back: the field as a DataArray reads as the same field
    again = octcd.CurrentField.from_xarray(field.to_xarray())
    np.testing.assert_array_equal(again.speed_m_s, speed)


def test_xarray_follows_cf_units_and_positive_up():
    times, z, speed = arrays()
    ds = xr.Dataset(
        {
            "u": (("time", "z"), 60.0 * speed, {"units": "cm/s", "standard_name": "eastward_sea_water_velocity"}),
            "v": (("time", "z"), 80.0 * speed, {"units": "cm/s", "standard_name": "northward_sea_water_velocity"}),
        },
        coords={"time": times, "z": ("z", -z, {"units": "m", "positive": "up", "axis": "Z"})},
    )
    field = octcd.CurrentField.from_xarray(ds)
    np.testing.assert_array_equal(field.depths_m, z)
    np.testing.assert_allclose(field.speed_m_s, speed, rtol=1e-12)


def test_a_file_reads_as_the_command_line_reads_it(data, cli):
    import json

    for path in (data["csv"], data["nc"]):
        field = octcd.read_currents(path)
        summary = json.loads(cli("currents", "--currents", path, "--json"))
        _, depths, _, resampling = field.planning()
        assert resampling["steps"] == summary["steps"]
        assert resampling["filled_cells"] == summary["filled_cells"]
        np.testing.assert_array_equal(depths, summary["field_bins_m"])


def test_a_region_column_by_site(data):
    ds = xr.open_dataset(data["region"])
    lat, lon = float(ds.lat[1]), float(ds.lon[2])
    by_file = octcd.read_currents(data["region"], site=(lat, lon))
    by_xarray = octcd.CurrentField.from_xarray(ds, site=(lat, lon))
    np.testing.assert_array_equal(by_file.speed_m_s, by_xarray.speed_m_s)
    np.testing.assert_array_equal(by_file.depths_m, by_xarray.depths_m)


FIXTURES = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "netcdf"


@pytest.mark.parametrize(
    "name, site",
    [
        ("hycom_glby.nc", (26.09, -79.80)),
        ("cmems.nc", (26.09, -79.80)),
        ("mooring_cf.nc", None),
        ("mooring_up.nc", None),
        ("adcp.ENU.b1.20200815.nc", None),
    ],
)
def test_real_layouts_through_xarray_read_as_the_file(name, site):
    """HYCOM, CMEMS, a CF mooring and a dolfyn/MHKiT ADCP file opened by xarray read as the
    file itself: the same depths and speeds, and the same times to the microsecond (xarray
    decodes fractional seconds to whole nanoseconds)."""
    by_file = octcd.read_currents(FIXTURES / name, site=site)
    by_xarray = octcd.CurrentField.from_xarray(xr.open_dataset(FIXTURES / name), site=site)
    (t1, z1, v1), (t2, z2, v2) = by_file.profiles(), by_xarray.profiles()
    assert np.max(np.abs(t1 - t2)) < np.timedelta64(1, "us")
    np.testing.assert_array_equal(z1, z2)
    np.testing.assert_array_equal(v1, v2)


def test_time_units_reads_epoch_seconds_as_the_command_line_does(tmp_path):
    # Issue 31, item 2: Unix seconds read as hours are refused, naming the keyword; given
    # time_units they are dates.
    rows = ["time,depth_m,speed_m_s"]
    for k in range(4):
        rows += [f"{1504224000 + 900 * k},{z},1.{k}" for z in (40, 100, 160)]
    path = tmp_path / "epoch.csv"
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(ValueError, match="time_units"):
        octcd.read_currents(path)
    field = octcd.read_currents(path, time_units="seconds since 1970-01-01")
    assert field.times[0] == np.datetime64("2017-09-01T00:00:00")
    assert field.times[3] == np.datetime64("2017-09-01T00:45:00")
