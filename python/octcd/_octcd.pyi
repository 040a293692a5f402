"""Type stubs of the extension module ``octcd._octcd`` (the Rust layer; use the ``octcd``
package's functions, which build these calls' flags). Every ``argv`` holds the command line's
flags for the command named, as docs/cli.md documents them."""

from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class Field:
    """A record of current profiles as read, resampled at each call with its scenario's band."""

    @staticmethod
    def from_arrays(
        name: str,
        times_h: npt.NDArray[np.float64],
        utc: bool,
        depths_m: npt.NDArray[np.float64],
        speed_m_s: npt.NDArray[np.float64],
        argv: List[str],
    ) -> "Field":
        """Hours (since 1970 when ``utc``), depths in m positive down, speeds in m/s of shape
        (times, depths) with NaN where missing; ``argv``: ``--step-minutes``, ``--max-gap``."""
    @staticmethod
    def read(path: str, argv: List[str]) -> "Field":
        """A file, as ``octcd currents --currents PATH`` with the reading flags ``argv``."""
    @staticmethod
    def default() -> "Field":
        """The embedded 30 days of synthetic Florida Current."""
    @property
    def name(self) -> str: ...
    def profiles(
        self,
    ) -> Tuple[npt.NDArray[np.float64], bool, npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(hours, UTC or not, depths m, speeds m/s (times, depths))."""
    def provenance_json(self) -> str: ...
    def planning(
        self, argv: List[str]
    ) -> Tuple[npt.NDArray[np.float64], float, npt.NDArray[np.float64], npt.NDArray[np.float64], str]:
        """(hours from the start, the start in hours, depths m, speeds m/s, resampling JSON)."""

class PlanNumbers:
    """One plan's numbers, kept in the extension until asked for."""

    def json(self) -> str:
        """As ``plan --json`` gives them, but the path."""

class Planner:
    """A field and the ``plan`` flags ``argv``, read once (the scenario, the planning grid)."""

    def __init__(self, field: Field, argv: List[str]) -> None: ...
    @property
    def default_design(self) -> List[float]:
        """The flags' design: d m, Pg kW, nu m³, L m."""
    @property
    def setup_s(self) -> float:
        """Seconds of the work of making it."""
    def plan(
        self, design: Optional[List[float]] = None, report: bool = False
    ) -> Tuple[PlanNumbers, Optional[str], npt.NDArray[np.float64], float]:
        """``octcd plan`` of ``design`` (every variable; default the flags'): (its numbers,
        the whole ``--json`` report if asked, the path's 9 columns as the rows of one array,
        seconds of the work)."""
    def soft(
        self, design: Optional[List[float]], x: Optional[Sequence[float]], vars: Sequence[int]
    ) -> Tuple[
        float, npt.NDArray[np.float64], float, npt.NDArray[np.float64], float, npt.NDArray[np.float64], float
    ]:
        """The soft DP at ``design`` (every variable), or with the values ``x`` of the
        variables at the indices ``vars`` and the flags' design for the others, or (both
        ``None``) at the flags' design: S kW and its
        gradient, m_t kg and its gradient, S/m_t kW/kg and its gradient, each gradient over the
        variables at the indices ``vars`` per unit of each (d m, Pg kW, nu m³, L m), seconds of
        the work."""

def polish(field: Field, argv: List[str]) -> str:
    """The exact polish from the ``optimize`` flags' design, as JSON."""

def search(field: Field, argv: List[str], progress: bool) -> str:
    """``optimize``, ``certify`` or ``sensitivity`` (``argv[0]``), the report as JSON."""

def mass(argv: List[str]) -> Tuple[str, str]:
    """``octcd mass``: (design JSON, masses JSON in kg)."""

def sweep_site(
    field: Field,
    argv: List[str],
    at: Tuple[int, int, int],
    degrees: Tuple[float, float],
) -> Tuple[str, str, List[float]]:
    """One site of ``octcd sweep`` at (its index, latitude index, longitude index) and
    (latitude, longitude) in degrees: (status, reason, values of ``quantities()``)."""

def sweep_site_check(argv: List[str]) -> None:
    """Checks the ``sweep`` flags."""

def quantities() -> List[Tuple[str, str, str]]:
    """(name, long_name, units) of a sweep's per-site quantities."""

def statuses() -> List[Tuple[str, str]]:
    """(word, label) of a site's statuses, in code order."""

def design_vars() -> List[Tuple[str, str, str, float]]:
    """(name, field, unit, base value) of each design variable, in order."""

def field_from_xarray(name: str, source: Any, argv: List[str]) -> Field:
    """The record of an xarray object read by the NetCDF reader: ``source`` is an
    ``octcd._xarray._Source`` (its variables encoded as on disk, read a hyperslab at a time);
    ``argv``: ``--site``, ``--qc``, ``--step-minutes``, ``--max-gap``."""
