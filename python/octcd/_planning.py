"""The inner loop: :class:`Planner` (a field and the parameters of ``octcd plan``, opened
once), and :func:`plan` and :func:`soft`, which keep the planners they make (docs/python.md,
"The inner loop")."""

from __future__ import annotations

import os
import threading
from typing import Any, Dict, Iterable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _octcd
from ._design import NAMES, PAPER_VARS, Design, design_values, var_names
from ._fields import CurrentField, default_field, extension_field
from ._kwargs import parameters, request
from .errors import InputError

PlanResult = _octcd.PlanResult

#: What a design argument may be: a :class:`Design`, or the values of some variables.
DesignLike = Union[Design, Sequence[float], np.ndarray]
PathLike = Union[str, "os.PathLike[str]"]

_PAPER_INDEX = tuple(NAMES.index(n) for n in PAPER_VARS)
# The indices of the variable lists met so far (only valid ones are kept: a few).
_INDICES: Dict[Any, Tuple[int, ...]] = {}


def _index(vars: Optional[Iterable[str]]) -> Tuple[int, ...]:
    """The indices of ``vars`` (default the paper's three) in the order of every design vector."""
    if vars is None:
        return _PAPER_INDEX
    key = vars if isinstance(vars, (str, tuple)) else tuple(vars)
    index = _INDICES.get(key)
    if index is None:
        index = _INDICES[key] = tuple(NAMES.index(n) for n in var_names(key))
    return index


class Planner:
    """A current field and the parameters of ``octcd plan``, read once, to plan many designs on.

    Making one checks every parameter, reads the scenario and puts the field on the planning
    grid (a bad argument raises :class:`~octcd.errors.InputError` here); :meth:`plan` and
    :meth:`soft` then only plan the design they are given: the way to call the inner loop from
    an optimizer. (:func:`plan` and :func:`soft` keep the planners they made, so that calling
    them again with the same field and settings costs no more.)

    Args:
        field: the :class:`CurrentField` (default the embedded record).
        design: the default design, and the base of partial designs (a :class:`Design`, or the
            values of d, pg, nu with the cable the scenario's; default the scenario's, or the
            baseline).
        planner: ``"dp"``, ``"mpc"`` (the default), ``"relaxed"``, ``"soft"`` or ``"hold"``:
            what :meth:`plan` runs (:meth:`soft` always runs the soft DP, and refuses
            ``"hold"``).
        hold_depth: the depth ``planner="hold"`` holds, m (default a single-depth record's
            one depth; docs/model.md §7).
        horizon: the MPC window, steps (default 2).
        depths: planning depths from z_min to z_max (default 17).
        scenario: a TOML scenario file, read here: a later change to it is not seen.
        generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw: the
            smoothing of the relaxation and the soft DP.
        band, seabed: the operating depth band (z_min, z_max) and the seabed's depth at
            the anchor, m (default the scenario's, else 50 to 150 m and 325 m).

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
        design: Optional[DesignLike] = None,
        *,
        planner: Optional[str] = None,
        hold_depth: Optional[float] = None,
        horizon: Optional[int] = None,
        depths: Optional[int] = None,
        scenario: Optional[PathLike] = None,
        generator_smoothing_kw: Optional[float] = None,
        fill_smoothing: Optional[float] = None,
        weight_penalty_kw: Optional[float] = None,
        temperature_kw: Optional[float] = None,
        band: Optional[Tuple[float, float]] = None,
        seabed: Optional[float] = None,
    ):
        asked = request(**parameters(locals(), "self", "field"))
        self._planner = _octcd.Planner(extension_field(field), asked)
        self._base: Tuple[float, ...] = tuple(self._planner.default_design)
        self.design = Design(*self._base)
        self.last_work_s = 0.0

    def _values(self, design: Optional[DesignLike], index: Sequence[int]) -> Optional[list]:
        """Every variable of ``design``: a :class:`Design`, or the values of the variables at
        ``index``, the others the default design's."""
        if design is None:
            return None
        if isinstance(design, Design):
            return list(design.values())
        x = np.ravel(design).tolist()
        if len(x) != len(index):
            names = ",".join(NAMES[i] for i in index)
            e = InputError(f"design: {len(x)} values for the {len(index)} variables {names}")
            e.param = "design"
            raise e
        values = list(self._base)
        for i, value in zip(index, x):
            values[i] = float(value)
        return values

    def plan(self, design: Optional[DesignLike] = None, *, report: bool = False) -> PlanResult:
        """Plans ``design`` (a :class:`Design` or the values of d, pg, nu, in their units;
        default the planner's design) with the planner's settings, as ``octcd plan``.

        ``report``: also keep ``plan --json`` whole, as ``result.report``.
        """
        result = self._planner.plan(self._values(design, _PAPER_INDEX), report)
        self.last_work_s = result.work_s
        return result

    def soft(
        self,
        design: Optional[DesignLike] = None,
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
            e = InputError(f"objective: `power` or `power_to_weight`, not `{objective}`")
            e.param = "objective"
            raise e
        if design is None or isinstance(design, Design):
            out = self._planner.soft(self._values(design, index), None, index)
        else:
            out = self._planner.soft(None, design if getattr(design, "ndim", 1) == 1 else np.ravel(design), index)
        self.last_work_s = out[6]
        if objective == "power":
            return out[0], out[1]
        return out[4], out[5]

    def _soft(self, values: Optional[list], index: Sequence[int]) -> tuple:
        """The soft DP's whole answer at every variable's ``values``: S, dS, m_t, dm_t, S/m_t
        and its gradient, each gradient over the variables at ``index``, and the seconds of
        its work."""
        return self._planner.soft(values, None, index)

    def __repr__(self) -> str:
        return f"Planner({self.design})"


# At most this many planners are kept per field by plan() and soft() (the oldest dropped).
_PLANNERS_PER_FIELD = 4
_PLANNERS_LOCK = threading.Lock()


def _planner_for(field: Optional[CurrentField], settings: Dict[str, Any]) -> Planner:
    """The planner of ``field`` with the keyword arguments ``settings`` of :class:`Planner`,
    kept on the field by the first call; a scenario file is keyed by its path and its
    modification too, so that a changed file is read again. Read without the lock (a dict's
    get is atomic), changed with it."""
    owner = field if field is not None else default_field()
    key: tuple = tuple(settings.values())
    try:
        scenario = settings.get("scenario")
        if scenario is not None:
            stat = os.stat(scenario)
            key += ((os.path.abspath(scenario), stat.st_mtime_ns, stat.st_size, stat.st_ino),)
        planner = owner._planners.get(key)
        if planner is not None:
            return planner
    except (AttributeError, TypeError, OSError, ValueError):
        pass
    extension_field(owner)  # an InputError naming what came instead of a field
    planner = Planner(owner, **settings)  # the request names a bad setting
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


def plan(
    field: Optional[CurrentField] = None,
    design: Optional[DesignLike] = None,
    *,
    planner: Optional[str] = None,
    hold_depth: Optional[float] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[PathLike] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
    report: bool = False,
) -> PlanResult:
    """Plans ``design`` on ``field`` (default the embedded record) as ``octcd plan``.

    Args:
        planner: ``"dp"``, ``"mpc"`` (the default), ``"relaxed"``, ``"soft"`` or ``"hold"``
            (the turbine held at one depth: the planner of a single-depth record).
        hold_depth: the depth ``planner="hold"`` holds, m (default a single-depth record's
            one depth).
        horizon: the MPC window, steps (default 2).
        depths: planning depths from z_min to z_max (default 17).
        scenario: a TOML scenario file.
        generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw: the
            smoothing of the relaxation and the soft DP.
        band, seabed: the operating depth band (z_min, z_max) and the seabed's depth at
            the anchor, m (default the scenario's, else 50 to 150 m and 325 m).
        report: also keep ``plan --json`` whole, as ``result.report``.

    The scenario read and the field on the planning grid are kept for the next call with the
    same field and settings (:class:`Planner`).
    """
    held = _planner_for(field, parameters(locals(), "field", "design", "report"))
    return held.plan(design, report=report)


def soft(
    field: Optional[CurrentField],
    design: Optional[DesignLike] = None,
    *,
    vars: Optional[Iterable[str]] = None,
    objective: str = "power",
    depths: Optional[int] = None,
    scenario: Optional[PathLike] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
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
    settings = dict(planner="soft", **parameters(locals(), "field", "design", "vars", "objective"))
    _index(vars)  # a bad variable is refused before anything is read
    return _planner_for(field, settings).soft(design, vars=vars, objective=objective)


__all__ = ["Planner", "PlanResult", "plan", "soft", "design_values"]
