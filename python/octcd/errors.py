"""The exceptions of octcd (docs/python.md, "Errors").

Every error the package raises is one of these, or a built-in where Python has the word for it:
``KeyboardInterrupt`` on Ctrl-C, ``FileNotFoundError``, ``PermissionError``,
``IsADirectoryError`` and ``OSError`` for a file the system cannot open or write, ``TypeError``
for a call Python itself refuses (a missing argument). Each class of octcd's is also the
built-in it refines, so that ``except ValueError`` still catches a bad argument.

Messages name parameters by their keyword (``max_gap``), never by a command-line flag.
"""

from __future__ import annotations

from typing import Optional

__all__ = [
    "OctcdError",
    "InputError",
    "DataError",
    "LimitError",
    "SolverError",
    "ComputationError",
    "NoNetPowerError",
]


class OctcdError(Exception):
    """Every error of octcd's own."""


class InputError(OctcdError, ValueError):
    """A bad argument, or a bad combination of arguments: ``param`` is the keyword it is about
    (``None`` when the message names what it is about itself)."""

    param: Optional[str] = None


class DataError(OctcdError, ValueError):
    """Bad data: the current record (arrays, a file's content) or a scenario file; the message
    names the file, and the line and column where known."""


class LimitError(OctcdError, MemoryError):
    """The machine cannot do what was asked: the process's address-space limit, threads that
    cannot start. The message says what it would need."""


class SolverError(OctcdError, RuntimeError):
    """Clarabel stopped without a usable solution: ``status`` is its status
    (``MaxIterations``, ``PrimalInfeasible``, ...)."""

    status: Optional[str] = None


class ComputationError(OctcdError, RuntimeError):
    """A computation stopped without an answer (an optimizer's failure)."""


class NoNetPowerError(ComputationError):
    """No design of the box makes net power on the record: the water is too slow, or the band
    too shallow, to pay for the pumping (the command line's exit status 3). The message gives
    the best net power found; a search never answers with the box's heaviest corner."""
