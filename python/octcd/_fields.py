"""Current fields: records of profiles v(z, t) from numpy arrays, files and xarray objects
(docs/python.md, "Current fields")."""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Tuple, Union

import numpy as np

from . import _octcd
from ._frames import require
from ._kwargs import request
from .errors import InputError

_EPOCH = np.datetime64("1970-01-01T00:00:00", "ns")
_HOUR = np.timedelta64(3600 * 10**9, "ns")


def _hours(times: Any) -> Tuple[np.ndarray, bool]:
    """Times as hours, and whether they count from 1970 UTC (numpy datetime64) or from an
    unstated origin (numbers of hours)."""
    times = np.asarray(times)
    if np.issubdtype(times.dtype, np.datetime64):
        hours = (times.astype("datetime64[ns]") - _EPOCH) / _HOUR
        return np.ascontiguousarray(hours, dtype=float), True
    if not np.issubdtype(times.dtype, np.number):
        raise _input("times", f"times: numpy datetime64 or numbers of hours, not {times.dtype}")
    return np.ascontiguousarray(times, dtype=float), False


class CurrentField:
    """A record of current profiles v(z, t): speeds at fixed depth bins at increasing times,
    NaN where missing, as a reader of octcd found them. Each call puts it on the planning step
    and checks it against its scenario's band, as the command line does with a file.

    Make one from arrays, ``CurrentField(times, depths_m, speed_m_s)`` or
    ``CurrentField(times, depths_m, u=u, v=v)``, with :meth:`from_xarray`, or with
    :func:`read_currents`.

    Args:
        times: numpy ``datetime64`` (UTC) or numbers of hours, shape (times,).
        depths_m: depth of each bin, m, positive down, strictly increasing, shape (depths,).
        speed_m_s: current speed, m/s, shape (times, depths); NaN where missing.
        u, v: eastward and northward velocity, m/s, instead of ``speed_m_s``.
        name: how messages and reports name the record.
        step_minutes: the planning step (``--step-minutes``); default the record's median step.
        max_gap: the longest gap filled, in planning steps (``--max-gap``, default 2).
    """

    # _planners: what plan() and soft() keep for this field (_planner_for).
    __slots__ = ("_field", "_planners")

    def __init__(
        self,
        times: Any,
        depths_m: Any,
        speed_m_s: Any = None,
        *,
        u: Any = None,
        v: Any = None,
        name: str = "arrays",
        step_minutes: Optional[float] = None,
        max_gap: Optional[int] = None,
    ):
        if speed_m_s is None:
            if u is None or v is None:
                raise _input("speed_m_s", f"{name}: give speed_m_s, or both u and v")
            speed_m_s = np.hypot(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
        elif u is not None or v is not None:
            raise _input("speed_m_s", f"{name}: give speed_m_s or u and v, not both")
        hours, utc = _hours(times)
        depths = np.ascontiguousarray(depths_m, dtype=float)
        speeds = np.asarray(speed_m_s, dtype=float)
        if speeds.ndim != 2:
            raise _input("speed_m_s", f"{name}: speeds of {speeds.ndim} dimensions; they must be (times, depths)")
        if hours.ndim != 1 or depths.ndim != 1:
            raise _input("times" if hours.ndim != 1 else "depths_m", f"{name}: times and depths must be 1-D")
        read = request(step_minutes=step_minutes, max_gap=max_gap)
        self._field = _octcd.Field.from_arrays(name, hours, utc, depths, speeds, read)
        self._planners: Dict[tuple, Any] = {}

    @classmethod
    def _wrap(cls, field: "_octcd.Field") -> "CurrentField":
        self = cls.__new__(cls)
        self._field = field
        self._planners = {}
        return self

    @classmethod
    def from_xarray(
        cls,
        obj: Any,
        *,
        site: Optional[Tuple[float, float]] = None,
        max_site_distance_km: Optional[float] = None,
        qc: Optional[str] = None,
        step_minutes: Optional[float] = None,
        max_gap: Optional[int] = None,
        calendar: Optional[str] = None,
        allow_moving: Optional[bool] = None,
        depth_from_pressure: Optional[bool] = None,
        water_density: Optional[float] = None,
        name: Optional[str] = None,
    ) -> "CurrentField":
        """A field from an xarray ``DataArray`` or ``Dataset`` (HYCOM, CMEMS, a mooring's, an
        ADCP's from dolfyn or MHKiT), read by octcd's NetCDF reader from the arrays themselves,
        without a file: each variable is handed over encoded as it would be on disk (packing,
        fill values, time units, the on-disk type), so that the field is the one the file
        gives, bit for bit. The reader finds the speed (or the u and v) by standard name, the
        depth axis by its units and ``positive``, the times by their CF units, the quality flags
        by their ``flag_values``, and reads only the water column it needs: of a lazy,
        dask-backed Dataset only that column's chunks are computed. ``site=(lat, lon)`` picks a
        water column of a gridded object, as ``--site``, within ``max_site_distance_km`` (as
        :func:`read_currents`). ``calendar``, ``allow_moving``,
        ``depth_from_pressure`` and ``water_density`` are :func:`read_currents`'s."""
        from . import _xarray

        label = name or _xarray.name_of(obj)
        read = request(site=site, max_site_distance_km=max_site_distance_km, qc=qc, step_minutes=step_minutes, max_gap=max_gap,
                       calendar=calendar, allow_moving=allow_moving,
                       depth_from_pressure=depth_from_pressure, water_density=water_density)
        return cls._wrap(_xarray.field(obj, label, read))

    @property
    def name(self) -> str:
        """The record's name, as reports and messages give it."""
        return self._field.name

    @property
    def provenance(self) -> Dict[str, Any]:
        """What the reader found: format, variables used, conventions applied, site."""
        return self._field.provenance()

    def profiles(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The profiles as read: (times as datetime64, or hours; depths, m; speeds, m/s, of
        shape (times, depths), NaN where missing)."""
        hours, utc, depths, speeds = self._field.profiles()
        return _times(hours, utc), depths, speeds

    @property
    def times(self) -> np.ndarray:
        """The profiles' times: datetime64 (UTC), or hours when the record had no dates."""
        return self.profiles()[0]

    @property
    def depths_m(self) -> np.ndarray:
        """The bins' depths, m, positive down."""
        return self.profiles()[1]

    @property
    def speed_m_s(self) -> np.ndarray:
        """Speeds, m/s, shape (times, depths), NaN where missing."""
        return self.profiles()[2]

    def planning(
        self, *, scenario: Union[str, "os.PathLike[str]", None] = None
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """The field as the planners see it with the band of ``scenario`` (default the
        paper's): (times, depths in m, speeds in m/s of shape (steps, depths), what the
        resampling did)."""
        path = None if scenario is None else os.fspath(scenario)
        hours, start_h, depths, speeds, resampling = self._field.planning(path)
        utc = self._field.profiles()[1]
        return _times(hours + start_h, utc), depths, speeds, resampling

    def to_xarray(self) -> Any:
        """The profiles as an xarray ``DataArray`` ``speed(time, depth)`` with CF attributes
        (``ImportError`` without xarray)."""
        xr = require("xarray", "CurrentField.to_xarray()")

        times, depths, speeds = self.profiles()
        time_attrs = {} if np.issubdtype(times.dtype, np.datetime64) else {"units": "hours"}
        return xr.DataArray(
            speeds,
            dims=("time", "depth"),
            coords={
                "time": ("time", times, time_attrs),
                "depth": ("depth", depths, {"units": "m", "positive": "down", "standard_name": "depth"}),
            },
            name="speed",
            attrs={"units": "m s-1", "standard_name": "sea_water_speed", "source": self.name},
        )

    def to_pandas(self) -> Any:
        """The profiles as a pandas DataFrame: one column of speeds (m/s) per depth (m),
        indexed by ``time`` (``ImportError`` without pandas)."""
        pd = require("pandas", "CurrentField.to_pandas()")
        times, depths, speeds = self.profiles()
        frame = pd.DataFrame(speeds, index=pd.Index(times, name="time"),
                             columns=pd.Index(depths, name="depth_m"))
        frame.attrs["units"] = "m s-1"
        return frame

    def __repr__(self) -> str:
        _, depths, speeds = self.profiles()
        return f"CurrentField({self.name!r}, {speeds.shape[0]} times × {depths.shape[0]} depths)"


def _times(hours: np.ndarray, utc: bool) -> np.ndarray:
    if not utc:
        return hours
    ns = np.rint(hours * 3600e9).astype("int64")
    return _EPOCH + ns.astype("timedelta64[ns]")


def read_currents(
    path: Union[str, os.PathLike],
    site: Optional[Tuple[float, float]] = None,
    *,
    max_site_distance_km: Optional[float] = None,
    qc: Optional[str] = None,
    columns: Optional[Dict[str, str]] = None,
    depth_positive: Optional[str] = None,
    time_units: Optional[str] = None,
    step_minutes: Optional[float] = None,
    max_gap: Optional[int] = None,
    calendar: Optional[str] = None,
    allow_moving: Optional[bool] = None,
    depth_from_pressure: Optional[bool] = None,
    water_density: Optional[float] = None,
) -> CurrentField:
    """Reads a current record as ``octcd currents --currents PATH`` does: NetCDF (CF: HYCOM,
    CMEMS, moorings, ADCPs) or long CSV, told apart by the first bytes.

    Args:
        path: the file (a FIFO works; ``"-"``, the command line's stdin, is refused).
        site: (lat, lon) in degrees: the water column of a gridded NetCDF file (``--site``).
        max_site_distance_km: the farthest the grid point may be from ``site``, km
            (``--max-site-distance-km``; by default 3 grid spacings, at least 10 km, and a site
            outside the grid refused).
        qc: which quality flags keep a value (``--qc``, NetCDF).
        columns: the CSV's column names, e.g. ``{"time": "t", "depth": "z", "u": "U", "v": "V"}``.
        depth_positive: ``"down"`` or ``"up"``: how a CSV's depths count.
        time_units: what a CSV's numeric times count, in CF's words, e.g.
            ``"seconds since 1970-01-01"`` (``--time-units``); plain numbers are hours without it.
        step_minutes, max_gap: as for :class:`CurrentField`.
        calendar: ``"standard"`` or ``"proleptic_gregorian"``: the calendar of a NetCDF time
            axis whose own is missing or ``"none"`` (``--calendar``; GOCD current meters).
        allow_moving: read a moving platform's record (a CF trajectory, a ship's transit) at
            its mean position instead of refusing it (``--allow-moving``).
        depth_from_pressure: a dolfyn ADCP file's depth from its ``pressure``, p / (rho g)
            (``--depth-from-pressure``).
        water_density: rho for ``depth_from_pressure``, kg/m³ (default 1025).

    What the reader assumed on such a keyword is in ``provenance["notes"]``; the seabed the
    file gives, if any, in ``provenance["seabed"]``.
    """
    if os.fspath(path) == "-":
        # The command line's `--currents -` is its stdin; here it would be the Python
        # process's, read by the library behind the interpreter's back.
        raise _input("path", "path: `-` is the command line's stdin, not a file; read the data "
                     "into arrays and use CurrentField, or name a file (a FIFO works)")
    read = request(currents=os.fspath(path), site=site,
                   max_site_distance_km=max_site_distance_km, qc=qc, columns=columns,
                   depth_positive=depth_positive, time_units=time_units,
                   step_minutes=step_minutes, max_gap=max_gap,
                   calendar=calendar, allow_moving=allow_moving,
                   depth_from_pressure=depth_from_pressure, water_density=water_density)
    return CurrentField._wrap(_octcd.Field.read(read))


def extension_field(field: Optional[CurrentField]) -> "_octcd.Field":
    """The extension's record of ``field`` (default the embedded record)."""
    if field is None:
        return default_field()._field
    if not isinstance(field, CurrentField):
        raise _input("field", f"field: a CurrentField, not {type(field).__name__} (see read_currents, CurrentField.from_xarray)")
    return field._field


_DEFAULT: Optional[CurrentField] = None


def default_field() -> CurrentField:
    """The embedded 30 days of synthetic Florida Current (``octcd`` without ``--currents``)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = CurrentField._wrap(_octcd.Field.default())
    return _DEFAULT


def _input(param: str, message: str) -> InputError:
    e = InputError(message)
    e.param = param
    return e
