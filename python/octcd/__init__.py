"""octcd from Python: control co-design of buoyancy-controlled ocean current turbines.

A layer over the Rust library (the extension module ``octcd._octcd``): every function maps its
keyword arguments to the library's typed request for its command, which checks every rule, and
runs the same command as the ``octcd`` binary, so that the defaults, the rules and the limits
are the command line's, each parameter named by its keyword. The API is documented in the
repository's ``docs/python.md``; the model, with its units, in ``docs/model.md``.

Errors are the classes of :mod:`octcd.errors` (``InputError``, a ``ValueError``, for a bad
argument, raised where the object is built; ``DataError`` for bad data; ``LimitError``,
``SolverError``, ``ComputationError``), ``FileNotFoundError`` and the other ``OSError``\\ s for
files, and ``KeyboardInterrupt`` on Ctrl-C, which stops every long call.
"""

from __future__ import annotations

from typing import List, Tuple

from . import _octcd, errors
from ._design import MASS_FIELDS, PAPER_VARS, Design, MassBreakdown
from ._fields import CurrentField, default_field, read_currents
from ._planning import Planner, PlanResult, plan, soft
from ._results import Certificate, ExactPoint, MethodRun, OptimizeResult, PolishResult, SensitivityResult
from ._search import certify, mass, optimize, polish, sensitivity
from ._sweep import sweep, sweep_site

__version__: str = _octcd.__version__

#: A sweep's per-site quantities, as (name, long_name, units), in the order of ``sweep.nc``.
SWEEP_QUANTITIES: List[Tuple[str, str, str]] = list(_octcd.quantities())
#: A site's statuses, as (word, label), in the order of the ``status`` codes.
SWEEP_STATUSES: List[Tuple[str, str]] = list(_octcd.statuses())

__all__ = [
    "CurrentField",
    "Design",
    "ExactPoint",
    "MassBreakdown",
    "MASS_FIELDS",
    "PlanResult",
    "Planner",
    "MethodRun",
    "OptimizeResult",
    "PolishResult",
    "Certificate",
    "SensitivityResult",
    "errors",
    "read_currents",
    "default_field",
    "plan",
    "soft",
    "polish",
    "optimize",
    "certify",
    "sensitivity",
    "mass",
    "sweep",
    "sweep_site",
    "PAPER_VARS",
    "SWEEP_QUANTITIES",
    "SWEEP_STATUSES",
]
