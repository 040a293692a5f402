"""``CurrentField.from_xarray``: an xarray object read by octcd's NetCDF reader, without a file
(docs/python.md, "Current fields").

The reader's CF logic runs on a source of variables (``octcd::currents::netcdf::Source``): this
module is the source an xarray ``Dataset`` makes, and ``python/src/xarray.rs`` the extension's
side of it. Every variable is handed over as it would be on disk, so that the reader decodes
it as it decodes the file: ``xarray.conventions.encode_cf_variable`` with the variable's
``.encoding`` gives the raw packed values, ``scale_factor``, ``add_offset``, ``_FillValue``, the
time ``units`` and ``calendar`` and the on-disk dtype (float32 coordinates stay float32).

The reader reads in two phases. First it gets every variable's name, dimensions, on-disk type
and attributes (``_Source.variables``); from them and the small coordinate axes it picks
the velocity, its layout and the site. Then it asks for one hyperslab of each variable it needs
(:meth:`_Source.read`): the variable is indexed first (``Variable[...]``, lazy on a
dask-backed or lazily loaded Dataset) and only that slice is encoded and computed, so that a
region larger than memory gives up one water column's chunks and no more.

A Dataset made in memory is read as the file ``to_netcdf`` would write of it. One thing xarray
cannot give back: times stored as floating-point numbers that are not whole in nanoseconds
(seconds with a millisecond jitter), which its decoder rounds (by up to about 100 ns). For a
Dataset opened from a file, their raw values are taken from that file, when it still decodes to
exactly the Dataset's times.
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _octcd

# The NetCDF types by numpy kind and size, as xarray's encoding gives them.
_TYPES = {
    ("i", 1): "i1", ("u", 1): "u1", ("i", 2): "i2", ("u", 2): "u2",
    ("i", 4): "i4", ("u", 4): "u4", ("i", 8): "i8", ("u", 8): "u8",
    ("f", 4): "f4", ("f", 8): "f8",
}

# The raw values of time coordinates taken from source files, by (path, modification time,
# variable): a sweep reads the same axis for every column.
_SOURCE_TIMES: Dict[Tuple[str, float, str], Optional[Tuple[np.ndarray, Dict[str, Any], np.ndarray]]] = {}


def field(obj: Any, name: str, read: Any) -> "_octcd.Field":
    """The record of ``obj`` (a ``Dataset`` or ``DataArray``) as octcd's NetCDF reader reads it,
    with the reading parameters ``read`` (site, qc, step, gap) as the extension takes them;
    ``name`` names it in messages."""
    return _octcd.field_from_xarray(name, _Source(_dataset(obj)), read)


def name_of(obj: Any) -> str:
    """How messages name ``obj``: its source file, else its type and name."""
    source = getattr(obj, "encoding", {}).get("source")
    if source:
        return str(source)
    return f"xarray {type(obj).__name__}" + (f" {obj.name}" if getattr(obj, "name", None) else "")


# The encodings a column sent to a sweep's workers keeps (xarray's names): what encodes its
# variables as on disk, and the source file its times may come from.
_ENCODING = ("dtype", "scale_factor", "add_offset", "_FillValue", "missing_value", "units", "calendar", "source")


def kept_encoding(encoding: Dict[str, Any]) -> Dict[str, Any]:
    """The part of a variable's ``encoding`` that says how it is stored (no chunks, no
    compression)."""
    return {k: v for k, v in encoding.items() if k in _ENCODING}


def _dataset(obj: Any):
    import xarray as xr

    if isinstance(obj, xr.DataArray):
        return obj.to_dataset(name=obj.name if obj.name is not None else "speed")
    if isinstance(obj, xr.Dataset):
        return obj
    raise ValueError(f"from_xarray: an xarray DataArray or Dataset, not {type(obj).__name__}")


_Attribute = Tuple[str, str, str, List[float]]
_Description = Tuple[str, List[Tuple[str, int]], str, List[_Attribute]]


class _Source:
    """A Dataset's variables, encoded as on disk, read one hyperslab at a time."""

    def __init__(self, ds: Any):
        self._ds = ds
        self._whole: Dict[str, Tuple[np.ndarray, Dict[str, Any], Any]] = {}
        self.variables: List[_Description] = [self._describe(str(k), v) for k, v in ds.variables.items()]
        self.attributes: List[_Attribute] = [_attribute(str(k), v) for k, v in ds.attrs.items()]
        # HDF5 that declares no dimensions (not written as NetCDF-4): netCDF-C and h5netcdf
        # name its axes phony_dim_0, phony_dim_1, ...
        self.undeclared_dimensions = bool(ds.dims) and all(str(d).startswith("phony_dim_") for d in ds.dims)

    def _describe(self, name: str, var: Any) -> _Description:
        dims = [(str(d), int(n)) for d, n in zip(var.dims, var.shape)]
        try:
            values, attrs, dtype = self._encoded_head(name, var)
        except Exception:  # a variable xarray cannot encode is described, never read
            return name, dims, "other", [_attribute(str(k), v) for k, v in var.attrs.items()]
        del values
        attrs = dict(attrs)
        if "_FillValue" not in var.encoding and "_FillValue" not in var.attrs:
            # xarray's default NaN fill of floats, which the file does not have.
            attrs.pop("_FillValue", None)
        return name, dims, _type(dtype), [_attribute(str(k), v) for k, v in attrs.items()]

    def _encoded_head(self, name: str, var: Any):
        """The variable's encoded attributes and type: of the whole variable for times (their
        units may depend on every value), else of its first element."""
        if _is_time(var):
            return self._encoded_whole(name, var)
        head = var[tuple(slice(0, 1) for _ in var.dims)]
        encoded = _encode(name, head)
        return None, dict(encoded.attrs), encoded.dtype

    def _encoded_whole(self, name: str, var: Any):
        if name not in self._whole:
            encoded = _encode(name, var)
            values = np.asarray(encoded.values)
            attrs = dict(encoded.attrs)
            if var.dtype.kind == "M":
                source = var.encoding.get("source") or self._ds.encoding.get("source")
                values, attrs = _times(name, var, values, attrs, source)
            self._whole[name] = (values, attrs, values.dtype)
        return self._whole[name]

    def read(self, name: str, selection: Sequence[Union[int, Tuple[int, int]]]) -> np.ndarray:
        """The raw values of variable ``name`` where ``selection`` says (an index or a
        ``(start, end)`` range per dimension), as float64 in C order."""
        key = tuple(s if isinstance(s, int) else slice(s[0], s[1]) for s in selection)
        var = self._ds.variables[name]
        if _is_time(var):
            values = self._encoded_whole(name, var)[0][key]
        else:
            values = np.asarray(_encode(name, var[key]).values)
        return np.ascontiguousarray(values, dtype=np.float64).ravel()

    def strings(self, name: str) -> List[str]:
        """The values of a text variable, one string per element."""
        values = np.asarray(self._ds.variables[name].values).ravel()
        return [v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v) for v in values]


def _is_time(var: Any) -> bool:
    """Whether ``var`` holds decoded times (datetime64, timedelta64, or cftime objects), whose
    encoding may depend on all their values: they are encoded whole, once."""
    units = str(var.encoding.get("units", ""))
    return var.dtype.kind in "mM" or (var.dtype.kind == "O" and " since " in units)


def _encode(name: str, var: Any):
    from xarray.conventions import encode_cf_variable

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return encode_cf_variable(var, name=name)


def _type(dtype: Any) -> str:
    dtype = np.dtype(dtype)
    if dtype.kind in "SUO":
        return "str"
    return _TYPES.get((dtype.kind, dtype.itemsize), "other")


def _attribute(name: str, value: Any) -> _Attribute:
    """An attribute as the reader reads one: text, single-precision numbers (kept as such) or
    other numbers."""
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    if isinstance(value, str):
        return name, "text", value, []
    array = np.asarray(value)
    if array.dtype.kind in "SUO":
        items = array.ravel().tolist()
        if len(items) == 1 and isinstance(items[0], (str, bytes)):
            return _attribute(name, items[0])
        return name, "other", "", []
    if array.dtype.kind in "biuf":
        kind = "f32" if array.dtype == np.float32 else "num"
        return name, kind, "", array.astype(np.float64).ravel().tolist()
    return name, "other", "", []


def _times(name: str, var: Any, values: np.ndarray, attrs: Dict[str, Any], source: Any):
    """The raw values of a datetime variable: the source file's, if xarray's decoding of them
    gave exactly these times (it may have rounded them), else xarray's encoding of them, what
    ``to_netcdf`` would write."""
    from_source = _source_times(name, var, source)
    if from_source is None:
        return values, attrs
    raw, units = from_source
    attrs = {**attrs, **units}
    if "calendar" not in units:
        attrs.pop("calendar", None)
    return raw, attrs


def _source_times(name: str, var: Any, source: Any) -> Optional[Tuple[np.ndarray, Dict[str, Any]]]:
    """The raw values and time attributes of variable ``name`` in the ``source`` file the
    Dataset was opened from, when its on-disk type is floating point and xarray decodes them to
    exactly ``var``'s."""
    dtype = var.encoding.get("dtype")
    if not isinstance(source, str) or dtype is None or np.dtype(dtype).kind != "f":
        return None
    if not os.path.isfile(source):
        return None
    key = (source, os.path.getmtime(source), name)
    if key not in _SOURCE_TIMES:
        _SOURCE_TIMES[key] = _read_source_times(source, name)
    found = _SOURCE_TIMES[key]
    if found is None:
        return None
    raw, attrs, decoded = found
    if decoded.shape != var.shape or not np.array_equal(decoded, np.asarray(var.values)):
        return None
    return raw, dict(attrs)


def _read_source_times(source: str, name: str):
    import xarray as xr
    from xarray.conventions import decode_cf_variable

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with xr.open_dataset(source, decode_cf=False, cache=False) as raw_ds:
                raw = raw_ds.variables[name].load()
            decoded = decode_cf_variable(name, raw)
        attrs = {k: v for k, v in raw.attrs.items() if k in ("units", "calendar")}
        return np.asarray(raw.values), attrs, np.asarray(decoded.values)
    except Exception:  # the file is gone, changed or unreadable: no raw values from it
        return None
