"""Type stubs of the extension module ``octcd._octcd`` (the Rust layer; use the ``octcd``
package's functions, which build these calls' flags). Every ``argv`` holds the command line's
flags for the command named, as docs/cli.md documents them."""

from typing import List, Optional, Tuple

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
    def from_netcdf_bytes(name: str, data: bytes, argv: List[str]) -> "Field":
        """A NetCDF file held in memory."""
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

def plan(
    field: Field, argv: List[str], report: bool
) -> Tuple[str, Optional[str], List[npt.NDArray[np.float64]], float]:
    """``octcd plan``: (summary JSON, whole ``--json`` report if asked, the path's 9 columns,
    seconds of the command's own work)."""

def soft(
    field: Field, argv: List[str]
) -> Tuple[float, List[float], float, List[float], float, List[float]]:
    """The soft DP at the ``plan`` flags' design: S kW and dS/d(design), m_t kg and its
    gradient, S/m_t kW/kg and its gradient (per unit of d m, Pg kW, nu m³, L m)."""

def polish(field: Field, argv: List[str]) -> str:
    """The exact polish from the ``optimize`` flags' design, as JSON."""

def search(field: Field, argv: List[str], progress: bool) -> str:
    """``optimize``, ``certify`` or ``sensitivity`` (``argv[0]``), the report as JSON."""

def mass(argv: List[str]) -> Tuple[str, str]:
    """``octcd mass``: (design JSON, masses JSON in kg)."""

def sweep_site(
    field: Field, argv: List[str], lat_deg: float, lon_deg: float
) -> Tuple[str, str, List[float]]:
    """One site of ``octcd sweep``: (status, reason, values of ``quantities()``)."""

def sweep_site_check(argv: List[str]) -> None:
    """Checks the ``sweep`` flags."""

def quantities() -> List[Tuple[str, str, str]]:
    """(name, long_name, units) of a sweep's per-site quantities."""

def statuses() -> List[Tuple[str, str]]:
    """(word, label) of a site's statuses, in code order."""

def design_vars() -> List[Tuple[str, str, str, float]]:
    """(name, field, unit, base value) of each design variable, in order."""
