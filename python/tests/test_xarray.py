"""CurrentField.from_xarray reads the arrays themselves, encoded as on disk, by the NetCDF
reader's rules: bit for bit the field the file gives, no file written, and of a lazy dask-backed
Dataset only the water column's chunks computed."""

import pathlib
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr

import octcd

REPO = pathlib.Path(__file__).resolve().parents[2]
FIXTURES = sorted((REPO / "tests" / "data" / "netcdf").glob("*.nc")) + sorted(
    pathlib.Path("/work/shared/data").glob("*.nc")
)
FLORIDA = (26.09, -79.80)
# The gridded fixtures, read at a site.
SITES = {"hycom_glby.nc": FLORIDA, "cmems.nc": FLORIDA}
# Its header declares 2^31 records: xarray would load a 16 GB time axis to index it.
UNOPENED = {"big_dims.nc"}


def open_or_skip(path):
    if path.name in UNOPENED:
        pytest.skip(f"{path.name}: xarray would allocate the 2^31 records its header declares")
    try:
        return xr.open_dataset(path)
    except Exception as e:  # the file reader's own refusals are tested in tests/suite/netcdf.rs
        pytest.skip(f"{path.name}: xarray cannot open it ({type(e).__name__})")


def same_refusal(a, b):
    """Whether two messages say the same; a listing of the variables may come in another
    order: xarray keeps data variables first and coordinates last, whatever the file's order."""
    listing = "the variables are: "
    if listing not in a or listing not in b:
        return a == b
    (head_a, rest_a), (head_b, rest_b) = a.split(listing, 1), b.split(listing, 1)
    (names_a, *hint_a), (names_b, *hint_b) = rest_a.split(" (", 1), rest_b.split(" (", 1)
    return head_a == head_b and sorted(names_a.split(", ")) == sorted(names_b.split(", ")) and hint_a == hint_b


def read(how):
    """(the field, None) or (None, the exception)."""
    try:
        return how(), None
    except (ValueError, OSError, RuntimeError) as e:
        return None, e


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_every_fixture_reads_through_xarray_bit_for_bit_as_the_file(path):
    ds = open_or_skip(path)
    site = SITES.get(path.name)
    # The source as xarray names it: the file reader's messages then name the same file.
    source = ds.encoding["source"]
    by_file, file_error = read(lambda: octcd.read_currents(source, site=site))
    by_xarray, xarray_error = read(lambda: octcd.CurrentField.from_xarray(ds, site=site))
    if file_error is not None:
        if "cannot be read as NetCDF" in str(file_error):
            pytest.skip(f"{path.name}: damaged; the reader refuses what netCDF-C reads part of")
        assert xarray_error is not None, f"{path.name}: the file is refused ({file_error}), xarray's copy is read"
        assert type(xarray_error) is type(file_error)
        assert same_refusal(str(xarray_error), str(file_error)), (str(xarray_error), str(file_error))
        return
    assert xarray_error is None, f"{path.name}: {xarray_error}"
    (t1, z1, v1), (t2, z2, v2) = by_file.profiles(), by_xarray.profiles()
    assert t1.dtype == t2.dtype
    assert np.array_equal(t1, t2), f"{path.name}: times"
    assert np.array_equal(z1, z2), f"{path.name}: depths {z1[:3]} {z2[:3]}"
    assert np.array_equal(v1, v2, equal_nan=True), f"{path.name}: speeds"
    # The planning field too, resampled alike (or refused alike: a shallow ADCP misses the
    # paper's band).
    (p1, e1), (p2, e2) = read(by_file.planning), read(by_xarray.planning)
    assert str(e1) == str(e2)
    if p1 is not None:
        for a, b in zip(p1[:3], p2[:3]):
            assert np.array_equal(a, b)
        assert p1[3] == p2[3]


def test_the_good_fixtures_are_all_compared_the_grids_at_the_same_grid_point():
    """The comparison above reads every good file (none of them is skipped), the grids at the
    grid point the file reader picks."""
    good = ["hycom_glby.nc", "cmems.nc", "mooring_cf.nc", "mooring_up.nc", "mooring_postive.nc",
            "cdf5.nc", "adcp_down.nc", "adcp.ENU.b1.20200815.nc"]
    for name in good:
        path = REPO / "tests" / "data" / "netcdf" / name
        by_xarray = octcd.CurrentField.from_xarray(xr.open_dataset(path), site=SITES.get(name))
        by_file = octcd.read_currents(path, site=SITES.get(name))
        assert by_xarray.speed_m_s.shape == by_file.speed_m_s.shape, name
        assert by_xarray.provenance["site"] == by_file.provenance["site"], name
    assert by_xarray.provenance["format"] == "xarray Dataset"


def test_a_dataset_made_in_memory_reads_as_the_file_xarray_writes_of_it(tmp_path):
    """Packed shorts with a fill, jittered times in float seconds, float32 depths, cm/s and
    heights positive up: from_xarray gives the field of the file ``to_netcdf`` writes."""
    rng = np.random.default_rng(7)
    jitter_ms = rng.integers(-900, 900, 48)
    times = np.datetime64("2019-03-01T00:00") + (np.arange(48) * 3600_000 + jitter_ms) * np.timedelta64(1, "ms")
    heights = -np.array([5.0, 12.5, 20.0, 30.0, 45.0], dtype=np.float32)
    u = 60.0 + rng.normal(0, 5, (48, 5))
    v = 80.0 + rng.normal(0, 5, (48, 5))
    u[7, 2] = np.nan
    ds = xr.Dataset(
        {
            "u": (("time", "z"), u, {"units": "cm/s", "standard_name": "eastward_sea_water_velocity"}),
            "v": (("time", "z"), v, {"units": "cm/s", "standard_name": "northward_sea_water_velocity"}),
        },
        coords={"time": times, "z": ("z", heights, {"units": "m", "positive": "up", "axis": "Z"})},
    )
    for name in ("u", "v"):
        ds[name].encoding = {"dtype": "int16", "scale_factor": 0.01, "_FillValue": np.int16(-32767)}
    ds["time"].encoding = {"units": "seconds since 1970-01-01", "dtype": "float64"}
    path = tmp_path / "mooring.nc"
    ds.to_netcdf(path)
    by_file = octcd.read_currents(path)
    by_xarray = octcd.CurrentField.from_xarray(ds)
    for a, b in zip(by_file.profiles(), by_xarray.profiles()):
        assert np.array_equal(a, b, equal_nan=True)
    assert np.isnan(by_xarray.speed_m_s[7, 2])


def test_float32_depths_read_as_the_file_writes_them():
    """Regression (issue 28): a CMEMS file's float32 depth 0.494025 read through numpy as
    0.49402499198913574 planned 1 of 96 steps at another depth than the file."""
    times = np.datetime64("2020-01-01T00:00") + np.arange(4) * np.timedelta64(1, "h")
    depth = np.array([0.494025, 1.541375, 2.645669], dtype=np.float32)
    speed = np.full((4, 3), 1.25, dtype=np.float32)
    ds = xr.Dataset(
        {"speed": (("time", "depth"), speed, {"standard_name": "sea_water_speed", "units": "m s-1"})},
        coords={"time": times, "depth": ("depth", depth, {"units": "m", "positive": "down"})},
    )
    field = octcd.CurrentField.from_xarray(ds)
    assert field.depths_m.tolist() == [0.494025, 1.541375, 2.645669]
    assert field.speed_m_s[0, 0] == 1.25


def test_packing_fill_values_and_time_units_are_the_encodings():
    """A Dataset made in memory with HYCOM's encoding reads as its file would: the packed
    shorts' fill masked, unpacked by the scale, times by their units."""
    times = np.datetime64("2017-09-01T00:00") + np.arange(6) * np.timedelta64(3, "h")
    depth = np.array([0.0, 50.0, 100.0])
    u = np.full((6, 3), 0.6)
    u[2, 1] = np.nan
    v = np.full((6, 3), 0.8)
    ds = xr.Dataset(
        {"water_u": (("time", "depth"), u, {"units": "m/s"}), "water_v": (("time", "depth"), v, {"units": "m/s"})},
        coords={"time": times, "depth": ("depth", depth, {"units": "m", "positive": "down"})},
    )
    for name in ("water_u", "water_v"):
        ds[name].encoding = {"dtype": "int16", "scale_factor": 0.001, "_FillValue": np.int16(-30000)}
    ds["time"].encoding = {"units": "hours since 2000-01-01", "dtype": "float64"}
    field = octcd.CurrentField.from_xarray(ds)
    _, _, speeds = field.profiles()
    assert np.isnan(speeds[2, 1])
    assert speeds[0, 0] == np.hypot(600 * 0.001, 800 * 0.001)
    packed = [v for v in field.provenance["variables"] if v["name"] == "water_u"][0]
    assert "scale_factor = 0.001" in packed["attributes"] and "_FillValue = -30000" in packed["attributes"]
    assert any("hours since 2000-01-01" in c for c in field.provenance["conventions"])


class Recorded:
    """A lazily computed velocity component of a region, recording every block asked of it:
    u (or v) = base + 0.001 × (lat index) + 0.0001 × (lon index), m/s."""

    def __init__(self, shape, base):
        self.shape, self.dtype, self.ndim, self.base = shape, np.dtype("float32"), len(shape), base
        self.asked = []

    def __getitem__(self, key):
        self.asked.append(key)
        index = [np.atleast_1d(np.arange(n)[k]) for n, k in zip(self.shape, key)]
        grids = np.meshgrid(*index, indexing="ij")
        values = (self.base + 0.001 * grids[2] + 0.0001 * grids[3]).astype(np.float32)
        # An integer index drops its dimension, as numpy's does.
        return values.reshape([len(i) for i, k in zip(index, key) if not isinstance(k, (int, np.integer))])


def test_a_region_larger_than_memory_computes_only_the_site_s_chunks():
    import dask.array as da

    nt, nz, ny, nx = 8760, 40, 500, 500  # a year of hours, 40 levels: 350 GB of float32 each
    chunks = (nt, nz, 10, 10)
    u, v = Recorded((nt, nz, ny, nx), 0.9), Recorded((nt, nz, ny, nx), 0.4)
    lats = np.linspace(20.0, 30.0, ny)
    lons = np.linspace(-85.0, -75.0, nx)
    ds = xr.Dataset(
        {
            "u": (("time", "depth", "lat", "lon"), da.from_array(u, chunks=chunks, asarray=True, meta=np.array([], np.float32)),
                  {"standard_name": "eastward_sea_water_velocity", "units": "m s-1"}),
            "v": (("time", "depth", "lat", "lon"), da.from_array(v, chunks=chunks, asarray=True, meta=np.array([], np.float32)),
                  {"standard_name": "northward_sea_water_velocity", "units": "m s-1"}),
        },
        coords={
            "time": np.datetime64("2019-01-01T00:00") + np.arange(nt) * np.timedelta64(1, "h"),
            "depth": ("depth", np.arange(nz, dtype=np.float32) * 10.0, {"units": "m", "positive": "down"}),
            "lat": ("lat", lats, {"units": "degrees_north"}),
            "lon": ("lon", lons, {"units": "degrees_east"}),
        },
    )
    i, j = 123, 456
    field = octcd.CurrentField.from_xarray(ds, site=(lats[i], lons[j]))
    for component in (u, v):
        inside = lambda k, lo, hi: lo <= k < hi if isinstance(k, (int, np.integer)) else lo <= k.start < k.stop <= hi
        empty = lambda key: any(isinstance(k, slice) and k.stop <= k.start for k in key)
        asked = [k for k in component.asked if not empty(k)]
        assert asked, "the column was read"
        for key in asked:
            # Every block asked for lies in the site's chunk (10 × 10 columns): nothing of
            # another chunk was computed.
            assert inside(key[2], 120, 130) and inside(key[3], 450, 460), key
        # The column, block by block of times, each value once.
        size = lambda key: np.prod([1 if isinstance(k, (int, np.integer)) else k.stop - k.start for k in key])
        assert sum(size(k) for k in asked) == nt * nz
    _, depths, speeds = field.profiles()
    assert speeds.shape == (nt, nz)
    # The components as stored (single precision), their norm in double precision.
    stored = lambda base: np.float64(np.float32(base + 0.001 * i + 0.0001 * j))
    expected = np.hypot(stored(0.9), stored(0.4))
    assert np.all(speeds == expected)
    assert depths[-1] == 390.0


def test_from_xarray_needs_neither_h5py_nor_h5netcdf():
    script = textwrap.dedent(
        """
        import sys
        sys.modules["h5py"] = None
        sys.modules["h5netcdf"] = None
        import numpy as np, xarray as xr, octcd
        times = np.datetime64("2020-01-01") + np.arange(3) * np.timedelta64(1, "h")
        ds = xr.Dataset(
            {"speed": (("time", "depth"), np.ones((3, 2)), {"standard_name": "sea_water_speed"})},
            coords={"time": times, "depth": ("depth", [10.0, 20.0], {"units": "m"})},
        )
        print(octcd.CurrentField.from_xarray(ds).speed_m_s.shape)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "(3, 2)"


def test_an_interrupt_while_the_host_reads_is_raised_as_it_is():
    class Interrupting:
        shape, dtype, ndim = (4, 2), np.dtype("float64"), 2

        def __getitem__(self, key):
            raise KeyboardInterrupt

    import dask.array as da

    ds = xr.Dataset(
        {"speed": (("time", "depth"), da.from_array(Interrupting(), chunks=(4, 2), meta=np.array([], np.float64)), {"standard_name": "sea_water_speed"})},
        coords={
            "time": np.datetime64("2020-01-01") + np.arange(4) * np.timedelta64(1, "h"),
            "depth": ("depth", [10.0, 20.0], {"units": "m"}),
        },
    )
    import dask

    with dask.config.set(scheduler="synchronous"), pytest.raises(KeyboardInterrupt):
        octcd.CurrentField.from_xarray(ds)
