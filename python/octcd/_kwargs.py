"""Keyword arguments as the extension's requests take them: plain values (numbers, strings,
lists, dicts), ``None`` for "not given". The extension turns the dict into the library's typed
request (serde), which checks every rule and names a bad value by its keyword."""

from __future__ import annotations

import os
from typing import Any, Dict

import numpy as np


def plain(value: Any) -> Any:
    """``value`` as plain Python data: numpy scalars and arrays as numbers and lists, paths as
    text, a :class:`~octcd.Design` as its values, tuples as lists."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    to_array = getattr(value, "to_array", None)
    if to_array is not None and hasattr(value, "vars"):
        return to_array().tolist()
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    return value


def parameters(namespace: Dict[str, Any], *own: str) -> Dict[str, Any]:
    """The request's parameters among a function's arguments (``locals()`` at its start): each
    keyword but the function's ``own``, which are not the request's. A function's keywords are
    thus written once, in its signature (``python/tests/test_api.py`` holds each to a parameter
    of its request)."""
    return {k: v for k, v in namespace.items() if k not in own}


def request(**kwargs: Any) -> Dict[str, Any]:
    """The request of ``kwargs``: each given value plain, the ``None`` ones left out."""
    return {k: plain(v) for k, v in kwargs.items() if v is not None}
