"""The co-design of every water column of a region, from xarray (docs/python.md, "sweep").

Each column goes through the per-site function of ``octcd sweep`` (the Rust
``sweep::co_design_with``), from the sweep's typed request made of the keywords: the column is
read by octcd's reader as :meth:`CurrentField.from_xarray` reads it, then co-designed, verified
and, when asked, certified. :func:`sweep` maps that function over the latitudes and longitudes with
``xarray.apply_ufunc(..., dask="parallelized")``: on a chunked Dataset it runs wherever Dask
runs it, a ``dask.distributed`` cluster among them (a ``LocalCluster``, or dask-jobqueue's
``SLURMCluster`` or ``PBSCluster``).
"""

from __future__ import annotations

import json
from typing import Any, Dict, Iterable, Optional, Sequence, Tuple

import numpy as np

from . import _octcd
from ._kwargs import parameters, request
from .errors import InputError


def _input(param: str, message: str) -> InputError:
    e = InputError(message)
    e.param = param
    return e


_LAT_NAMES = ("lat", "latitude", "nav_lat", "y")
_LON_NAMES = ("lon", "longitude", "nav_lon", "x")


def _axis(ds: Any, kind: str, given: Optional[str]) -> str:
    """The dimension of the latitudes (``kind="latitude"``) or longitudes, by the CF
    ``standard_name`` or ``units`` of its coordinate, else by its name."""
    if given is not None:
        if given not in ds.dims:
            dims = ", ".join(map(str, ds.dims))
            raise _input(f"{kind[:3]}_dim", f"{kind[:3]}_dim: `{given}` is not a dimension of the dataset ({dims})")
        return given
    units = {"latitude": ("degrees_north", "degree_north", "degrees_N"),
             "longitude": ("degrees_east", "degree_east", "degrees_E")}[kind]
    for name in ds.dims:
        if name in ds.coords:
            attrs = ds.coords[name].attrs
            if attrs.get("standard_name") == kind or attrs.get("units") in units:
                return name
    names = _LAT_NAMES if kind == "latitude" else _LON_NAMES
    for name in ds.dims:
        if str(name).lower() in names:
            return name
    raise _input(
        "ds", f"the dataset has no {kind} dimension (dimensions {', '.join(map(str, ds.dims))}): a "
        f"region is a (time, depth, lat, lon) field; name it with {kind[:3]}_dim="
    )


class _Site:
    """The per-site function: plain data only, so that Dask can send it to its workers."""

    def __init__(self, names, core_dims, coords, attrs, encodings, read, settings, lons):
        self.names = names
        self.lons = lons
        self.core_dims = core_dims
        self.coords = coords
        self.attrs = attrs
        self.encodings = encodings
        self.read = read
        self.settings = settings

    def column(self, arrays: Sequence[np.ndarray]):
        import xarray as xr

        data = {}
        for name, array in zip(self.names, arrays):
            variable = xr.Variable(self.core_dims, array, self.attrs[name])
            variable.encoding = dict(self.encodings[name])
            data[name] = variable
        coords = {}
        for dim, (values, attrs, encoding) in self.coords.items():
            variable = xr.Variable((dim,), values, attrs)
            variable.encoding = dict(encoding)
            coords[dim] = variable
        return xr.Dataset(data, coords=coords)

    def __call__(self, *args):
        *arrays, lat, lon, i, j = args
        values = np.full(len(_octcd.quantities()) + 1, np.nan)
        column = self.column(arrays)
        from ._fields import CurrentField

        name = f"column {float(lat):g},{float(lon):g}"
        field = CurrentField.from_xarray(column, name=name, **self.read)
        at = (int(i) * self.lons + int(j), int(i), int(j))
        status, _, quantities = _octcd.sweep_site(field._field, self.settings, at, (float(lat), float(lon)))
        values[0] = [w for w, _ in _octcd.statuses()].index(status)
        values[1:] = quantities
        return values


_READING = ("qc", "step_minutes", "max_gap", "calendar", "allow_moving", "depth_from_pressure", "water_density")


def _split(settings: Dict[str, Any]) -> Tuple[Dict[str, Any], Dict[str, Any]]:
    """:func:`sweep`'s keywords as the reading ones (for the column's reader) and the sweep's
    request (which holds the reading ones too, as the command line's sweep does)."""
    read = {k: settings[k] for k in _READING if settings.get(k) is not None}
    return read, request(**settings)


def sweep_site(
    column: Any,
    lat: float,
    lon: float,
    *,
    method: str = "lbfgs",
    vars: Optional[Iterable[str]] = None,
    certify: bool = False,
    certify_tolerance: Optional[float] = None,
    certify_max_boxes: Optional[int] = None,
    design: Any = None,
    bounds: Optional[Dict[str, Tuple[float, float]]] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Any = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
    qc: Optional[str] = None,
    step_minutes: Optional[float] = None,
    max_gap: Optional[int] = None,
    calendar: Optional[str] = None,
    allow_moving: Optional[bool] = None,
    depth_from_pressure: Optional[bool] = None,
    water_density: Optional[float] = None,
    threads: Optional[int] = None,
) -> Tuple[str, str, Dict[str, float]]:
    """Co-designs one water column (an xarray Dataset or DataArray over time and depth) as
    ``octcd sweep`` does each of a region's: ``(status, reason, quantities)``, the status one
    of ``computed``, ``land``, ``too_shallow``, ``too_many_gaps``, ``no_net_power``, the
    quantities by name (NaN where a skipped site has none). The keywords are :func:`sweep`'s;
    ``threads`` the site's worker threads (default every core)."""
    read, settings = _split(parameters(locals(), "column", "lat", "lon"))
    from ._fields import CurrentField

    _octcd.sweep_check(settings)
    field = CurrentField.from_xarray(column, name=f"column {lat:g},{lon:g}", **read)
    status, reason, values = _octcd.sweep_site(field._field, settings, (0, 0, 0), (float(lat), float(lon)))
    names = [q[0] for q in _octcd.quantities()]
    return status, reason, dict(zip(names, values))


def sweep(
    ds: Any,
    *,
    method: str = "lbfgs",
    vars: Optional[Iterable[str]] = None,
    certify: bool = False,
    certify_tolerance: Optional[float] = None,
    certify_max_boxes: Optional[int] = None,
    design: Any = None,
    bounds: Optional[Dict[str, Tuple[float, float]]] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Any = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
    qc: Optional[str] = None,
    step_minutes: Optional[float] = None,
    max_gap: Optional[int] = None,
    calendar: Optional[str] = None,
    allow_moving: Optional[bool] = None,
    depth_from_pressure: Optional[bool] = None,
    water_density: Optional[float] = None,
    lat_dim: Optional[str] = None,
    lon_dim: Optional[str] = None,
) -> Any:
    """Co-designs every water column of ``ds``, an xarray Dataset of (time, depth, lat, lon)
    (HYCOM, CMEMS, ``octcd synth --region``), as ``octcd sweep`` does: the returned Dataset on
    the (lat, lon) grid holds ``status`` (the codes of :data:`octcd.SWEEP_STATUSES`) and one
    variable per quantity of :data:`octcd.SWEEP_QUANTITIES`, with its units, NaN where a
    column was skipped.

    Columns run through ``xarray.apply_ufunc(..., dask="parallelized")``: chunk ``ds`` over
    lat and lon (``ds.chunk({"lat": 4, "lon": 4})``) and the sweep runs on Dask's scheduler,
    a ``dask.distributed`` cluster if a ``Client`` is active (call ``.compute()`` or
    ``.load()`` on the result); unchunked, it runs here, one column after another. The
    keywords are the parameters of ``octcd sweep`` (docs/cli.md), checked before any column
    is read; every site uses one thread (Dask's workers are the parallelism).
    """
    # Every site uses one thread: Dask's workers are the parallelism.
    given = dict(parameters(locals(), "ds", "lat_dim", "lon_dim"), threads=1)
    from ._xarray import kept_encoding as kept
    from ._frames import require

    xr = require("xarray", "sweep")
    quantities = [tuple(q) for q in _octcd.quantities()]
    statuses = [tuple(s) for s in _octcd.statuses()]

    if isinstance(ds, xr.DataArray):
        ds = ds.to_dataset(name=ds.name if ds.name is not None else "speed")
    if not isinstance(ds, xr.Dataset):
        raise _input("ds", f"sweep: an xarray Dataset, not {type(ds).__name__}")
    lat, lon = _axis(ds, "latitude", lat_dim), _axis(ds, "longitude", lon_dim)
    names = [n for n, v in ds.data_vars.items() if lat in v.dims and lon in v.dims and v.ndim == 4]
    if not names:
        raise _input(
            "ds", f"sweep: no variable of the dataset is on (time, depth, {lat}, {lon}): a region is a "
            "4-D field; a single water column goes to CurrentField.from_xarray"
        )
    core = tuple(d for d in ds[names[0]].dims if d not in (lat, lon))
    if len(core) != 2:
        raise _input("ds", f"sweep: `{names[0]}` has dimensions {ds[names[0]].dims}; expected time, depth, {lat}, {lon}")
    names = [n for n in names if set(ds[n].dims) == set(core) | {lat, lon}]

    coords = {d: (ds[d].values, dict(ds[d].attrs), kept(ds[d].encoding)) for d in core}
    read, settings = _split(given)
    # A first check of the request, here rather than once per site on the workers.
    _octcd.sweep_check(settings)
    site = _Site(
        names=names,
        core_dims=core,
        coords=coords,
        attrs={n: dict(ds[n].attrs) for n in names},
        encodings={n: kept(ds[n].encoding) for n in names},
        read=read,
        settings=settings,
        lons=ds.sizes[lon],
    )
    chunked = ds[names[0]].chunks is not None
    out = xr.apply_ufunc(
        site,
        *[ds[n] for n in names],
        ds[lat],
        ds[lon],
        xr.DataArray(np.arange(ds.sizes[lat]), dims=lat),
        xr.DataArray(np.arange(ds.sizes[lon]), dims=lon),
        input_core_dims=[list(core)] * len(names) + [[], [], [], []],
        output_core_dims=[["quantity"]],
        vectorize=True,
        dask="parallelized" if chunked else "forbidden",
        output_dtypes=[float],
        dask_gufunc_kwargs={"output_sizes": {"quantity": len(quantities) + 1}},
    )
    result = xr.Dataset(coords={lat: ds[lat], lon: ds[lon]})
    codes = out.isel(quantity=0)
    status = codes.fillna(-1).astype("int8") if chunked else codes.astype("int8")
    result["status"] = status.transpose(lat, lon).assign_attrs(
        long_name="what became of the water column",
        flag_values=np.arange(len(statuses), dtype="int8"),
        flag_meanings=" ".join(w for w, _ in statuses),
    )
    for i, (name, long_name, units) in enumerate(quantities):
        result[name] = out.isel(quantity=i + 1).transpose(lat, lon).assign_attrs(
            long_name=long_name, units=units
        )
    result.attrs = {
        "Conventions": "CF-1.8",
        "title": "octcd sweep",
        "octcd_version": _octcd.__version__,
        "octcd_request": json.dumps(settings, sort_keys=True),
    }
    return result.drop_vars("quantity", errors="ignore")
