#!/usr/bin/env python3
"""Make the NetCDF test fixtures in tests/data/netcdf/ (all synthetic, except the real ADCP file).

How to run (from the repository root; the venv lives outside the repository):

    python3 -m venv /work/venv-fixtures
    /work/venv-fixtures/bin/pip install -r tests/data/netcdf/requirements.txt
    /work/venv-fixtures/bin/python tests/data/netcdf/make_fixtures.py

Made with CPython 3.11 and the versions pinned in requirements.txt (numpy, scipy, netCDF4 with
its bundled netCDF-C/HDF5, xarray, h5py). Options:

    --out DIR   write the files to DIR instead of this script's folder
    --check     make everything in a temporary folder and compare it byte for byte with the
                files beside this script (exit 1 on any difference)

Deterministic: every random draw comes from numpy.random.default_rng with a fixed seed, no
attribute holds the time of the run (no `history` with a date, no `date_created` now), and the
HDF5 writers do not record object times; with the same pinned versions a rerun gives the same
bytes (`--check` proves it). Another netCDF-C/HDF5 build may change bytes of the NetCDF-4 files
(`_NCProperties` names the library versions) but not the data.

The script also writes expected.json: the numbers that README.md states, computed by reading the
files back (netCDF4 without automatic masking/scaling, so packing, fill values and units are
applied here by hand, as a reader has to).

The real file adcp.ENU.b1.20200815.nc and MHKiT-LICENSE.md are copied here by hand from
MHKiT-Python (examples/data/tidal); this script reads the copy (if present) only to report its
expected numbers.
"""

import argparse
import datetime as dt
import filecmp
import hashlib
import json
import math
import os
import sys
import tempfile
import warnings

import h5py
import netCDF4
import numpy as np
import scipy
import scipy.io
import xarray as xr

# ---------------------------------------------------------------------------------------------
# Common constants
# ---------------------------------------------------------------------------------------------

SITE_LAT = 26.09  # the study site: 26.09 N, 79.8 W (Florida Current, off Fort Lauderdale)
SITE_LON = -79.8
EARTH_R_KM = 6371.0088  # mean Earth radius for haversine
UTC = dt.timezone.utc
EPOCH_2000 = dt.datetime(2000, 1, 1, tzinfo=UTC)
M2_HOURS = 12.42  # principal lunar semidiurnal period
HEADING_DEG = 8.0  # mean flow direction (towards), degrees clockwise from north

GLOBAL_NOTE = ("octcd test fixture: SYNTHETIC data written in this layout by "
               "tests/data/netcdf/make_fixtures.py; not real model or instrument output")


def current(depth_m, t_utc, scale=1.0):
    """Florida-Current-like velocity (u east, v north) in m/s.

    depth_m: depths below the surface (m, positive down), any shape; t_utc: datetimes (UTC) or
    seconds since 2000-01-01 as an array. Broadcasts depth over the last axis: result shape
    (len(t), *depth.shape)."""
    depth_m = np.asarray(depth_m, dtype=np.float64)
    if isinstance(t_utc, np.ndarray) and t_utc.dtype.kind == "f":
        th = t_utc / 3600.0
    else:
        th = np.array([(t - EPOCH_2000).total_seconds() / 3600.0 for t in t_utc])
    th = th.reshape((-1,) + (1,) * depth_m.ndim)
    phase = 2.0 * math.pi * th / M2_HOURS + 0.7
    base = 0.33 + 1.30 * np.exp(-depth_m / 150.0)  # 1.63 m/s at the surface, 0.42 at 400 m
    along = scale * base + 0.12 * np.exp(-depth_m / 300.0) * np.cos(phase)
    cross = 0.04 * np.sin(phase) + 0.0 * depth_m
    th_r = math.radians(HEADING_DEG)
    u = along * math.sin(th_r) + cross * math.cos(th_r)
    v = along * math.cos(th_r) - cross * math.sin(th_r)
    return u, v


def hourly(start, n, step_s=3600.0):
    return [start + dt.timedelta(seconds=step_s * k) for k in range(n)]


def since(times, origin, unit_s):
    return np.array([(t - origin).total_seconds() / unit_s for t in times], dtype=np.float64)


def rfc3339(t):
    """RFC 3339 UTC with 'Z', to the microsecond only where needed."""
    t = t.astimezone(UTC)
    if t.microsecond % 1000 == 0 and t.microsecond:
        return t.strftime("%Y-%m-%dT%H:%M:%S.") + f"{t.microsecond // 1000:03d}Z"
    if t.microsecond:
        return t.strftime("%Y-%m-%dT%H:%M:%S.%fZ")
    return t.strftime("%Y-%m-%dT%H:%M:%SZ")


def haversine_km(lat1, lon1, lat2, lon2):
    p1, p2 = math.radians(lat1), math.radians(lat2)
    dp = p2 - p1
    dl = math.radians(((lon2 - lon1 + 180.0) % 360.0) - 180.0)
    a = math.sin(dp / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2.0 * EARTH_R_KM * math.asin(math.sqrt(a))


def nearest(lats, lons):
    """Nearest grid point to the site by haversine over the full grid: (j, i, km)."""
    best = None
    for j, la in enumerate(lats):
        for i, lo in enumerate(lons):
            d = haversine_km(SITE_LAT, SITE_LON, float(la), float(lo))
            if best is None or d < best[2]:
                best = (j, i, d)
    return best


def r6(x):
    return float(round(float(x), 6))


# ---------------------------------------------------------------------------------------------
# 1. HYCOM GLBy0.08 layout (NetCDF-4, int16 packed)
# ---------------------------------------------------------------------------------------------

HYCOM_DEPTHS = [0, 2, 4, 6, 8, 10, 12, 15, 20, 25, 30, 35, 40, 45, 50, 60, 70, 80, 90, 100, 125,
                150, 200, 250, 300, 350, 400]
HYCOM_LAT = [25.96, 26.04, 26.12, 26.20]
HYCOM_LON = [280.04, 280.12, 280.20, 280.28]
HYCOM_LAND = (3, 0)  # (lat index, lon index): all fill
HYCOM_SHELF = (1, 0)  # seabed at 150 m: fill at 200 m and below
HYCOM_FILL = -30000


def make_hycom(path):
    rng = np.random.default_rng(20230801)
    t0 = dt.datetime(2023, 8, 1, 0, 0, tzinfo=UTC)
    times = hourly(t0, 48)
    depth = np.array(HYCOM_DEPTHS, dtype=np.float64)
    nt, nz, ny, nx = len(times), len(depth), len(HYCOM_LAT), len(HYCOM_LON)
    u = np.empty((nt, nz, ny, nx))
    v = np.empty_like(u)
    for j in range(ny):
        for i in range(nx):
            uu, vv = current(depth, times, scale=1.0 + 0.04 * (i - 1.5) - 0.03 * (j - 1.5))
            u[:, :, j, i] = uu + rng.normal(0.0, 0.01, uu.shape)
            v[:, :, j, i] = vv + rng.normal(0.0, 0.01, vv.shape)
    pu = np.round(u / 0.001).astype(np.int16)
    pv = np.round(v / 0.001).astype(np.int16)
    jl, il = HYCOM_LAND
    pu[:, :, jl, il] = HYCOM_FILL
    pv[:, :, jl, il] = HYCOM_FILL
    js, is_ = HYCOM_SHELF
    deep = depth > 150.0
    pu[:, deep, js, is_] = HYCOM_FILL
    pv[:, deep, js, is_] = HYCOM_FILL

    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        nc.set_auto_maskandscale(False)
        nc.setncatts({
            "classification_level": "UNCLASSIFIED",
            "distribution_statement": "Approved for public release. Distribution unlimited.",
            "downgrade_date": "not applicable",
            "classification_authority": "not applicable",
            "institution": "Fleet Numerical Meteorology and Oceanography Center",
            "source": "HYCOM archive file, GLBy0.08",
            "history": "archv2ncdf3z",
            "comment": "p-grid",
            "field_type": "instantaneous",
            "Conventions": "CF-1.6 NAVO_netcdf_v1.1",
            "title": "HYCOM GLBy0.08 layout",
            "octcd_fixture": GLOBAL_NOTE,
        })
        nc.createDimension("time", nt)
        nc.createDimension("depth", nz)
        nc.createDimension("lat", ny)
        nc.createDimension("lon", nx)
        vt = nc.createVariable("time", "f8", ("time",))
        vt.setncatts({"long_name": "Valid Time", "units": "hours since 2000-01-01 00:00:00",
                      "time_origin": "2000-01-01 00:00:00", "calendar": "gregorian",
                      "axis": "T", "NAVO_code": np.int32(13)})
        vt[:] = since(times, dt.datetime(2000, 1, 1, tzinfo=UTC), 3600.0)
        vtau = nc.createVariable("tau", "f8", ("time",))
        vtau.setncatts({"long_name": "Tau", "units": "hours",
                        "time_origin": "2023-08-01 00:00:00", "NAVO_code": np.int32(56)})
        vtau[:] = np.arange(nt, dtype=np.float64)
        vd = nc.createVariable("depth", "f8", ("depth",))
        vd.setncatts({"long_name": "Depth", "standard_name": "depth", "units": "m",
                      "positive": "down", "axis": "Z", "NAVO_code": np.int32(5)})
        vd[:] = depth
        vla = nc.createVariable("lat", "f8", ("lat",))
        vla.setncatts({"long_name": "Latitude", "standard_name": "latitude",
                       "units": "degrees_north", "point_spacing": "even", "axis": "Y",
                       "NAVO_code": np.int32(1)})
        vla[:] = np.array(HYCOM_LAT)
        vlo = nc.createVariable("lon", "f8", ("lon",))
        vlo.setncatts({"long_name": "Longitude", "standard_name": "longitude",
                       "units": "degrees_east", "modulo": "360 degrees", "point_spacing": "even",
                       "axis": "X", "NAVO_code": np.int32(2)})
        vlo[:] = np.array(HYCOM_LON)
        for name, data, ln, sn, code in (
                ("water_u", pu, "Eastward Water Velocity", "eastward_sea_water_velocity", 17),
                ("water_v", pv, "Northward Water Velocity", "northward_sea_water_velocity", 18)):
            var = nc.createVariable(name, "i2", ("time", "depth", "lat", "lon"), zlib=True,
                                    complevel=4, shuffle=True, chunksizes=(1, 14, ny, nx),
                                    fill_value=np.int16(HYCOM_FILL))
            var.set_auto_maskandscale(False)  # data below are the packed int16 values
            var.setncatts({"long_name": ln, "standard_name": sn, "units": "m/s",
                           "missing_value": np.int16(HYCOM_FILL),
                           "scale_factor": np.float32(0.001), "add_offset": np.float32(0.0),
                           "NAVO_code": np.int32(code)})
            var[:] = data


def expect_hycom(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        lat, lon, depth = nc["lat"][:], nc["lon"][:], nc["depth"][:]
        wu, wv = nc["water_u"], nc["water_v"]
        sf = float(wu.getncattr("scale_factor"))  # float32 0.001 widened to f64
        pu, pv = wu[:], wv[:]
        j, i, km = nearest(lat, lon)
        origin = dt.datetime(2000, 1, 1, tzinfo=UTC)

        def sp(ti, zi, jj, ii):
            return math.hypot(pu[ti, zi, jj, ii] * sf, pv[ti, zi, jj, ii] * sf)

        z150 = int(np.where(depth == 150.0)[0][0])
        z200 = int(np.where(depth == 200.0)[0][0])
        return {
            "format": nc.file_format,
            "n_time": len(t),
            "first_time": rfc3339(origin + dt.timedelta(hours=float(t[0]))),
            "last_time": rfc3339(origin + dt.timedelta(hours=float(t[-1]))),
            "time_raw_first": float(t[0]),
            "depths_m": [float(x) for x in depth],
            "nearest": {"lat_index": j, "lon_index": i, "lat": float(lat[j]),
                        "lon_0_360": float(lon[i]), "lon_180": float(lon[i]) - 360.0,
                        "distance_km": r6(km)},
            "scale_factor_f64": sf,
            "raw_water_u_t0_z0_nearest": int(pu[0, 0, j, i]),
            "raw_water_v_t0_z0_nearest": int(pv[0, 0, j, i]),
            "speed_t0_depth0_nearest": r6(sp(0, 0, j, i)),
            "speed_t0_depth100_nearest": r6(sp(0, HYCOM_DEPTHS.index(100), j, i)),
            "speed_t47_depth400_nearest": r6(sp(47, len(depth) - 1, j, i)),
            "land_point": {"lat_index": HYCOM_LAND[0], "lon_index": HYCOM_LAND[1],
                           "all_fill": bool((pu[:, :, HYCOM_LAND[0], HYCOM_LAND[1]]
                                             == HYCOM_FILL).all())},
            "shelf_point": {"lat_index": HYCOM_SHELF[0], "lon_index": HYCOM_SHELF[1],
                            "deepest_valid_m": 150.0,
                            "valid_at_150": bool((pu[:, z150, HYCOM_SHELF[0], HYCOM_SHELF[1]]
                                                  != HYCOM_FILL).all()),
                            "fill_from_200": bool((pu[:, z200:, HYCOM_SHELF[0], HYCOM_SHELF[1]]
                                                   == HYCOM_FILL).all())},
            "speed_range_valid": [r6(np.hypot(pu * sf, pv * sf)[pu != HYCOM_FILL].min()),
                                  r6(np.hypot(pu * sf, pv * sf)[pu != HYCOM_FILL].max())],
        }


# ---------------------------------------------------------------------------------------------
# 2. Copernicus Marine layout (NetCDF-4, float32, hours since 1950)
# ---------------------------------------------------------------------------------------------

CMEMS_DEPTHS = [0.494025, 1.541375, 2.645669, 3.819495, 5.078224, 6.440614, 7.92956, 9.572997,
                11.405, 13.46714, 15.81007, 18.49556, 21.59882, 25.21141, 29.44473, 34.43415,
                40.34405, 47.37369, 55.76429, 65.80727, 77.85385, 92.32607, 109.7293, 130.666,
                155.8507, 186.1256, 222.4752, 266.0403, 318.1274, 380.213]
CMEMS_LAT = [26.0, 26.083334, 26.166666]
CMEMS_LON = [-79.916664, -79.833336, -79.75]
CMEMS_SHELF = (0, 0)  # (lat, lon) index whose two deepest levels are NaN (below the seabed)


def make_cmems(path):
    rng = np.random.default_rng(19500101)
    t0 = dt.datetime(2023, 8, 1, 0, 30, tzinfo=UTC)  # hourly means, stamped at the half hour
    times = hourly(t0, 48)
    depth = np.array(CMEMS_DEPTHS, dtype=np.float32)
    lat = np.array(CMEMS_LAT, dtype=np.float32)
    lon = np.array(CMEMS_LON, dtype=np.float32)
    nt, nz, ny, nx = len(times), len(depth), len(lat), len(lon)
    u = np.empty((nt, nz, ny, nx), dtype=np.float32)
    v = np.empty_like(u)
    for j in range(ny):
        for i in range(nx):
            uu, vv = current(depth.astype(np.float64), times,
                             scale=0.95 + 0.03 * i - 0.02 * j)
            u[:, :, j, i] = uu + rng.normal(0.0, 0.01, uu.shape)
            v[:, :, j, i] = vv + rng.normal(0.0, 0.01, vv.shape)
    u[:, -2:, CMEMS_SHELF[0], CMEMS_SHELF[1]] = np.nan
    v[:, -2:, CMEMS_SHELF[0], CMEMS_SHELF[1]] = np.nan
    tvals = np.array(times_to_dt64(times))
    ds = xr.Dataset(
        {
            "uo": (("time", "depth", "latitude", "longitude"), u,
                   {"standard_name": "eastward_sea_water_velocity",
                    "long_name": "Eastward velocity",
                    "units": "m s-1", "unit_long": "Meters per second",
                    "valid_min": np.float32(-5.0), "valid_max": np.float32(5.0)}),
            "vo": (("time", "depth", "latitude", "longitude"), v,
                   {"standard_name": "northward_sea_water_velocity",
                    "long_name": "Northward velocity", "units": "m s-1",
                    "unit_long": "Meters per second",
                    "valid_min": np.float32(-5.0), "valid_max": np.float32(5.0)}),
        },
        coords={
            "time": ("time", tvals, {"standard_name": "time", "long_name": "Time", "axis": "T"}),
            "depth": ("depth", depth, {"standard_name": "depth", "long_name": "Depth",
                                       "units": "m", "positive": "down", "axis": "Z",
                                       "unit_long": "Meters"}),
            "latitude": ("latitude", lat, {"standard_name": "latitude", "long_name": "Latitude",
                                           "units": "degrees_north", "axis": "Y",
                                           "unit_long": "Degrees North"}),
            "longitude": ("longitude", lon, {"standard_name": "longitude",
                                             "long_name": "Longitude", "units": "degrees_east",
                                             "axis": "X", "unit_long": "Degrees East"}),
        },
        attrs={"Conventions": "CF-1.6",
               "title": "Copernicus Marine global physics analysis and forecast layout, hourly",
               "institution": "synthetic (Copernicus Marine layout only)",
               "source": "octcd fixture", "octcd_fixture": GLOBAL_NOTE},
    )
    enc = {
        "time": {"units": "hours since 1950-01-01", "calendar": "standard", "dtype": "float64",
                 "_FillValue": None},
        "depth": {"_FillValue": None},
        "latitude": {"_FillValue": None},
        "longitude": {"_FillValue": None},
        "uo": {"dtype": "float32", "_FillValue": np.float32(np.nan), "zlib": True,
               "complevel": 4, "shuffle": True, "chunksizes": (1, nz, ny, nx)},
        "vo": {"dtype": "float32", "_FillValue": np.float32(np.nan), "zlib": True,
               "complevel": 4, "shuffle": True, "chunksizes": (1, nz, ny, nx)},
    }
    ds.to_netcdf(path, format="NETCDF4", engine="netcdf4", encoding=enc)


def times_to_dt64(times):
    return [np.datetime64(t.replace(tzinfo=None), "ns") for t in times]


def expect_cmems(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        lat, lon, depth = nc["latitude"][:], nc["longitude"][:], nc["depth"][:]
        uo, vo = nc["uo"][:], nc["vo"][:]
        j, i, km = nearest(lat, lon)
        origin = dt.datetime(1950, 1, 1, tzinfo=UTC)
        sp = np.hypot(uo.astype(np.float64), vo.astype(np.float64))
        return {
            "format": nc.file_format,
            "n_time": len(t),
            "time_raw_first": float(t[0]),
            "first_time": rfc3339(origin + dt.timedelta(hours=float(t[0]))),
            "last_time": rfc3339(origin + dt.timedelta(hours=float(t[-1]))),
            "n_depth": len(depth),
            "depth_first_last_m": [float(depth[0]), float(depth[-1])],
            "nearest": {"lat_index": j, "lon_index": i, "lat": float(lat[j]),
                        "lon": float(lon[i]), "distance_km": r6(km)},
            "speed_t0_depth0_nearest": r6(sp[0, 0, j, i]),
            "speed_t0_depth_last_nearest": r6(sp[0, -1, j, i]),
            "nan_cells": {"lat_index": CMEMS_SHELF[0], "lon_index": CMEMS_SHELF[1],
                          "nan_levels_from_index": len(depth) - 2,
                          "count_nan_uo": int(np.isnan(uo).sum())},
        }


# ---------------------------------------------------------------------------------------------
# 3. CF timeSeriesProfile mooring, NetCDF-3 classic (scipy), cm/s + QC flags, jitter and a gap
# ---------------------------------------------------------------------------------------------

MOOR_DEPTHS = [380.0, 340.0, 300.0, 260.0, 220.0, 180.0, 140.0, 100.0, 60.0, 20.0]
MOOR_LAT, MOOR_LON = 26.10, -79.75
MOOR_GAP_AFTER = 30  # records 0..30 are hours 0..30; hour 31 is absent; record 31 is hour 32
MOOR_MISSING = np.float32(-999.0)
MOOR_VALID = np.array([-400.0, 400.0], dtype=np.float32)
FLAG_VALUES = np.array([1, 2, 3, 4, 9], dtype=np.int8)
FLAG_MEANINGS = "good probably_good suspect bad missing"

# (record, z index, u value cm/s or None to keep, u flag, v value or None, v flag, why)
MOOR_EVENTS = [
    (5, 3, None, 2, None, 2, "probably_good: kept"),
    (10, 2, 287.0, 3, -265.0, 3, "suspect, wild values inside valid_range: masked by the flag"),
    (20, 5, -305.5, 4, 310.25, 4, "bad, wild values inside valid_range: masked by the flag"),
    (33, 8, None, 1, 355.0, 4, "u good but v bad: the speed there is masked"),
    (40, 0, float(MOOR_MISSING), 9, float(MOOR_MISSING), 9, "missing_value, flag missing"),
    (41, 0, float(MOOR_MISSING), 9, float(MOOR_MISSING), 9, "missing_value, flag missing"),
    (50, 7, 512.0, 1, None, 1, "outside valid_range with a good flag: masked by valid_range"),
    (60, 9, float(MOOR_MISSING), 1, float(MOOR_MISSING), 1,
     "missing_value with a good flag: masked by missing_value"),
]


def moor_times():
    rng = np.random.default_rng(19700101)
    t0 = dt.datetime(2019, 3, 1, 0, 0, 0, tzinfo=UTC)
    n_nominal = 73  # hours 0..72, one of them absent -> 72 records
    steps_min = rng.uniform(59.9, 60.05, n_nominal - 1)
    offs = np.concatenate([[0.0], np.cumsum(steps_min)]) * 60.0  # seconds
    offs = np.round(offs, 3)  # millisecond stamps
    keep = [k for k in range(n_nominal) if k != MOOR_GAP_AFTER + 1]
    return t0, offs[keep]


class _ScipyNetCDF(scipy.io.netcdf_file):
    """scipy.io.netcdf_file with one fix: scipy 1.17.1 sorts scalar (0-d) variables after the
    record variables, so in a file with a record dimension their data lands inside the record
    block and netCDF-C refuses the file ("Unknown file format"). This puts non-record variables,
    scalars included, before the record ones; nothing else differs from scipy's writer."""

    def _write_var_array(self):
        if not self.variables:
            return super()._write_var_array()
        self.fp.write(scipy.io._netcdf.NC_VARIABLE)
        self._pack_int(len(self.variables))

        def sortkey(n):
            v = self.variables[n]
            if v.isrec:
                return (-1,)
            return v._shape or (0,)

        variables = sorted(self.variables, key=sortkey, reverse=True)
        for name in variables:
            self._write_var_metadata(name)
        self.__dict__["_recsize"] = sum(var._vsize for var in self.variables.values()
                                        if var.isrec)
        for name in variables:
            self._write_var_data(name)


def make_mooring_cf(path):
    rng = np.random.default_rng(1970)
    t0, offs = moor_times()
    tsec = (t0 - dt.datetime(1970, 1, 1, tzinfo=UTC)).total_seconds() + offs
    depth = np.array(MOOR_DEPTHS, dtype=np.float32)
    uu, vv = current(depth.astype(np.float64), tsec - (EPOCH_2000.timestamp()))
    u = (uu * 100.0 + rng.normal(0.0, 1.0, uu.shape)).astype(np.float32)
    v = (vv * 100.0 + rng.normal(0.0, 1.0, vv.shape)).astype(np.float32)
    uq = np.ones(u.shape, dtype=np.int8)
    vq = np.ones(v.shape, dtype=np.int8)
    for rec, zi, uval, uflag, vval, vflag, _ in MOOR_EVENTS:
        if uval is not None:
            u[rec, zi] = uval
        if vval is not None:
            v[rec, zi] = vval
        uq[rec, zi] = uflag
        vq[rec, zi] = vflag

    f = _ScipyNetCDF(path, "w", version=1)
    f.Conventions = "CF-1.8"
    f.featureType = "timeSeriesProfile"
    f.cdm_data_type = "TimeSeriesProfile"
    f.title = "Moored ADCP, single station, CF timeSeriesProfile"
    f.institution = "synthetic"
    f.octcd_fixture = GLOBAL_NOTE
    f.createDimension("time", None)  # record dimension
    f.createDimension("z", len(depth))
    f.createDimension("name_strlen", 16)
    st = f.createVariable("station_name", "c", ("name_strlen",))
    st.cf_role = "timeseries_id"
    st.long_name = "station name"
    st[:] = np.array(list("FC-MOORING-01".ljust(16, "\0")), dtype="S1")
    la = f.createVariable("lat", "d", ())
    la.standard_name = "latitude"
    la.units = "degrees_north"
    la[()] = MOOR_LAT
    lo = f.createVariable("lon", "d", ())
    lo.standard_name = "longitude"
    lo.units = "degrees_east"
    lo[()] = MOOR_LON
    tv = f.createVariable("time", "d", ("time",))
    tv.standard_name = "time"
    tv.long_name = "time of the ensemble start"
    tv.units = "seconds since 1970-01-01T00:00:00Z"
    tv.axis = "T"
    tv[:] = tsec
    dv = f.createVariable("depth", "f", ("z",))
    dv.standard_name = "depth"
    dv.long_name = "nominal depth of the bin centre"
    dv.units = "m"
    dv.positive = "down"
    dv.axis = "Z"
    dv[:] = depth
    for name, data, sn, qname in (("u", u, "eastward_sea_water_velocity", "u_qc"),
                                  ("v", v, "northward_sea_water_velocity", "v_qc")):
        var = f.createVariable(name, "f", ("time", "z"))
        var.standard_name = sn
        var.long_name = ("eastward" if name == "u" else "northward") + " current"
        var.units = "cm/s"
        var.missing_value = MOOR_MISSING
        var.valid_range = MOOR_VALID
        var.ancillary_variables = qname
        var.coordinates = "time depth lat lon"
        var[:] = data
    for qname, data, sn in (("u_qc", uq, "eastward_sea_water_velocity status_flag"),
                            ("v_qc", vq, "northward_sea_water_velocity status_flag")):
        q = f.createVariable(qname, "b", ("time", "z"))
        q.standard_name = sn
        q.long_name = "quality flag of " + qname[0]
        q.flag_values = FLAG_VALUES
        q.flag_meanings = FLAG_MEANINGS
        q.coordinates = "time depth lat lon"
        q[:] = data
    f.close()


def expect_mooring_cf(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        depth = nc["depth"][:]
        u, v = nc["u"][:].astype(np.float64), nc["v"][:].astype(np.float64)
        uq, vq = nc["u_qc"][:], nc["v_qc"][:]
        lo, hi = (float(x) for x in nc["u"].valid_range)
        mv = float(nc["u"].missing_value)

        def bad(x, q):
            return (q >= 3) | (x == mv) | (x < lo) | (x > hi)

        masked = bad(u, uq) | bad(v, vq)
        sp = np.hypot(u, v) / 100.0
        sp[masked] = np.nan
        origin = dt.datetime(1970, 1, 1, tzinfo=UTC)
        d = np.diff(t) / 60.0
        gap = int(np.argmax(d))
        dmin = np.delete(d, gap)
        return {
            "format": nc.file_format,
            "record_dimension": "time",
            "n_records": len(t),
            "first_time": rfc3339(origin + dt.timedelta(seconds=float(t[0]))),
            "last_time": rfc3339(origin + dt.timedelta(seconds=float(t[-1]))),
            "interval_minutes_without_gap": [r6(dmin.min()), r6(dmin.max())],
            "gap": {"after_record": gap, "between": [
                rfc3339(origin + dt.timedelta(seconds=float(t[gap]))),
                rfc3339(origin + dt.timedelta(seconds=float(t[gap + 1])))],
                "minutes": r6(d[gap])},
            "depths_file_order_m": [float(x) for x in depth],
            "station": {"lat": MOOR_LAT, "lon": MOOR_LON,
                        "distance_km": r6(haversine_km(SITE_LAT, SITE_LON, MOOR_LAT, MOOR_LON))},
            "speed_m_s_record0_depth20": r6(sp[0, list(depth).index(20.0)]),
            "speed_m_s_record0_depth380": r6(sp[0, list(depth).index(380.0)]),
            "masked_cells_record_z": [[int(a), int(b)] for a, b in zip(*np.nonzero(masked))],
            "n_masked": int(masked.sum()),
            "kept_probably_good_cell": [5, 3, r6(sp[5, 3])],
        }


# ---------------------------------------------------------------------------------------------
# 4./5. Height axis positive up (CDF-2), speed only; and the misspelled 'postive'
# ---------------------------------------------------------------------------------------------

UP_Z = [-380.0, -340.0, -300.0, -260.0, -220.0, -180.0, -140.0, -100.0, -60.0, -20.0]
UP_FILL = np.float32(-9999.0)
UP_FILL_CELLS = [(12, 9), (13, 9)]  # (time, z index): fill (top bin lost to surface side lobes)


def make_mooring_up(path, misspelled=False):
    rng = np.random.default_rng(1900)
    t0 = dt.datetime(2018, 6, 1, 0, 0, tzinfo=UTC)
    times = hourly(t0, 48)
    z = np.array(UP_Z, dtype=np.float32)
    uu, vv = current(-z.astype(np.float64), times)
    s = (np.hypot(uu, vv) + rng.normal(0.0, 0.01, uu.shape)).astype(np.float32)
    for ti, zi in UP_FILL_CELLS:
        s[ti, zi] = UP_FILL
    f = scipy.io.netcdf_file(path, "w", version=2)
    f.Conventions = "CF-1.8"
    f.featureType = "timeSeriesProfile"
    f.title = "Moored current meter string, speed only, height axis"
    f.institution = "synthetic"
    f.octcd_fixture = GLOBAL_NOTE
    if misspelled:
        f.geospatial_vertical_positive = "up"
        f.geospatial_vertical_units = "m"
    f.createDimension("time", len(times))
    f.createDimension("z", len(z))
    la = f.createVariable("lat", "d", ())
    la.standard_name = "latitude"
    la.units = "degrees_north"
    la[()] = 26.08
    lo = f.createVariable("lon", "d", ())
    lo.standard_name = "longitude"
    lo.units = "degrees_east"
    lo[()] = -79.81
    tv = f.createVariable("time", "d", ("time",))
    tv.standard_name = "time"
    tv.units = "days since 1900-01-01 00:00:00Z"
    tv.calendar = "gregorian"
    tv.axis = "T"
    tv[:] = since(times, dt.datetime(1900, 1, 1, tzinfo=UTC), 86400.0)
    zv = f.createVariable("z", "f", ("z",))
    zv.long_name = "height relative to the sea surface (negative below it)"
    zv.units = "m"
    zv.axis = "Z"
    if misspelled:
        zv.postive = "up"
    else:
        zv.positive = "up"
    zv[:] = z
    sv = f.createVariable("sea_water_speed", "f", ("time", "z"))
    sv.standard_name = "sea_water_speed"
    sv.long_name = "current speed"
    sv.units = "m s-1"
    sv._FillValue = UP_FILL
    sv.coordinates = "time z lat lon"
    sv[:] = s
    f.close()


def expect_mooring_up(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        z = nc["z"][:]
        s = nc["sea_water_speed"][:]
        fill = float(nc["sea_water_speed"]._FillValue)
        origin = dt.datetime(1900, 1, 1, tzinfo=UTC)

        def stamp(days):
            sec = round(float(days) * 86400.0, 3)
            return rfc3339(origin + dt.timedelta(seconds=sec))

        zl = [float(x) for x in z]
        return {
            "format": nc.file_format,
            "n_time": len(t),
            "time_raw_first": float(t[0]),
            "first_time": stamp(t[0]),
            "last_time": stamp(t[-1]),
            "z_file_order_m": zl,
            "depth_below_surface_m": [-x for x in zl],
            "attrs_z": {k: str(nc["z"].getncattr(k)) for k in nc["z"].ncattrs()},
            "global_vertical_positive": getattr(nc, "geospatial_vertical_positive", None),
            "speed_t0_depth20": r6(s[0, zl.index(-20.0)]),
            "speed_t0_depth380": r6(s[0, zl.index(-380.0)]),
            "fill_cells_time_z": [[a, b] for a, b in UP_FILL_CELLS],
            "n_fill": int((s == fill).sum()),
            "station": {"lat": 26.08, "lon": -79.81,
                        "distance_km": r6(haversine_km(SITE_LAT, SITE_LON, 26.08, -79.81))},
        }


# ---------------------------------------------------------------------------------------------
# 6. CDF-5 column (netCDF4 NETCDF3_64BIT_DATA), int64 time in minutes
# ---------------------------------------------------------------------------------------------

CDF5_DEPTHS = [5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0, 95.0]


def make_cdf5(path):
    rng = np.random.default_rng(20170901)
    t0 = dt.datetime(2017, 9, 1, 0, 0, tzinfo=UTC)
    times = hourly(t0, 48)
    depth = np.array(CDF5_DEPTHS)
    uu, vv = current(depth, times)
    u = (uu + rng.normal(0.0, 0.01, uu.shape)).astype(np.float32)
    v = (vv + rng.normal(0.0, 0.01, vv.shape)).astype(np.float32)
    with netCDF4.Dataset(path, "w", format="NETCDF3_64BIT_DATA") as nc:
        nc.set_auto_maskandscale(False)
        nc.title = "Profile column, CDF-5"
        nc.octcd_fixture = GLOBAL_NOTE
        nc.createDimension("time", None)
        nc.createDimension("depth", len(depth))
        tv = nc.createVariable("time", "i8", ("time",))
        tv.units = "minutes since 2017-09-01 00:00"
        tv[:] = np.arange(len(times), dtype=np.int64) * 60
        dv = nc.createVariable("depth", "f8", ("depth",))
        dv.units = "m"
        dv.positive = "down"
        dv[:] = depth
        npg = nc.createVariable("n_pings", "u2", ("time",))
        npg.long_name = "pings in the ensemble"
        npg[:] = np.full(len(times), 600, dtype=np.uint16)
        for name, data in (("u", u), ("v", v)):
            var = nc.createVariable(name, "f4", ("time", "depth"))
            var.units = "m s-1"
            var[:] = data


def expect_cdf5(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        u, v = nc["u"][:].astype(np.float64), nc["v"][:].astype(np.float64)
        origin = dt.datetime(2017, 9, 1, tzinfo=UTC)
        return {
            "format": nc.file_format,
            "time_dtype": str(nc["time"].dtype),
            "n_time": len(t),
            "first_time": rfc3339(origin + dt.timedelta(minutes=int(t[0]))),
            "last_time": rfc3339(origin + dt.timedelta(minutes=int(t[-1]))),
            "depths_m": [float(x) for x in nc["depth"][:]],
            "speed_t0_depth5": r6(math.hypot(u[0, 0], v[0, 0])),
            "speed_t47_depth95": r6(math.hypot(u[47, -1], v[47, -1])),
        }


# ---------------------------------------------------------------------------------------------
# 7./8./10./11. dolfyn layout (xarray + netCDF4), like the real Signature1000 file
# ---------------------------------------------------------------------------------------------

DOLFYN_T0 = dt.datetime(2021, 6, 10, 14, 5, 0, 250000, tzinfo=UTC)


def _dolfyn_attrs(orientation, coord_sys, **extra):
    a = {
        "fs": np.int32(1), "n_bin": np.int32(600), "n_fft": np.int32(600),
        "description": 'Binned averages calculated from ensembles of size "n_bin"',
        "inst_model": "Signature500", "inst_make": "Nortek", "inst_type": "ADCP",
        "rotate_vars": ["vel"], "n_beams": np.int32(4),
        "cell_size": np.float64(2.0), "blank_dist": np.float64(1.0),
        "orientation": orientation, "coord_sys": coord_sys,
        "has_imu": np.int32(0), "declination": np.float64(-6.2),
        "complex_vars": [], "octcd_fixture": GLOBAL_NOTE,
    }
    a.update(extra)
    return a


def _dolfyn_encode(ds, path, time_units, time_dtype):
    enc = {}
    for k in ds.variables:
        if k in ("dir",) and ds[k].dtype.kind in "OU":
            enc[k] = {}
            continue
        e = {"zlib": True, "complevel": 1, "shuffle": True}
        if ds[k].dtype.kind == "f":
            e["_FillValue"] = np.float32(np.nan) if ds[k].dtype == np.float32 else np.nan
        enc[k] = e
    enc["time"] = {"units": time_units, "calendar": "proleptic_gregorian", "dtype": time_dtype,
                   "zlib": True, "complevel": 1, "shuffle": True}
    ds.to_netcdf(path, format="NETCDF4", engine="netcdf4", encoding=enc)


def dolfyn_down_dataset(seed, coord_sys="earth", all_nan=False):
    rng = np.random.default_rng(seed)
    n = 100
    jitter_ns = rng.integers(-400_000, 400_000, n)  # instrument clock: +-0.4 ms, ns resolution
    jitter_ns[0] = 0
    t0_64 = np.datetime64(DOLFYN_T0.replace(tzinfo=None), "ns")
    t64 = t0_64 + (np.arange(n) * 600 * 10**9 + jitter_ns).astype("timedelta64[ns]")
    tsec = (t64 - np.datetime64("2000-01-01T00:00:00", "ns")).astype(np.int64) / 1e9
    rng_m = np.arange(2.0, 61.0, 2.0)  # 30 cells, 2..60 m
    heave = 0.3 * np.sin(2 * math.pi * np.arange(n) / 7.0)
    inst_depth = (10.0 + heave + rng.normal(0, 0.02, n)).astype(np.float32)
    bin_depth = inst_depth[:, None].astype(np.float64) + rng_m[None, :]  # (time, range)
    u = np.empty((n, len(rng_m)))
    v = np.empty_like(u)
    for k in range(n):
        uu, vv = current(bin_depth[k], tsec[k:k + 1])
        u[k], v[k] = uu[0], vv[0]
    u += rng.normal(0, 0.02, u.shape)
    v += rng.normal(0, 0.02, v.shape)
    w1 = rng.normal(0, 0.01, u.shape)
    w2 = w1 + rng.normal(0, 0.005, u.shape)
    vel = np.stack([u, v, w1, w2]).transpose(0, 2, 1).astype(np.float32)  # (dir, range, time)
    vel[:, rng_m > 48.0, :] = np.nan  # beyond 48 m range: near the seabed, side-lobe
    if coord_sys == "beam":
        # beam velocities of a 25-degree Janus: just a fixed mix of the earth ones
        b = math.sin(math.radians(25))
        c = math.cos(math.radians(25))
        e, nn, w = vel[0], vel[1], vel[2]
        vel = np.stack([e * b + w * c, -e * b + w * c, nn * b + w * c, -nn * b + w * c])
        vel = vel.astype(np.float32)
    if all_nan:
        vel[:] = np.nan
    dirs = np.array([1, 2, 3, 4], dtype=np.int32) if coord_sys == "beam" else \
        np.array(["E", "N", "U1", "U2"], dtype=object)
    rho = np.full(n, 1024.5, dtype=np.float32)
    pressure = (inst_depth.astype(np.float64) * 9.81 * 1024.5 / 1e4).astype(np.float32)
    ds = xr.Dataset(
        {
            "vel": (("dir", "range", "time"), vel, {"units": "m/s"}),
            "pressure": ("time", pressure, {"units": "dbar"}),
            "temp": ("time", (26.5 + 0.1 * np.sin(np.arange(n) / 9)).astype(np.float32),
                     {"units": "deg C"}),
            "heading": ("time", (180 + rng.normal(0, 2, n)).astype(np.float32), {"units": "deg"}),
            "pitch": ("time", rng.normal(0, 1.5, n).astype(np.float32), {"units": "deg"}),
            "roll": ("time", (180 + rng.normal(0, 1.5, n)).astype(np.float32),
                     {"units": "deg"}),
            "water_density": ("time", rho, {"units": "kg m-3", "long_name": "Water Density",
                                            "standard_name": "sea_water_density"}),
            "depth": ("time", inst_depth, {"units": "m", "long_name": "Depth to Instrument",
                                           "standard_name": "depth", "positive": "down"}),
        },
        coords={"time": ("time", t64), "range": ("range", rng_m, {"units": "m"}),
                "dir": ("dir", dirs)},
        attrs=_dolfyn_attrs("down", coord_sys, n_cells=np.int32(len(rng_m))),
    )
    return ds


def make_adcp_down(path, seed=6102021, coord_sys="earth", all_nan=False):
    ds = dolfyn_down_dataset(seed, coord_sys=coord_sys, all_nan=all_nan)
    t0 = str(ds.time.values[0]).replace("T", " ")
    _dolfyn_encode(ds, path, f"nanoseconds since {t0}", "int64")


def expect_dolfyn(path):
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        t = nc["time"][:]
        units = nc["time"].units
        rng_m = nc["range"][:]
        vel = nc["vel"][:]
        dirs = [str(x) for x in nc["dir"][:]]
        out = {"format": nc.file_format, "n_time": len(t), "time_units": units,
               "time_dtype": str(nc["time"].dtype), "dims_vel": list(nc["vel"].dimensions),
               "dir": dirs, "range_first_last_m": [float(rng_m[0]), float(rng_m[-1])],
               "n_range": len(rng_m),
               "coord_sys": nc.coord_sys, "orientation": nc.orientation,
               "vel_all_nan": bool(np.isnan(vel).all()),
               "variables": sorted(nc.variables)}
        ref = units.split(" since ")[1]
        unit = units.split(" since ")[0]
        ref_t = dt.datetime.fromisoformat(ref[:26] if "." in ref else ref).replace(tzinfo=UTC)
        scale = {"nanoseconds": 1e-9, "seconds": 1.0}[unit]
        if unit == "nanoseconds":
            frac_ns = int((ref.split(".") + ["0"])[1].ljust(9, "0")[:9]) if "." in ref else 0
            base = ref_t.replace(microsecond=0)
            first_ns = frac_ns + int(t[0])
            last_ns = frac_ns + int(t[-1])
            out["first_time"] = rfc3339(base + dt.timedelta(microseconds=first_ns // 1000))
            out["first_time_ns_exact"] = base.strftime("%Y-%m-%dT%H:%M:%S") + \
                f".{first_ns % 10**9:09d}Z"
            out["last_time_ns_exact"] = (base + dt.timedelta(seconds=last_ns // 10**9)).strftime(
                "%Y-%m-%dT%H:%M:%S") + f".{last_ns % 10**9:09d}Z"
        else:
            out["first_time"] = rfc3339(ref_t + dt.timedelta(seconds=float(t[0]) * scale))
            out["last_time"] = rfc3339(ref_t + dt.timedelta(seconds=float(t[-1]) * scale))
        if not out["vel_all_nan"] and nc.coord_sys == "earth":
            sp = np.hypot(vel[0].astype(np.float64), vel[1].astype(np.float64))  # (range, time)
            out["speed_t0_range_first"] = r6(sp[0, 0])
            valid = ~np.isnan(sp)
            out["max_valid_range_m"] = float(rng_m[valid.any(axis=1)].max())
        if "depth" in nc.variables:
            d = nc["depth"][:]
            out["depth_t0_m"] = r6(d[0])
            out["depth_min_max_m"] = [r6(d.min()), r6(d.max())]
            if nc.orientation == "down":
                out["bin0_depth_below_surface_t0_m"] = r6(float(d[0]) + float(rng_m[0]))
        if "pressure" in nc.variables:
            p = nc["pressure"][:]
            out["pressure_t0_dbar"] = r6(p[0])
        if "h_deploy" in nc.ncattrs():
            out["h_deploy_m"] = float(nc.h_deploy)
        return out


def make_adcp_nodepth(path):
    """Bottom-mounted, looking up (AHRS instrument: orientation 'AHRS'), no depth variable."""
    rng = np.random.default_rng(7012021)
    n = 96
    t0 = dt.datetime(2021, 7, 1, 0, 0, 0, tzinfo=UTC)
    tt = [t0 + dt.timedelta(seconds=600.0 * k) for k in range(n)]
    t64 = np.array([np.datetime64(t.replace(tzinfo=None), "ns") for t in tt])
    h_deploy = 0.5
    rng_m = np.arange(2.5, 41.0, 2.0)  # 20 cells 2.5..40.5 m above the bed (h_deploy included)
    tsec = np.array([(t - EPOCH_2000).total_seconds() for t in tt])
    tide = 0.6 * np.cos(2 * math.pi * (tsec / 3600.0) / M2_HOURS)
    water_depth = 40.0 + tide  # m
    rho = 1024.5
    pressure = ((water_depth - h_deploy) * 9.81 * rho / 1e4).astype(np.float32)  # dbar
    u = np.empty((n, len(rng_m)))
    v = np.empty_like(u)
    for k in range(n):
        bd = water_depth[k] - rng_m  # depth below the surface of each bin
        uu, vv = current(np.clip(bd, 0, None), tsec[k:k + 1])
        u[k], v[k] = uu[0], vv[0]
        above = rng_m > 0.94 * water_depth[k]  # side-lobe / above-surface
        u[k, above] = np.nan
        v[k, above] = np.nan
    u += rng.normal(0, 0.02, u.shape)
    v += rng.normal(0, 0.02, v.shape)
    w1 = np.where(np.isnan(u), np.nan, rng.normal(0, 0.01, u.shape))
    w2 = np.where(np.isnan(u), np.nan, w1 + rng.normal(0, 0.005, u.shape))
    vel = np.stack([u, v, w1, w2]).transpose(0, 2, 1).astype(np.float32)
    om = np.zeros((3, 3, n), dtype=np.float32)  # earth x inst: identity, Z up
    om[0, 0] = om[1, 1] = om[2, 2] = 1.0
    ds = xr.Dataset(
        {
            "vel": (("dir", "range", "time"), vel, {"units": "m/s"}),
            "pressure": ("time", pressure, {"units": "dbar"}),
            "temp": ("time", np.full(n, 25.8, dtype=np.float32), {"units": "deg C"}),
            "orientmat": (("earth", "inst", "time"), om),
            "heading": ("time", (10 + rng.normal(0, 0.5, n)).astype(np.float32), {"units": "deg"}),
            "pitch": ("time", rng.normal(0, 0.3, n).astype(np.float32), {"units": "deg"}),
            "roll": ("time", rng.normal(0, 0.3, n).astype(np.float32), {"units": "deg"}),
        },
        coords={"time": ("time", t64), "range": ("range", rng_m),
                "dir": ("dir", np.array(["E", "N", "U1", "U2"], dtype=object)),
                "earth": ("earth", np.array(["E", "N", "U"], dtype=object)),
                "inst": ("inst", np.array(["X", "Y", "Z"], dtype=object))},
        attrs=_dolfyn_attrs("AHRS", "earth", orient_status="AHRS-3D",
                            has_imu=np.int32(1), h_deploy=np.float64(h_deploy),
                            n_cells=np.int32(len(rng_m)), inst_model="Signature1000"),
    )
    _dolfyn_encode_nodepth(ds, path)


def _dolfyn_encode_nodepth(ds, path):
    enc = {}
    for k in ds.variables:
        if ds[k].dtype.kind in "OU":
            enc[k] = {}
            continue
        e = {"zlib": True, "complevel": 1, "shuffle": True}
        if ds[k].dtype.kind == "f":
            e["_FillValue"] = np.float32(np.nan) if ds[k].dtype == np.float32 else np.nan
        enc[k] = e
    enc["time"] = {"units": "seconds since 1970-01-01 00:00:00", "calendar": "proleptic_gregorian",
                   "dtype": "float64", "zlib": True, "complevel": 1, "shuffle": True}
    ds.to_netcdf(path, format="NETCDF4", engine="netcdf4", encoding=enc)


# ---------------------------------------------------------------------------------------------
# Bad files
# ---------------------------------------------------------------------------------------------

def write_text(path):
    with open(path, "w", newline="\n") as f:
        f.write("time,depth_m,u_m_s,v_m_s\n")
        f.write("2023-08-01T00:00:00Z,10,0.21,1.58\n")
        f.write("2023-08-01T00:00:00Z,20,0.20,1.52\n")
        f.write("# a CSV file with a .nc name: not NetCDF\n")


def truncate_copy(src, dst, frac=0.6):
    with open(src, "rb") as f:
        data = f.read()
    n = int(len(data) * frac)
    with open(dst, "wb") as f:
        f.write(data[:n])
    return len(data), n


def make_plain_hdf5(path):
    rng = np.random.default_rng(5)
    with h5py.File(path, "w", libver="earliest", track_order=False) as f:
        d = f.create_dataset("velocity", data=rng.normal(1.0, 0.2, (48, 27)).astype(np.float32),
                             track_times=False)
        d.attrs["units"] = "m/s"
        d.attrs["description"] = "speed (time x depth) with no dimension scales"
        t = f.create_dataset("time", data=np.arange(48, dtype=np.float64), track_times=False)
        t.attrs["units"] = "hours since 2023-08-01 00:00:00"


def simple_column(nt=48, depths=(10.0, 50.0, 100.0, 200.0), seed=42):
    rng = np.random.default_rng(seed)
    t0 = dt.datetime(2023, 8, 1, tzinfo=UTC)
    times = hourly(t0, nt)
    depth = np.array(depths)
    uu, vv = current(depth, times)
    u = (uu + rng.normal(0, 0.01, uu.shape)).astype(np.float32)
    v = (vv + rng.normal(0, 0.01, vv.shape)).astype(np.float32)
    return times, depth, u, v


def scipy_column(path, version, u_units="m s-1", calendar=None):
    """A valid CF column (time 48 h, depth 10/50/100/200 m, scalar lat/lon, u/v) made with scipy,
    spoiled by one attribute: u/v units (values converted to them), or the time calendar."""
    times, depth, u, v = simple_column()
    f = scipy.io.netcdf_file(path, "w", version=version)
    f.Conventions = "CF-1.8"
    f.octcd_fixture = GLOBAL_NOTE
    f.createDimension("time", len(times))
    f.createDimension("depth", len(depth))
    tv = f.createVariable("time", "d", ("time",))
    tv.standard_name = "time"
    tv.units = "hours since 2023-08-01 00:00:00"
    if calendar:
        tv.calendar = calendar
    tv[:] = np.arange(len(times), dtype=np.float64)
    dv = f.createVariable("depth", "d", ("depth",))
    dv.standard_name = "depth"
    dv.units = "m"
    dv.positive = "down"
    dv[:] = depth
    for nm, val, sn, un in (("lat", 26.09, "latitude", "degrees_north"),
                            ("lon", -79.8, "longitude", "degrees_east")):
        x = f.createVariable(nm, "d", ())
        x.standard_name = sn
        x.units = un
        x[()] = val
    fac = 1.0 / 0.514444 if u_units == "knots" else 1.0  # 1 knot = 0.514444 m/s
    for nm, data, sn in (("u", u, "eastward_sea_water_velocity"),
                         ("v", v, "northward_sea_water_velocity")):
        x = f.createVariable(nm, "f", ("time", "depth"))
        x.standard_name = sn
        x.units = u_units
        x[:] = (data * fac).astype(np.float32)
    f.close()


def nc4_column(nc, title, nt, depth, calendar=None):
    """The skeleton of an hourly netCDF4 column: globals, dims, time and depth, in that order."""
    nc.Conventions = "CF-1.8"
    nc.title = title
    nc.octcd_fixture = GLOBAL_NOTE
    nc.createDimension("time", nt)
    nc.createDimension("depth", len(depth))
    tv = nc.createVariable("time", "f8", ("time",))
    tv.standard_name = "time"
    tv.units = "hours since 2023-08-01 00:00:00"
    if calendar is not None:
        tv.calendar = calendar
    tv[:] = np.arange(nt, dtype=np.float64)
    dv = nc.createVariable("depth", "f8", ("depth",))
    dv.standard_name = "depth"
    dv.units = "m"
    dv.positive = "down"
    dv[:] = depth


def make_no_velocity(path):
    """NETCDF4_CLASSIC (HDF5 with the classic data model): temperature and salinity only."""
    times, depth, _, _ = simple_column()
    rng = np.random.default_rng(7)
    with netCDF4.Dataset(path, "w", format="NETCDF4_CLASSIC") as nc:
        nc4_column(nc, "CTD-like column without currents", len(times), depth)
        for nm, val, sn, un in (("lat", 26.09, "latitude", "degrees_north"),
                                ("lon", -79.8, "longitude", "degrees_east")):
            x = nc.createVariable(nm, "f8", ())
            x.standard_name = sn
            x.units = un
            x[:] = val
        t = 28.0 - 0.04 * depth[None, :] + rng.normal(0, 0.05, (len(times), len(depth)))
        s = 36.0 + 0.002 * depth[None, :] + rng.normal(0, 0.01, (len(times), len(depth)))
        x = nc.createVariable("temperature", "f4", ("time", "depth"), zlib=True)
        x.standard_name = "sea_water_potential_temperature"
        x.units = "degC"
        x[:] = t.astype(np.float32)
        x = nc.createVariable("salinity", "f4", ("time", "depth"), zlib=True)
        x.standard_name = "sea_water_practical_salinity"
        x.units = "1"
        x[:] = s.astype(np.float32)


def make_two_eastward(path):
    times, depth, u, v = simple_column(seed=43)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        nc4_column(nc, "Column with total and detided currents (two eastward components)",
                   len(times), depth, calendar="gregorian")
        for nm, data, sn, ln in (
                ("u_total", u, "eastward_sea_water_velocity", "eastward current, total"),
                ("u_detided", u - 0.02, "eastward_sea_water_velocity",
                 "eastward current, tide removed"),
                ("v_total", v, "northward_sea_water_velocity", "northward current, total")):
            x = nc.createVariable(nm, "f4", ("time", "depth"), zlib=True)
            x.standard_name = sn
            x.long_name = ln
            x.units = "m s-1"
            x[:] = data.astype(np.float32)


def make_wrong_dims(path):
    times, depth, u, v = simple_column(seed=44)
    with netCDF4.Dataset(path, "w", format="NETCDF4") as nc:
        nc.Conventions = "CF-1.8"
        nc.title = "Single-depth current time series: u(time), v(time), no vertical axis"
        nc.octcd_fixture = GLOBAL_NOTE
        nc.createDimension("time", len(times))
        tv = nc.createVariable("time", "f8", ("time",))
        tv.standard_name = "time"
        tv.units = "hours since 2023-08-01 00:00:00"
        tv[:] = np.arange(len(times), dtype=np.float64)
        for nm, data, sn in (("u", u[:, 0], "eastward_sea_water_velocity"),
                             ("v", v[:, 0], "northward_sea_water_velocity")):
            x = nc.createVariable(nm, "f4", ("time",))
            x.standard_name = sn
            x.units = "m s-1"
            x[:] = data


BIG_NUMRECS = 2**31 - 1


def make_big_dims(path):
    """CDF-1 with a record dimension, 1 record written, then numrecs patched to 2^31-1."""
    times, depth, u, v = simple_column(nt=1)
    f = scipy.io.netcdf_file(path, "w", version=1)
    f.Conventions = "CF-1.8"
    f.createDimension("time", None)
    f.createDimension("depth", len(depth))
    tv = f.createVariable("time", "d", ("time",))
    tv.standard_name = "time"
    tv.units = "hours since 2023-08-01 00:00:00"
    tv[:] = np.zeros(1)
    dv = f.createVariable("depth", "d", ("depth",))
    dv.standard_name = "depth"
    dv.units = "m"
    dv.positive = "down"
    dv[:] = depth
    for nm, data, sn in (("u", u, "eastward_sea_water_velocity"),
                         ("v", v, "northward_sea_water_velocity")):
        x = f.createVariable(nm, "f", ("time", "depth"))
        x.standard_name = sn
        x.units = "m s-1"
        x[:] = data
    f.close()
    with open(path, "r+b") as fh:
        head = fh.read(8)
        assert head[:4] == b"CDF\x01", head
        assert int.from_bytes(head[4:8], "big") == 1, head
        fh.seek(4)
        fh.write(BIG_NUMRECS.to_bytes(4, "big"))  # 7F FF FF FF


# ---------------------------------------------------------------------------------------------
# Driver
# ---------------------------------------------------------------------------------------------

GOOD = ["hycom_glby.nc", "cmems.nc", "mooring_cf.nc", "mooring_up.nc", "mooring_postive.nc",
        "cdf5.nc", "adcp_down.nc", "adcp_nodepth.nc"]
BAD = ["not_netcdf.nc", "truncated.nc", "truncated3.nc", "plain_hdf5.nc", "adcp_beam.nc",
       "adcp_allnan.nc", "no_velocity.nc", "two_eastward.nc", "bad_units.nc", "bad_calendar.nc",
       "wrong_dims.nc", "big_dims.nc"]
REAL = "adcp.ENU.b1.20200815.nc"


def make_all(out):
    os.makedirs(out, exist_ok=True)
    p = lambda name: os.path.join(out, name)  # noqa: E731
    make_hycom(p("hycom_glby.nc"))
    make_cmems(p("cmems.nc"))
    make_mooring_cf(p("mooring_cf.nc"))
    make_mooring_up(p("mooring_up.nc"))
    make_mooring_up(p("mooring_postive.nc"), misspelled=True)
    make_cdf5(p("cdf5.nc"))
    make_adcp_down(p("adcp_down.nc"))
    make_adcp_nodepth(p("adcp_nodepth.nc"))
    write_text(p("not_netcdf.nc"))
    trunc = {
        "truncated.nc": truncate_copy(p("hycom_glby.nc"), p("truncated.nc")),
        "truncated3.nc": truncate_copy(p("mooring_cf.nc"), p("truncated3.nc")),
    }
    make_plain_hdf5(p("plain_hdf5.nc"))
    make_adcp_down(p("adcp_beam.nc"), seed=6102022, coord_sys="beam")
    make_adcp_down(p("adcp_allnan.nc"), seed=6102023, all_nan=True)
    make_no_velocity(p("no_velocity.nc"))
    make_two_eastward(p("two_eastward.nc"))
    scipy_column(p("bad_units.nc"), version=1, u_units="knots")
    scipy_column(p("bad_calendar.nc"), version=2, calendar="noleap")
    make_wrong_dims(p("wrong_dims.nc"))
    make_big_dims(p("big_dims.nc"))
    return trunc


def expectations(out, trunc):
    p = lambda name: os.path.join(out, name)  # noqa: E731
    e = {
        "site": {"lat": SITE_LAT, "lon": SITE_LON, "earth_radius_km": EARTH_R_KM},
        "hycom_glby.nc": expect_hycom(p("hycom_glby.nc")),
        "cmems.nc": expect_cmems(p("cmems.nc")),
        "mooring_cf.nc": expect_mooring_cf(p("mooring_cf.nc")),
        "mooring_up.nc": expect_mooring_up(p("mooring_up.nc")),
        "mooring_postive.nc": expect_mooring_up(p("mooring_postive.nc")),
        "cdf5.nc": expect_cdf5(p("cdf5.nc")),
        "adcp_down.nc": expect_dolfyn(p("adcp_down.nc")),
        "adcp_nodepth.nc": expect_dolfyn(p("adcp_nodepth.nc")),
        "adcp_beam.nc": expect_dolfyn(p("adcp_beam.nc")),
        "adcp_allnan.nc": expect_dolfyn(p("adcp_allnan.nc")),
        "truncated": {k: {"source_bytes": a, "kept_bytes": b} for k, (a, b) in trunc.items()},
        "big_dims.nc": {"numrecs_offset": 4, "numrecs": BIG_NUMRECS,
                        "file_bytes": os.path.getsize(p("big_dims.nc"))},
    }
    if os.path.exists(p(REAL)):
        e[REAL] = expect_real(p(REAL))
    e["sizes_bytes"] = {n: os.path.getsize(p(n)) for n in GOOD + BAD}
    e["sha256"] = {n: hashlib.sha256(open(p(n), "rb").read()).hexdigest() for n in GOOD + BAD}
    return e


def expect_real(path):
    ds = xr.open_dataset(path)
    sp = np.hypot(ds.vel.sel(dir="E"), ds.vel.sel(dir="N"))  # (range, time)
    mean = sp.mean("time")
    out = {
        "n_time": int(ds.sizes["time"]), "n_range": int(ds.sizes["range"]),
        "first_time": str(ds.time.values[0]) + "Z", "last_time": str(ds.time.values[-1]) + "Z",
        "time_units": ds.time.encoding["units"],
        "range_first_last_m": [float(ds.range[0]), float(ds.range[-1])],
        "depth_min_max_m": [r6(ds.depth.min()), r6(ds.depth.max())],
        "depth_t0_m": r6(ds.depth[0]),
        "speed_t0_range_first": r6(sp[0, 0]),
        "mean_speed_range_1.2": r6(mean.isel(range=0)),
        "mean_speed_range_7.2": r6(mean.isel(range=12)),
        "max_valid_range_m": float(ds.range[(~np.isnan(sp)).any("time")].max()),
        "orientation": ds.attrs["orientation"], "coord_sys": ds.attrs["coord_sys"],
        "h_deploy": float(ds.attrs["h_deploy"]),
    }
    ds.close()
    return out


_OPEN_SNIPPET = """
import os, sys, warnings, xarray as xr
warnings.simplefilter("ignore")
try:
    with xr.open_dataset(sys.argv[1]) as ds:
        ds.load()
        print("opens: vars " + ",".join(sorted(ds.variables)))
except Exception as exc:
    msg = str(exc).replace(os.path.dirname(os.path.abspath(sys.argv[1])) + os.sep, "")
    print("fails: " + type(exc).__name__ + ": " + msg.splitlines()[0][:160])
    sys.exit(1)
"""


def _limit_memory():
    import resource
    # 2 GiB: big_dims.nc must not eat the machine
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


def verify_open(out):
    """Every good file opens in xarray (and loads); report what each bad one does. Each open runs
    in a child Python limited to 2 GiB of address space (big_dims.nc declares ~34 GB of data)."""
    import subprocess
    report = {}
    for n in GOOD + BAD:
        r = subprocess.run([sys.executable, "-c", _OPEN_SNIPPET, os.path.join(out, n)],
                           capture_output=True, text=True, preexec_fn=_limit_memory, timeout=300)
        report[n] = r.stdout.strip() or "fails: (no message) " + r.stderr.strip()[-160:]
    for n in GOOD:
        if not report[n].startswith("opens"):
            raise SystemExit(f"good file {n} does not open in xarray: {report[n]}")
    return report


def check_versions():
    want = {}
    here = os.path.dirname(os.path.abspath(__file__))
    req = os.path.join(here, "requirements.txt")
    if not os.path.exists(req):
        return
    for line in open(req):
        line = line.split("#")[0].strip()
        if "==" in line:
            k, v = line.split("==")
            want[k.strip().lower()] = v.strip()
    have = {"numpy": np.__version__, "scipy": scipy.__version__, "netcdf4": netCDF4.__version__,
            "xarray": xr.__version__, "h5py": h5py.__version__}
    for k, v in have.items():
        if k in want and want[k] != v:
            print(f"warning: {k} {v} differs from the pinned {want[k]}: bytes may differ",
                  file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    check_versions()
    if args.check:
        here = os.path.dirname(os.path.abspath(__file__))
        with tempfile.TemporaryDirectory() as tmp:
            make_all(tmp)
            bad = [n for n in GOOD + BAD
                   if not filecmp.cmp(os.path.join(tmp, n), os.path.join(here, n), shallow=False)]
        if bad:
            print("differ: " + " ".join(bad))
            sys.exit(1)
        print(f"all {len(GOOD + BAD)} fixtures rebuilt byte for byte")
        return
    trunc = make_all(args.out)
    real_src = os.path.join(args.out, REAL)
    e = expectations(args.out, trunc)
    e["xarray_open"] = verify_open(args.out)
    e["versions"] = {"python": sys.version.split()[0], "numpy": np.__version__,
                     "scipy": scipy.__version__, "netCDF4": netCDF4.__version__,
                     "netcdf_c": netCDF4.__netcdf4libversion__,
                     "hdf5": netCDF4.__hdf5libversion__, "xarray": xr.__version__,
                     "h5py": h5py.__version__}
    with open(os.path.join(args.out, "expected.json"), "w", newline="\n") as f:
        json.dump(e, f, indent=1, sort_keys=False)
        f.write("\n")
    total = sum(e["sizes_bytes"].values())
    if os.path.exists(real_src):
        total += os.path.getsize(real_src)
    print(json.dumps(e, indent=1))
    print(f"total bytes (with the real file if present): {total}")


if __name__ == "__main__":
    main()
