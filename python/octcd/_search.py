"""The outer loop and the masses: :func:`optimize`, :func:`polish`, :func:`certify`,
:func:`sensitivity` and :func:`mass`, each its command's typed request made of the keywords
(docs/python.md, "The outer loop")."""

from __future__ import annotations

from typing import Dict, Iterable, Optional, Sequence, Tuple, Union

from . import _octcd
from ._design import Design, MassBreakdown, design_values, var_names
from ._fields import CurrentField, extension_field
from ._kwargs import parameters, request
from ._planning import DesignLike, PathLike
from ._results import Certificate, OptimizeResult, PolishResult, SensitivityResult

Bounds = Dict[str, Tuple[float, float]]
Methods = Union[str, Sequence[str]]


def mass(design: Optional[DesignLike] = None, *, scenario: Optional[PathLike] = None) -> MassBreakdown:
    """The masses of ``design`` (default the scenario's), as ``octcd mass``."""
    _, masses = _octcd.mass(request(design=design, scenario=scenario))
    return MassBreakdown.from_dict(masses)


def optimize(
    field: Optional[CurrentField] = None,
    method: Methods = "all",
    *,
    vars: Optional[Iterable[str]] = None,
    design: Optional[DesignLike] = None,
    bounds: Optional[Bounds] = None,
    planner: Optional[str] = None,
    hold_depth: Optional[float] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[PathLike] = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
    progress: bool = False,
) -> OptimizeResult:
    """Searches the design box for the best P/m_t, as ``octcd optimize``.

    Args:
        method: ``"ga"``, ``"pso"``, ``"nelder-mead"``, ``"lbfgs"``, ``"bfgs"``, a list of
            them, or ``"all"``.
        vars: the free variables (default d, pg, nu); the others stay at ``design``'s.
        design: the start, and the values of the variables held (default the baseline).
        bounds: the box per variable, e.g. ``{"d": (18, 26)}``, in their units (default
            0.1-1.1 × base).
        planner: the exact planner that verifies every design, ``"mpc"``, ``"dp"`` or
            ``"hold"`` (the turbine held at one depth, docs/model.md §7).
        hold_depth: the depth ``planner="hold"`` holds, m (default a single-depth record's
            one depth).
        surrogate: ``"soft"`` (default) or ``"qp"``: the gradient methods' smooth objective.
        seed, threads, population, generations: the methods' settings (docs/cli.md).
        generator_smoothing_kw, fill_smoothing, weight_penalty_kw, temperature_kw: the
            surrogates' smoothing.
        progress: print the command line's progress lines on stderr.
    """
    asked = request(**parameters(locals(), "field", "progress"))
    return OptimizeResult.from_report(_octcd.optimize(extension_field(field), asked, progress))


def polish(
    field: Optional[CurrentField],
    design: DesignLike,
    *,
    vars: Optional[Iterable[str]] = None,
    bounds: Optional[Bounds] = None,
    planner: Optional[str] = None,
    hold_depth: Optional[float] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[PathLike] = None,
) -> PolishResult:
    """The exact polish the gradient methods end with (docs/model.md §8): a short Nelder-Mead
    on the exact P/m_t from ``design`` (a :class:`Design`, or the values of ``vars``) over
    ``vars`` in their box. After an optimizer of your own on :func:`soft`, it finishes the job
    as octcd's own L-BFGS does."""
    names = var_names(vars)
    asked = request(design=design_values(design, names), vars=list(names), bounds=bounds,
                    planner=planner, hold_depth=hold_depth, horizon=horizon, depths=depths,
                    scenario=scenario)
    return PolishResult.from_report(_octcd.polish(extension_field(field), asked))


def certify(
    field: Optional[CurrentField] = None,
    *,
    vars: Optional[Iterable[str]] = None,
    tolerance: Optional[float] = None,
    max_boxes: Optional[int] = None,
    time_limit_s: Optional[float] = None,
    seed_from: Optional[Methods] = None,
    design: Optional[DesignLike] = None,
    bounds: Optional[Bounds] = None,
    planner: Optional[str] = None,
    hold_depth: Optional[float] = None,
    horizon: Optional[int] = None,
    depths: Optional[int] = None,
    scenario: Optional[PathLike] = None,
    surrogate: Optional[str] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    population: Optional[int] = None,
    generations: Optional[int] = None,
    generator_smoothing_kw: Optional[float] = None,
    fill_smoothing: Optional[float] = None,
    weight_penalty_kw: Optional[float] = None,
    temperature_kw: Optional[float] = None,
    band: Optional[Tuple[float, float]] = None,
    seabed: Optional[float] = None,
    progress: bool = False,
) -> Certificate:
    """Branch and bound over the box (docs/model.md §8.1), as ``octcd certify``: a bound on
    the global optimum of P/m_t and the best design found, within ``tolerance`` of it unless a
    limit stopped the search first. ``seed_from`` names methods whose best designs seed it
    (with ``surrogate``, ``seed``, ``population`` and ``generations`` their settings)."""
    asked = request(**parameters(locals(), "field", "progress"))
    return Certificate.from_report(_octcd.certify(extension_field(field), asked, progress))


def sensitivity(
    field: Optional[CurrentField] = None,
    design: Optional[DesignLike] = None,
    *,
    span: Optional[float] = None,
    points: Optional[int] = None,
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
) -> SensitivityResult:
    """P/m_t as each design variable moves over ±``span`` (a fraction) of ``design`` in
    ``points`` steps, by the exact planner, as ``octcd sensitivity`` (the smoothing keywords
    are the scenario's overrides, checked as the command line checks them)."""
    asked = request(**parameters(locals(), "field"))
    return SensitivityResult.from_report(_octcd.sensitivity(extension_field(field), asked))


__all__ = ["mass", "optimize", "polish", "certify", "sensitivity", "Design"]
