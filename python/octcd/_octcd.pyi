"""Type stubs of the extension module ``octcd._octcd`` (the Rust layer; use the ``octcd``
package's functions). Every ``request`` is a dict of a command's parameters by keyword, plain
values only (``octcd._kwargs.request``), made into the library's typed request and checked by
it; a report comes back as Python objects (dicts, lists, numbers)."""

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._design import Design, MassBreakdown

__version__: str

_Array = npt.NDArray[np.float64]
_Request = Optional[Dict[str, Any]]

class Field:
    """A record of current profiles as read, resampled by each session with its band."""

    @staticmethod
    def from_arrays(
        name: str,
        times_h: _Array,
        utc: bool,
        depths_m: _Array,
        speed_m_s: _Array,
        read: _Request = None,
    ) -> "Field":
        """Hours (since 1970 when ``utc``), depths in m positive down, speeds in m/s of shape
        (times, depths) with NaN where missing; ``read``: ``step_minutes``, ``max_gap``."""
    @staticmethod
    def read(read: Dict[str, Any]) -> "Field":
        """The file ``read["currents"]``, as ``octcd currents`` reads it."""
    @staticmethod
    def default() -> "Field":
        """The embedded 30 days of synthetic Florida Current."""
    @property
    def name(self) -> str: ...
    def profiles(self) -> Tuple[_Array, bool, _Array, _Array]:
        """(hours, UTC or not, depths m, speeds m/s (times, depths))."""
    def provenance(self) -> Dict[str, Any]: ...
    def planning(self, scenario: Optional[str] = None) -> Tuple[_Array, float, _Array, _Array, Dict[str, Any]]:
        """(hours from the start, the start in hours, depths m, speeds m/s, resampling)."""

class PlanResult:
    """A planned path and its exact value (``octcd plan``): the numbers as attributes, the
    path as numpy arrays of one value per step."""

    @property
    def currents(self) -> str: ...
    @property
    def planner(self) -> str: ...
    @property
    def horizon(self) -> int: ...
    @property
    def depths(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def dt_h(self) -> float: ...
    @property
    def mean_net_power_kw(self) -> float: ...
    @property
    def mean_generated_kw(self) -> float: ...
    @property
    def mean_hold_pump_kw(self) -> float: ...
    @property
    def mean_change_pump_kw(self) -> float: ...
    @property
    def power_to_weight_kw_per_kg(self) -> float: ...
    @property
    def power_to_weight_w_per_kg(self) -> float: ...
    @property
    def annual_energy_mwh(self) -> float: ...
    @property
    def capacity_factor(self) -> float: ...
    @property
    def out_of_envelope_steps(self) -> int: ...
    @property
    def slew_overrides(self) -> int: ...
    @property
    def hold_depth_m(self) -> Optional[float]: ...
    @property
    def soft_kw(self) -> Optional[float]: ...
    @property
    def bound_kw(self) -> Optional[float]: ...
    @property
    def smoothed_kw(self) -> Optional[float]: ...
    @property
    def exact_dp_kw(self) -> Optional[float]: ...
    @property
    def gradient(self) -> Optional[Dict[str, float]]: ...
    @property
    def smoothing(self) -> Optional[Dict[str, float]]: ...
    @property
    def solver(self) -> Optional[Dict[str, Any]]: ...
    @property
    def design(self) -> Design: ...
    @property
    def mass(self) -> MassBreakdown: ...
    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def report(self) -> Optional[Dict[str, Any]]: ...
    @property
    def work_s(self) -> float: ...
    @property
    def time(self) -> np.ndarray:
        """``datetime64[ns]`` (UTC), or hours from the start when the record has no clock."""
    @property
    def time_h(self) -> _Array: ...
    @property
    def depth_m(self) -> _Array: ...
    @property
    def speed_m_s(self) -> _Array: ...
    @property
    def fill_fraction(self) -> _Array: ...
    @property
    def in_envelope(self) -> npt.NDArray[np.bool_]: ...
    @property
    def p_oct_kw(self) -> _Array: ...
    @property
    def p_hd_kw(self) -> _Array: ...
    @property
    def p_cd_kw(self) -> _Array: ...
    @property
    def p_net_kw(self) -> _Array: ...
    def columns(self) -> Dict[str, np.ndarray]: ...
    def to_xarray(self) -> Any: ...
    def to_pandas(self) -> Any: ...

class Planner:
    """A field and the ``plan`` parameters ``request``, opened once."""

    def __init__(self, field: Field, request: _Request = None) -> None: ...
    @property
    def default_design(self) -> List[float]:
        """The request's design, every variable in the table's order."""
    @property
    def setup_s(self) -> float:
        """Seconds of the work of making it."""
    def plan(self, design: Optional[List[float]] = None, report: bool = False) -> PlanResult:
        """``octcd plan`` of ``design`` (every variable; default the request's)."""
    def soft(
        self, design: Optional[List[float]], x: Optional[Union[Sequence[float], np.ndarray]], vars: Sequence[int]
    ) -> Tuple[float, _Array, float, _Array, float, _Array, float]:
        """The soft DP at ``design`` (every variable), or with the values ``x`` of the
        variables at the indices ``vars`` and the request's design for the others, or (both
        ``None``) at the request's design: S kW and its gradient, m_t kg and its gradient,
        S/m_t kW/kg and its gradient, each over ``vars``, and the seconds of the work."""

def optimize(field: Field, request: _Request = None, progress: bool = False) -> Dict[str, Any]:
    """``octcd optimize``'s report."""

def certify(field: Field, request: _Request = None, progress: bool = False) -> Dict[str, Any]:
    """``octcd certify``'s report."""

def sensitivity(field: Field, request: _Request = None) -> Dict[str, Any]:
    """``octcd sensitivity``'s report."""

def polish(field: Field, request: _Request = None) -> Dict[str, Any]:
    """The exact polish from the request's design: best, start, inner_evaluations, wall_s."""

def mass(request: _Request = None) -> Tuple[Dict[str, float], Dict[str, float]]:
    """``octcd mass``: (the design by field, its masses in kg by part and ``total``)."""

def request_keys(command: str) -> List[str]:
    """The parameters of the request of ``command``."""

def sweep_site(
    field: Field,
    request: _Request,
    at: Tuple[int, int, int],
    degrees: Tuple[float, float],
) -> Tuple[str, str, List[float]]:
    """One site of ``octcd sweep`` at (its index, latitude index, longitude index) and
    (latitude, longitude) in degrees: (status, reason, values of ``quantities()``)."""

def sweep_check(request: _Request = None) -> None:
    """Checks a sweep's request."""

def quantities() -> List[Tuple[str, str, str]]:
    """(name, long_name, units) of a sweep's per-site quantities."""

def statuses() -> List[Tuple[str, str]]:
    """(word, label) of a site's statuses, in code order."""

def design_vars() -> List[Tuple[str, str, str, str, str, str, float, bool]]:
    """(name, field, unit, symbol, label, part, base value, optional) of each design variable."""

def cli_options() -> List[Tuple[str, List[str]]]:
    """Each subcommand of the ``octcd`` binary and its long flags."""

def field_from_xarray(name: str, source: Any, read: _Request = None) -> Field:
    """The record of an xarray object read by the NetCDF reader: ``source`` is an
    ``octcd._xarray._Source`` (its variables encoded as on disk, read a hyperslab at a time);
    ``read``: ``site``, ``qc``, ``step_minutes``, ``max_gap``."""
