"""octcd from Python: control co-design of buoyancy-controlled ocean current turbines.

A thin layer over the Rust library (the extension module ``octcd._octcd``): every function
passes its keyword arguments to the same code the ``octcd`` command line runs, as that command's
flags, so that the defaults, the checks and the error messages are the command line's. The
API is documented in the repository's ``docs/python.md``; the model, with its units, in
``docs/model.md``.

Errors: bad input raises :class:`ValueError` with the one line the command line prints, a file
that cannot be read :class:`OSError`, a computation that stopped without an answer
:class:`RuntimeError`. Long calls release the GIL and stop on Ctrl-C (``KeyboardInterrupt``).
"""

from __future__ import annotations

import dataclasses
import json
import os
import threading
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _octcd, _xarray

__version__ = _octcd.__version__

__all__ = [
    "CurrentField",
    "Design",
    "ExactPoint",
    "MassBreakdown",
    "PlanResult",
    "Planner",
    "MethodRun",
    "OptimizeResult",
    "PolishResult",
    "Certificate",
    "SensitivityResult",
    "read_currents",
    "plan",
    "soft",
    "polish",
    "optimize",
    "certify",
    "sensitivity",
    "mass",
    "sweep",
    "sweep_site",
    "SWEEP_QUANTITIES",
    "SWEEP_STATUSES",
]

# The design variables, in the order of every design vector: (name, field, unit, base value).
_VARS: List[Tuple[str, str, str, float]] = [tuple(v) for v in _octcd.design_vars()]
_NAMES = [v[0] for v in _VARS]
_FIELDS = [v[1] for v in _VARS]
#: The paper's three free variables (``--vars d,pg,nu``).
PAPER_VARS: Tuple[str, ...] = ("d", "pg", "nu")

#: A sweep's per-site quantities, as (name, long_name, units), in the order of ``sweep.nc``.
SWEEP_QUANTITIES: List[Tuple[str, str, str]] = [tuple(q) for q in _octcd.quantities()]
#: A site's statuses, as (word, label), in the order of the ``status`` codes.
SWEEP_STATUSES: List[Tuple[str, str]] = [tuple(s) for s in _octcd.statuses()]


def _number(x: Any) -> str:
    """A number as a flag's value: the shortest text that reads back as the same float."""
    return repr(float(x))


def _flags(**kwargs: Any) -> List[str]:
    """Keyword arguments as the command line's flags: ``name_with_underscores=value`` becomes
    ``--name-with-underscores value``; ``True`` a bare flag; ``None`` and ``False`` nothing;
    sequences are joined by commas."""
    argv: List[str] = []
    for key, value in kwargs.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            argv.append(flag)
        elif isinstance(value, Design):
            argv += [flag, value._flag()]
        elif isinstance(value, (list, tuple)):
            argv += [flag, ",".join(_text(v) for v in value)]
        else:
            argv += [flag, _text(value)]
    return argv


def _text(value: Any) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(value).lower()
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return _number(value)
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    return str(value)


def _vars(vars: Optional[Iterable[str]]) -> Tuple[str, ...]:
    names = PAPER_VARS if vars is None else tuple(vars)
    if isinstance(vars, str):
        names = tuple(v.strip() for v in vars.split(","))
    for name in names:
        if name not in _NAMES:
            raise ValueError(
                f"--vars: `{name}` is not a design variable; they are {', '.join(_NAMES)}"
            )
    return names


# --- designs -------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Design:
    """A turbine design (docs/model.md §2). Every variable defaults to the paper's baseline.

    Attributes:
        rotor_diameter_m: rotor diameter d, m.
        generator_rating_kw: generator rated power Pg, kW.
        tank_volume_m3: volume nu of each of the two buoyancy tanks, m³.
        cable_length_m: length L of the mooring cable, m (docs/model.md §11).
    """

    rotor_diameter_m: float = _VARS[0][3]
    generator_rating_kw: float = _VARS[1][3]
    tank_volume_m3: float = _VARS[2][3]
    cable_length_m: float = _VARS[3][3]

    @classmethod
    def base(cls) -> "Design":
        """The paper's baseline design (700 kW, 20 m rotor)."""
        return cls()

    @classmethod
    def from_array(
        cls, x: Sequence[float], vars: Optional[Iterable[str]] = None, base: Optional["Design"] = None
    ) -> "Design":
        """The design whose variables ``vars`` (default d, pg, nu) are ``x``, in their units,
        the others those of ``base`` (default the baseline)."""
        names = _vars(vars)
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.shape[0] != len(names):
            raise ValueError(f"{x.shape[0]} values for the {len(names)} variables {','.join(names)}")
        values = (base or cls()).to_array(_NAMES)
        for name, value in zip(names, x):
            values[_NAMES.index(name)] = value
        return cls(*values)

    @classmethod
    def _from_json(cls, d: Dict[str, float]) -> "Design":
        return cls(*(d[f] for f in _FIELDS))

    def to_array(self, vars: Optional[Iterable[str]] = None) -> np.ndarray:
        """The values of ``vars`` (default every variable, in order), in their units."""
        names = _NAMES if vars is None else _vars(vars)
        values = dataclasses.astuple(self)
        return np.array([values[_NAMES.index(n)] for n in names], dtype=float)

    @property
    def d(self) -> float:
        """Rotor diameter d, m."""
        return self.rotor_diameter_m

    @property
    def pg(self) -> float:
        """Generator rating Pg, kW."""
        return self.generator_rating_kw

    @property
    def nu(self) -> float:
        """Tank volume nu, m³."""
        return self.tank_volume_m3

    @property
    def cable(self) -> float:
        """Cable length L, m."""
        return self.cable_length_m

    def _flag(self) -> str:
        return ",".join(_number(v) for v in dataclasses.astuple(self))


def _design(design: Union[Design, Sequence[float], None], vars: Optional[Iterable[str]] = None) -> Optional[Design]:
    if design is None or isinstance(design, Design):
        return design
    return Design.from_array(design, vars)


@dataclasses.dataclass(frozen=True)
class MassBreakdown:
    """A design's masses, kg (docs/model.md §3)."""

    rotor_kg: float
    generator_kg: float
    tanks_kg: float
    cable_kg: float
    total_kg: float

    @classmethod
    def _from_json(cls, d: Dict[str, float]) -> "MassBreakdown":
        return cls(**{f.name: d[f.name[:-3]] for f in dataclasses.fields(cls)})


def mass(design: Union[Design, Sequence[float], None] = None, *, scenario: Optional[str] = None) -> MassBreakdown:
    """The masses of ``design`` (default the scenario's), as ``octcd mass``."""
    _, masses = _octcd.mass(_flags(design=_design(design), scenario=scenario))
    return MassBreakdown._from_json(json.loads(masses))


@dataclasses.dataclass(frozen=True)
class ExactPoint:
    """A design evaluated by the exact planner: its mean net power P (kW), total mass m_t
    (kg), P/m_t (kW/kg and W/kg), annual energy (MWh) and capacity factor."""

    design: Design
    power_kw: float
    total_mass_kg: float
    power_to_weight_kw_per_kg: float
    power_to_weight_w_per_kg: float
    annual_energy_mwh: float
    capacity_factor: float

    @classmethod
    def _from_json(cls, d: Dict[str, Any]) -> "ExactPoint":
        return cls(
            design=Design._from_json(d["design"]),
            power_kw=d["power_kw"],
            total_mass_kg=d["total_mass_kg"],
            power_to_weight_kw_per_kg=d["power_to_weight_kw_per_kg"],
            power_to_weight_w_per_kg=d["power_to_weight_w_per_kg"],
            annual_energy_mwh=d["annual_energy_mwh"],
            capacity_factor=d["capacity_factor"],
        )


def _frame(columns: Dict[str, np.ndarray]):
    """``columns`` as a pandas DataFrame (pandas is optional)."""
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - the test extras install pandas
        raise ImportError("to_pandas() needs pandas: pip install pandas") from e
    return pandas.DataFrame(columns)


# --- current fields ------------------------------------------------------------------------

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
        raise ValueError(f"times: numpy datetime64 or numbers of hours, not {times.dtype}")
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
                raise ValueError(f"{name}: give speed_m_s, or both u and v")
            speed_m_s = np.hypot(np.asarray(u, dtype=float), np.asarray(v, dtype=float))
        elif u is not None or v is not None:
            raise ValueError(f"{name}: give speed_m_s or u and v, not both")
        hours, utc = _hours(times)
        depths = np.ascontiguousarray(depths_m, dtype=float)
        speeds = np.asarray(speed_m_s, dtype=float)
        if speeds.ndim != 2:
            raise ValueError(f"{name}: speeds of {speeds.ndim} dimensions; they must be (times, depths)")
        if hours.ndim != 1 or depths.ndim != 1:
            raise ValueError(f"{name}: times and depths must be 1-D")
        argv = _flags(step_minutes=step_minutes, max_gap=max_gap)
        self._field = _octcd.Field.from_arrays(name, hours, utc, depths, speeds, argv)
        self._planners: Dict[tuple, Planner] = {}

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
        qc: Optional[str] = None,
        step_minutes: Optional[float] = None,
        max_gap: Optional[int] = None,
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
        water column of a gridded object, as ``--site``."""
        label = name or _xarray.name_of(obj)
        argv = _flags(site=site, qc=qc, step_minutes=step_minutes, max_gap=max_gap)
        return cls._wrap(_xarray.field(obj, label, argv))

    @property
    def name(self) -> str:
        """The record's name, as reports and messages give it."""
        return self._field.name

    @property
    def provenance(self) -> Dict[str, Any]:
        """What the reader found: format, variables used, conventions applied, site."""
        return json.loads(self._field.provenance_json())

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

    def planning(self, *, scenario: Optional[str] = None) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        """The field as the planners see it with the band of ``scenario`` (default the
        paper's): (times, depths in m, speeds in m/s of shape (steps, depths), what the
        resampling did)."""
        hours, start_h, depths, speeds, resampling = self._field.planning(_flags(scenario=scenario))
        utc = self._field.profiles()[1]
        return _times(hours + start_h, utc), depths, speeds, json.loads(resampling)

    def to_xarray(self):
        """The profiles as an xarray ``DataArray`` ``speed(time, depth)`` with CF attributes."""
        import xarray as xr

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
    qc: Optional[str] = None,
    columns: Optional[Dict[str, str]] = None,
    depth_positive: Optional[str] = None,
    step_minutes: Optional[float] = None,
    max_gap: Optional[int] = None,
) -> CurrentField:
    """Reads a current record as ``octcd currents --currents PATH`` does: NetCDF (CF: HYCOM,
    CMEMS, moorings, ADCPs) or long CSV, told apart by the first bytes.

    Args:
        path: the file.
        site: (lat, lon) in degrees: the water column of a gridded NetCDF file (``--site``).
        qc: which quality flags keep a value (``--qc``, NetCDF).
        columns: the CSV's column names, e.g. ``{"time": "t", "depth": "z", "u": "U", "v": "V"}``.
        depth_positive: ``"down"`` or ``"up"``: how a CSV's depths count.
        step_minutes, max_gap: as for :class:`CurrentField`.
    """
    cols = None if columns is None else ",".join(f"{k}={v}" for k, v in columns.items())
    argv = _flags(site=site, qc=qc, columns=cols, depth_positive=depth_positive,
                  step_minutes=step_minutes, max_gap=max_gap)
    return CurrentField._wrap(_octcd.Field.read(os.fspath(path), argv))


def _field(field: Optional[CurrentField]) -> "_octcd.Field":
    if field is None:
        return _default_field()
    if not isinstance(field, CurrentField):
        raise ValueError(f"field: a CurrentField, not {type(field).__name__} (see read_currents, CurrentField.from_xarray)")
    return field._field


_DEFAULT: Optional[CurrentField] = None


def default_field() -> CurrentField:
    """The embedded 30 days of synthetic Florida Current (``octcd`` without ``--currents``)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = CurrentField._wrap(_octcd.Field.default())
    return _DEFAULT


def _default_field() -> "_octcd.Field":
    return default_field()._field


# --- planning ------------------------------------------------------------------------------

_PATH_COLUMNS = (
    "time_h", "depth_m", "speed_m_s", "fill_fraction", "in_envelope",
    "p_oct_kw", "p_hd_kw", "p_cd_kw", "p_net_kw",
)


class PlanResult:
    """A planned path and its exact value (``octcd plan``).

    The summary's numbers are attributes (``mean_net_power_kw``, ``power_to_weight_kw_per_kg``,
    ``mean_generated_kw``, ``mean_hold_pump_kw``, ``mean_change_pump_kw``,
    ``out_of_envelope_steps``, ``slew_overrides``, ``power_to_weight_w_per_kg``,
    ``annual_energy_mwh``, ``capacity_factor``, ...; with ``planner="soft"`` also ``soft_kw``
    and its ``gradient``), as are the path's columns, numpy arrays of one value per step:
    ``time_h`` (hours from the start), ``depth_m``, ``speed_m_s``, ``fill_fraction``,
    ``in_envelope`` (bool), ``p_oct_kw`` (generated), ``p_hd_kw`` (pumping to hold),
    ``p_cd_kw`` (pumping to change depth), ``p_net_kw``.
    """

    __slots__ = ("_numbers", "_summary", "report", "work_s", "_columns")

    def __init__(self, numbers: "_octcd.PlanNumbers", report: Optional[Dict[str, Any]], columns: np.ndarray,
                 work_s: float):
        self._numbers = numbers
        self._summary: Optional[Dict[str, Any]] = None
        #: ``plan --json`` whole, when asked for with ``report=True``.
        self.report = report
        #: Seconds of the library's work for this result: cells, planner, exact evaluation and
        #: the path's rows.
        self.work_s = work_s
        # One row per column of _PATH_COLUMNS.
        self._columns = columns

    @property
    def summary(self) -> Dict[str, Any]:
        """The numbers of ``plan --json`` but the path (read on first use)."""
        if self._summary is None:
            self._summary = json.loads(self._numbers.json())
        return self._summary

    def __getattr__(self, name: str) -> Any:
        if name in _PATH_COLUMNS:
            column = self._columns[_PATH_COLUMNS.index(name)]
            return column.astype(bool) if name == "in_envelope" else column
        try:
            return self.summary[name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def design(self) -> Design:
        """The design planned."""
        return Design._from_json(self.summary["design"])

    @property
    def mass(self) -> MassBreakdown:
        """Its masses."""
        return MassBreakdown._from_json(self.summary["mass_kg"])

    def columns(self) -> Dict[str, np.ndarray]:
        """The path's columns by name."""
        return {name: getattr(self, name) for name in _PATH_COLUMNS}

    def to_xarray(self):
        """The path as an xarray ``Dataset`` over ``time_h``, with units, and the summary as
        attributes."""
        import xarray as xr

        units = {"depth_m": "m", "speed_m_s": "m s-1", "fill_fraction": "1", "p_oct_kw": "kW",
                 "p_hd_kw": "kW", "p_cd_kw": "kW", "p_net_kw": "kW"}
        data = {name: ("time_h", getattr(self, name), {"units": units[name]} if name in units else {})
                for name in _PATH_COLUMNS[1:]}
        attrs = {k: v for k, v in self.summary.items() if isinstance(v, (int, float, str))}
        return xr.Dataset(data, coords={"time_h": ("time_h", self.time_h, {"units": "hours"})}, attrs=attrs)

    def to_pandas(self):
        """The path as a pandas DataFrame."""
        return _frame(self.columns())

    def __repr__(self) -> str:
        return (f"PlanResult({self.summary['planner']}, P = {self.summary['mean_net_power_kw']:.2f} kW, "
                f"P/m_t = {1000 * self.summary['power_to_weight_kw_per_kg']:.4f} W/kg)")


_PAPER_INDEX = tuple(_NAMES.index(n) for n in PAPER_VARS)
# The indices of the variable lists met so far (only valid ones are kept: a few).
_INDICES: Dict[Any, Tuple[int, ...]] = {}


def _index(vars: Optional[Iterable[str]]) -> Tuple[int, ...]:
    """The indices of ``vars`` (default d, pg, nu) in the order of every design vector."""
    if vars is None:
        return _PAPER_INDEX
    key = vars if isinstance(vars, (str, tuple)) else tuple(vars)
    index = _INDICES.get(key)
    if index is None:
        index = _INDICES[key] = tuple(_NAMES.index(n) for n in _vars(key))
    return index


class Planner:
    """A current field and the settings of ``octcd plan``, read once, to plan many designs on.

    Making one reads the scenario, checks every setting and puts the field on the planning
    grid; :meth:`plan` and :meth:`soft` then only plan the design they are given: the way to
    call the inner loop from an optimizer. (:func:`plan` and :func:`soft` keep the planners
    they made, so that calling them again with the same field and settings costs no more.)

    Args:
        field: the :class:`CurrentField` (default the embedded record).
        design: the default design, and the base of partial designs (default the scenario's,
            or the baseline).
        planner: ``"dp"``, ``"mpc"`` (the default), ``"relaxed"`` or ``"soft"``: what
            :meth:`plan` runs (:meth:`soft` always runs the soft DP).
        horizon: the MPC window, steps (default 2).
        depths: planning depths from z_min to z_max (default 17).
        scenario: a TOML scenario file, read here: a later change to it is not seen.
        generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw: the
            smoothing of the relaxation and the soft DP.

    Attributes:
        design: the default design.
        last_work_s: seconds of the library's work in the last :meth:`plan` or :meth:`soft`
            (cells, planner, evaluation), for telling it from the call's overhead.

    A planner may be shared by threads: calls release the GIL and run at once.
    """

    __slots__ = ("design", "last_work_s", "_planner", "_base")

    def __init__(
        self,
        field: Optional[CurrentField] = None,
        design: Union[Design, Sequence[float], None] = None,
        *,
        planner: Optional[str] = None,
        horizon: Optional[int] = None,
        depths: Optional[int] = None,
        scenario: Optional[str] = None,
        generator_smoothing_kw: Optional[float] = None,
        fill_smoothing: Optional[float] = None,
        weight_penalty_kw: Optional[float] = None,
        temperature_kw: Optional[float] = None,
    ):
        argv = _flags(design=_design(design), planner=planner, horizon=horizon, depths=depths,
                      scenario=scenario, generator_smoothing_kw=generator_smoothing_kw,
                      fill_smoothing=fill_smoothing, weight_penalty_kw=weight_penalty_kw,
                      temperature_kw=temperature_kw)
        self._planner = _octcd.Planner(_field(field), argv)
        self._base: Tuple[float, ...] = tuple(self._planner.default_design)
        self.design = Design(*self._base)
        self.last_work_s = 0.0

    def _values(self, design: Union[Design, Sequence[float], None], index: Sequence[int]) -> Optional[List[float]]:
        """Every variable of ``design``: a :class:`Design`, or the values of the variables at
        ``index``, the others the default design's."""
        if design is None:
            return None
        if isinstance(design, Design):
            return [design.rotor_diameter_m, design.generator_rating_kw, design.tank_volume_m3,
                    design.cable_length_m]
        x = np.ravel(design).tolist()
        if len(x) != len(index):
            names = ",".join(_NAMES[i] for i in index)
            raise ValueError(f"{len(x)} values for the {len(index)} variables {names}")
        values = list(self._base)
        for i, value in zip(index, x):
            values[i] = float(value)
        return values

    def plan(self, design: Union[Design, Sequence[float], None] = None, *, report: bool = False) -> PlanResult:
        """Plans ``design`` (a :class:`Design` or the values of d, pg, nu, in their units;
        default the planner's design) with the planner's settings, as ``octcd plan``.

        ``report``: also keep ``plan --json`` whole, as ``result.report``.
        """
        numbers, whole, columns, work_s = self._planner.plan(self._values(design, _PAPER_INDEX), report)
        self.last_work_s = work_s
        return PlanResult(numbers, None if whole is None else json.loads(whole), columns, work_s)

    def soft(
        self,
        design: Union[Design, Sequence[float], None] = None,
        *,
        vars: Optional[Iterable[str]] = None,
        objective: str = "power",
    ) -> Tuple[float, np.ndarray]:
        """The soft DP (docs/model.md §7.2) at ``design``: its smooth value and exact gradient
        with respect to the design, from one solve: ``(value, gradient)``.

        ``design`` is a :class:`Design` or the values of ``vars`` (default d, pg, nu) in their
        units, the others the planner's design; the gradient is over ``vars``, per unit of
        each. ``objective="power"`` gives the soft mean net power S in kW (gradient in kW per
        unit); ``"power_to_weight"`` gives S/m_t in kW/kg. Fit for
        ``scipy.optimize.minimize(fun, x0, jac=True, bounds=...)`` with ``fun`` returning the
        negated pair (the optimizers minimize).
        """
        # What runs here runs on the caches the last call's work emptied: it is kept short
        # (the values of `vars` are put into the design by the extension).
        index = _PAPER_INDEX if vars is None else _index(vars)
        if objective != "power" and objective != "power_to_weight":
            raise ValueError(f"objective: `power` or `power_to_weight`, not `{objective}`")
        if design is None or isinstance(design, Design):
            out = self._planner.soft(self._values(design, index), None, index)
        else:
            out = self._planner.soft(None, design if getattr(design, "ndim", 1) == 1 else np.ravel(design), index)
        self.last_work_s = out[6]
        if objective == "power":
            return out[0], out[1]
        return out[4], out[5]

    def _soft(self, values: Optional[List[float]], index: Sequence[int]) -> tuple:
        """The soft DP's whole answer at every variable's ``values``: S, dS, m_t, dm_t, S/m_t
        and its gradient, each gradient over the variables at ``index``, and the seconds of
        its work."""
        return self._planner.soft(values, None, index)

    def __repr__(self) -> str:
        return f"Planner({self.design})"


# At most this many planners are kept per field by plan() and soft() (the oldest dropped).
_PLANNERS_PER_FIELD = 4
_PLANNERS_LOCK = threading.Lock()
# The keyword arguments of Planner that plan() and soft() pass, in the order of their keys.
_PLAN_SETTINGS = ("planner", "horizon", "depths", "scenario", "generator_smoothing_kw", "fill_smoothing",
                  "weight_penalty_kw", "temperature_kw")
_SOFT_SETTINGS = ("planner", "depths", "scenario", "generator_smoothing_kw", "fill_smoothing", "temperature_kw")


def _planner_for(field: Optional[CurrentField], names: Tuple[str, ...], values: tuple) -> Planner:
    """The planner of ``field`` with the settings ``names`` = ``values`` (keyword arguments of
    :class:`Planner`, ``scenario`` the third or fourth), kept on the field by the first call;
    a scenario file is keyed by its path and its modification too, so that a changed file is
    read again. Read without the lock (a dict's get is atomic), changed with it."""
    owner = field if field is not None else (_DEFAULT or default_field())
    key = values
    try:
        scenario = values[names.index("scenario")]
        if scenario is not None:
            stat = os.stat(scenario)
            key += ((os.path.abspath(scenario), stat.st_mtime_ns, stat.st_size, stat.st_ino),)
        planner = owner._planners.get(key)
        if planner is not None:
            return planner
    except (AttributeError, TypeError, OSError, ValueError):
        pass
    _field(owner)  # a ValueError naming what came instead of a field
    planner = Planner(owner, **dict(zip(names, values)))  # the reader names a bad setting
    try:
        hash(key)
    except TypeError:
        return planner
    with _PLANNERS_LOCK:
        planners = owner._planners
        planners[key] = planner
        while len(planners) > _PLANNERS_PER_FIELD:
            planners.pop(next(iter(planners)))
    return planner


def _refused(held: Planner, field: Optional[CurrentField], settings: Dict[str, Any],
             design: Union[Design, Sequence[float], None], index: Sequence[int]) -> None:
    """When ``held`` refused ``design``, raises the command line's message for it, from its
    ``--design`` flag; returns if the flag is accepted (the error was another)."""
    if design is not None:
        Planner(field, Design(*held._values(design, index)), **settings)


def plan(
    field: Optional[CurrentField] = None,
    design: Union[Design, Sequence[float], None] = None,
    *,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    report: bool = False,
) -> PlanResult:
    """Plans ``design`` on ``field`` (default the embedded record) as ``octcd plan``.

    Args:
        planner: ``"dp"``, ``"mpc"`` (the default), ``"relaxed"`` or ``"soft"``.
        horizon: the MPC window, steps (default 2).
        depths: planning depths from z_min to z_max (default 17).
        scenario: a TOML scenario file.
        generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw: the
            smoothing of the relaxation and the soft DP.
        report: also keep ``plan --json`` whole, as ``result.report``.

    The scenario read and the field on the planning grid are kept for the next call with the
    same field and settings (:class:`Planner`).
    """
    settings = (planner, horizon, depths, scenario, generator_smoothing_kw, fill_smoothing, weight_penalty_kw,
                temperature_kw)
    held = _planner_for(field, _PLAN_SETTINGS, settings)
    try:
        return held.plan(design, report=report)
    except ValueError:
        _refused(held, field, dict(zip(_PLAN_SETTINGS, settings)), design, _PAPER_INDEX)
        raise


def soft(
    field: Optional[CurrentField],
    design: Union[Design, Sequence[float], None] = None,
    *,
    vars: Optional[Iterable[str]] = None,
    objective: str = "power",
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    temperature_kw: Optional[float] = None,
) -> Tuple[float, np.ndarray]:
    """The soft DP (docs/model.md §7.2): the smooth value of the inner loop at ``design`` and
    its exact gradient with respect to the design, from one solve: ``(value, gradient)``.

    ``design`` is a :class:`Design` or the values of ``vars`` (default d, pg, nu) in their
    units, the other variables the scenario's (default the baseline); the gradient is over
    ``vars``, per unit of each. ``objective="power"`` gives the soft mean net power S in kW
    (gradient in kW per unit); ``"power_to_weight"`` gives S/m_t in kW/kg. Fit for
    ``scipy.optimize.minimize(fun, x0, jac=True, bounds=...)`` with ``fun`` returning the
    negated pair (the optimizers minimize).

    As with :func:`plan`, what the settings read is kept for the next call.
    """
    index = _index(vars)
    settings = ("soft", depths, scenario, generator_smoothing_kw, fill_smoothing, temperature_kw)
    held = _planner_for(field, _SOFT_SETTINGS, settings)
    try:
        return held.soft(design, vars=vars, objective=objective)
    except ValueError:
        _refused(held, field, dict(zip(_SOFT_SETTINGS, settings)), design, index)
        raise


# --- the outer loop ------------------------------------------------------------------------


def _history(points: List[Dict[str, float]]) -> Dict[str, np.ndarray]:
    keys = points[0].keys() if points else ()
    return {k: np.array([p[k] for p in points]) for k in keys}


@dataclasses.dataclass(frozen=True)
class MethodRun:
    """One outer method's run: its best design, verified by the exact planner, what it spent,
    and its history (numpy arrays: ``evaluations``, ``wall_s``, best
    ``best_power_to_weight_kw_per_kg`` so far)."""

    label: str
    method: str
    best: ExactPoint
    before_polish: Optional[ExactPoint]
    inner_evaluations: int
    wall_s: float
    history: Dict[str, np.ndarray]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def _from_json(cls, d: Dict[str, Any]) -> "MethodRun":
        before = d.get("before_polish")
        return cls(
            label=d.get("label", d["method"]),
            method=d["method"],
            best=ExactPoint._from_json(d["best"]),
            before_polish=None if before is None else ExactPoint._from_json(before),
            inner_evaluations=d["inner_evaluations"],
            wall_s=d["wall_s"],
            history=_history(d.get("history", [])),
            report=d,
        )

    def history_frame(self):
        """The history as a pandas DataFrame."""
        return _frame(self.history)


@dataclasses.dataclass(frozen=True)
class OptimizeResult:
    """``octcd optimize``: every method's run on the same box."""

    runs: List[MethodRun]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @property
    def best(self) -> MethodRun:
        """The run that found the best P/m_t."""
        return max(self.runs, key=lambda r: r.best.power_to_weight_kw_per_kg)

    def to_pandas(self):
        """One row per run (label, its best design and values, what it spent)."""
        rows: Dict[str, List[Any]] = {"label": [], "inner_evaluations": [], "wall_s": []}
        for f in _FIELDS + ["power_kw", "total_mass_kg", "power_to_weight_w_per_kg"]:
            rows[f] = []
        for r in self.runs:
            rows["label"].append(r.label)
            rows["inner_evaluations"].append(r.inner_evaluations)
            rows["wall_s"].append(r.wall_s)
            for f, v in zip(_FIELDS, dataclasses.astuple(r.best.design)):
                rows[f].append(v)
            rows["power_kw"].append(r.best.power_kw)
            rows["total_mass_kg"].append(r.best.total_mass_kg)
            rows["power_to_weight_w_per_kg"].append(r.best.power_to_weight_w_per_kg)
        return _frame(rows)


def _search_flags(design, vars, bounds, planner, horizon, depths, scenario, surrogate, seed,
                  threads, smoothing) -> List[str]:
    box = None
    if bounds is not None:
        box = ",".join(f"{k}={_number(lo)}:{_number(hi)}" for k, (lo, hi) in bounds.items())
    names = None if vars is None else ",".join(_vars(vars))
    return _flags(design=_design(design), vars=names, bounds=box, planner=planner,
                  horizon=horizon, depths=depths, scenario=scenario, surrogate=surrogate,
                  seed=seed, threads=threads, **smoothing)


def optimize(
    field: Optional[CurrentField] = None,
    method: str = "all",
    *,
    vars: Optional[Iterable[str]] = None,
    design: Union[Design, Sequence[float], None] = None,
    bounds: Optional[Dict[str, Tuple[float, float]]] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    progress: bool = False,
    **smoothing: float,
) -> OptimizeResult:
    """Searches the design box for the best P/m_t, as ``octcd optimize``.

    Args:
        method: ``"ga"``, ``"pso"``, ``"nelder-mead"``, ``"lbfgs"``, ``"bfgs"`` or ``"all"``.
        vars: the free variables (default d, pg, nu); the others stay at ``design``'s.
        design: the start, and the values of the variables held (default the baseline).
        bounds: the box per variable, e.g. ``{"d": (18, 26)}``, in their units (default
            0.1-1.1 × base).
        planner: the exact planner that verifies every design, ``"mpc"`` or ``"dp"``.
        surrogate: ``"soft"`` (default) or ``"qp"``: the gradient methods' smooth objective.
        seed, threads, population, generations: as the command line's flags.
        progress: print the command line's progress lines on stderr.
        smoothing: ``generator_smoothing_kw``, ``fill_smoothing``, ``weight_penalty_kw``,
            ``temperature_kw``.
    """
    argv = ["optimize", *_flags(method=method, population=population, generations=generations),
            *_search_flags(design, vars, bounds, planner, horizon, depths, scenario, surrogate,
                           seed, threads, smoothing)]
    report = json.loads(_octcd.search(_field(field), argv, progress))
    return OptimizeResult([MethodRun._from_json(r) for r in report["runs"]], report)


@dataclasses.dataclass(frozen=True)
class PolishResult:
    """The exact polish from a design: the design reached, evaluated exactly, and the inner
    solves it took."""

    best: ExactPoint
    start: Design
    inner_evaluations: int
    wall_s: float


def polish(
    field: Optional[CurrentField],
    design: Union[Design, Sequence[float]],
    *,
    vars: Optional[Iterable[str]] = None,
    bounds: Optional[Dict[str, Tuple[float, float]]] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
) -> PolishResult:
    """The exact polish the gradient methods end with (docs/model.md §8): a short Nelder-Mead
    on the exact P/m_t from ``design`` over ``vars`` in their box. After an optimizer of your
    own on :func:`soft`, it finishes the job as octcd's own L-BFGS does."""
    names = _vars(vars)
    argv = [*_search_flags(_design(design, names), names, bounds, planner, horizon,
                                       depths, scenario, None, None, None, {})]
    out = json.loads(_octcd.polish(_field(field), argv))
    return PolishResult(ExactPoint._from_json(out["best"]), Design._from_json(out["start"]),
                        out["inner_evaluations"], out["wall_s"])


@dataclasses.dataclass(frozen=True)
class Certificate:
    """``octcd certify``: no design in the box has P/m_t above ``upper_bound_kw_per_kg``; the
    best design found is within ``gap`` (relative) of it. ``history`` holds the bound and the
    incumbent after each batch of boxes, as numpy arrays."""

    upper_bound_kw_per_kg: float
    best: ExactPoint
    gap: float
    tolerance: float
    converged: bool
    stopped_by: str
    boxes: int
    inner_evaluations: int
    wall_s: float
    history: Dict[str, np.ndarray]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    def history_frame(self):
        """The history as a pandas DataFrame."""
        return _frame(self.history)


def certify(
    field: Optional[CurrentField] = None,
    *,
    vars: Optional[Iterable[str]] = None,
    tolerance: Optional[float] = None,
    max_boxes: Optional[int] = None,
    time_limit_s: Optional[float] = None,
    seed_from: Optional[Sequence[str]] = None,
    design: Union[Design, Sequence[float], None] = None,
    bounds: Optional[Dict[str, Tuple[float, float]]] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    progress: bool = False,
    **smoothing: float,
) -> Certificate:
    """Branch and bound over the box (docs/model.md §8.1), as ``octcd certify``: a bound on
    the global optimum of P/m_t and the best design found, within ``tolerance`` of it unless a
    limit stopped the search first. ``seed_from`` names methods whose best designs seed it."""
    argv = ["certify", *_flags(tolerance=tolerance, max_boxes=max_boxes, time_limit_s=time_limit_s,
                               seed_from=None if seed_from is None else list(seed_from)),
            *_search_flags(design, vars, bounds, planner, horizon, depths, scenario, surrogate,
                           seed, threads, smoothing)]
    r = json.loads(_octcd.search(_field(field), argv, progress))
    return Certificate(
        upper_bound_kw_per_kg=r["upper_bound_kw_per_kg"],
        best=ExactPoint._from_json(r["best"]),
        gap=r["gap"],
        tolerance=r["tolerance"],
        converged=r["converged"],
        stopped_by=r["stopped_by"],
        boxes=r["boxes"],
        inner_evaluations=r["inner_evaluations"],
        wall_s=r["wall_s"],
        history=_history(r.get("history", [])),
        report=r,
    )


@dataclasses.dataclass(frozen=True)
class SensitivityResult:
    """``octcd sensitivity``: each variable swept over ±span of the centre design, the others
    held. ``points`` holds one numpy array per column (``var``, ``change``, the design's
    values, ``power_kw``, ``total_mass_kg``, ``power_to_weight_kw_per_kg``, ...)."""

    centre: Design
    span: float
    points: Dict[str, np.ndarray]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    def to_pandas(self):
        """The points as a pandas DataFrame."""
        return _frame(self.points)


def sensitivity(
    field: Optional[CurrentField] = None,
    design: Union[Design, Sequence[float], None] = None,
    *,
    span: Optional[float] = None,
    points: Optional[int] = None,
    planner: Optional[str] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[str] = None,
) -> SensitivityResult:
    """P/m_t as each design variable moves over ±``span`` (a fraction) of ``design`` in
    ``points`` steps, by the exact planner, as ``octcd sensitivity``."""
    argv = ["sensitivity", *_flags(design=_design(design), span=span, points=points,
                                   planner=planner, horizon=horizon, depths=depths,
                                   scenario=scenario)]
    r = json.loads(_octcd.search(_field(field), argv, False))
    rows = [_flat(p) for p in r["points"]]
    columns = {k: np.array([row[k] for row in rows]) for k in (rows[0] if rows else {})}
    return SensitivityResult(Design._from_json(r["centre"]), r["span"], columns, r)


def _flat(d: Dict[str, Any], prefix: str = "") -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, ""))
        else:
            out[prefix + k] = v
    return out


# --- sweeps --------------------------------------------------------------------------------

from ._sweep import sweep, sweep_site  # noqa: E402  (they use the names above)
