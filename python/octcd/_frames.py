"""Results as xarray Datasets and pandas DataFrames (optional packages: each call raises an
``ImportError`` naming the package when it is missing; what a call returns never depends on
what is installed)."""

from __future__ import annotations

from typing import Any, Dict

import numpy as np

# The units of a plan's path columns (CF spelling), by name.
PATH_UNITS: Dict[str, str] = {
    "time_h": "h",
    "depth_m": "m",
    "speed_m_s": "m s-1",
    "fill_fraction": "1",
    "p_oct_kw": "kW",
    "p_hd_kw": "kW",
    "p_cd_kw": "kW",
    "p_net_kw": "kW",
}


def require(package: str, what: str) -> Any:
    """The module ``package``, or an ``ImportError`` saying that ``what`` needs it."""
    import importlib

    try:
        return importlib.import_module(package)
    except ImportError as e:
        raise ImportError(f"{what} needs {package}: pip install {package}") from e


def _time_attrs(time: np.ndarray) -> Dict[str, str]:
    # datetime64 carries its own encoding; hours from the start say so.
    return {} if np.issubdtype(time.dtype, np.datetime64) else {"units": "hours since the start"}


def plan_dataset(result: Any) -> Any:
    """A plan's path as an xarray Dataset over ``time``, the summary's numbers as attributes."""
    xr = require("xarray", "to_xarray()")
    columns = result.columns()
    time = columns.pop("time")
    data = {name: ("time", values, {"units": PATH_UNITS[name]} if name in PATH_UNITS else {})
            for name, values in columns.items()}
    summary = result.summary
    attrs = {k: v for k, v in summary.items() if isinstance(v, (int, float, str)) and not isinstance(v, bool)}
    attrs.update({f"design_{k}": v for k, v in summary["design"].items()})
    return xr.Dataset(data, coords={"time": ("time", time, _time_attrs(time))}, attrs=attrs)


def plan_frame(result: Any) -> Any:
    """A plan's path as a pandas DataFrame indexed by ``time``, the units in ``attrs``."""
    pd = require("pandas", "to_pandas()")
    columns = result.columns()
    time = columns.pop("time")
    frame = pd.DataFrame(columns, index=pd.Index(time, name="time"))
    frame.attrs["units"] = dict(PATH_UNITS)
    return frame


def table(columns: Dict[str, Any], what: str) -> Any:
    """``columns`` as a pandas DataFrame."""
    pd = require("pandas", what)
    return pd.DataFrame(columns)
