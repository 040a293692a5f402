"""The typed results of the outer loop: each made from the command's report, which the
extension hands over as Python objects (no JSON text), the whole report kept as ``report``."""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Optional

import numpy as np

from ._design import FIELDS, Design
from ._frames import table


def _history(points: List[Dict[str, Any]]) -> Dict[str, np.ndarray]:
    keys = points[0].keys() if points else ()
    return {k: np.array([p[k] for p in points]) for k in keys}


@dataclasses.dataclass(frozen=True)
class ExactPoint:
    """A design evaluated by the exact planner: its mean net power P (kW), total mass m_t
    (kg), P/m_t (kW/kg and W/kg), annual energy (MWh) and capacity factor."""

    design: Design
    power_kw: float
    total_mass_kg: float
    power_to_weight_kw_per_kg: float
    power_to_weight_w_per_kg: float
    annual_energy_mwh: float
    capacity_factor: float

    @classmethod
    def from_report(cls, d: Dict[str, Any]) -> "ExactPoint":
        """The point of a report's ``{"design": ..., "power_kw": ..., ...}``."""
        return cls(
            design=Design.from_dict(d["design"]),
            power_kw=d["power_kw"],
            total_mass_kg=d["total_mass_kg"],
            power_to_weight_kw_per_kg=d["power_to_weight_kw_per_kg"],
            power_to_weight_w_per_kg=d["power_to_weight_w_per_kg"],
            annual_energy_mwh=d["annual_energy_mwh"],
            capacity_factor=d["capacity_factor"],
        )


@dataclasses.dataclass(frozen=True)
class MethodRun:
    """One outer method's run: its best design, verified by the exact planner, what it spent,
    and its history (numpy arrays: ``evaluations``, ``wall_s``, best
    ``best_power_to_weight_kw_per_kg`` so far)."""

    label: str
    method: str
    vars: str
    objective: str
    surrogate: Optional[str]
    best: ExactPoint
    before_polish: Optional[ExactPoint]
    inner_evaluations: int
    qp_solves: int
    soft_solves: int
    wall_s: float
    history: Dict[str, np.ndarray]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def from_report(cls, d: Dict[str, Any]) -> "MethodRun":
        """The run of one entry of a report's ``runs``."""
        before = d.get("before_polish")
        surrogate = d.get("surrogate")
        return cls(
            label=d.get("label", d["method"]),
            method=d["method"],
            vars=d["vars"],
            objective=str(d["objective"]),
            surrogate=surrogate,
            best=ExactPoint.from_report(d["best"]),
            before_polish=None if before is None else ExactPoint.from_report(before),
            inner_evaluations=d["inner_evaluations"],
            qp_solves=d.get("qp_solves", 0),
            soft_solves=d.get("soft_solves", 0),
            wall_s=d["wall_s"],
            history=_history(d.get("history", [])),
            report=d,
        )

    def history_frame(self) -> Any:
        """The history as a pandas DataFrame (``ImportError`` without pandas)."""
        return table(self.history, "history_frame()")


@dataclasses.dataclass(frozen=True)
class OptimizeResult:
    """``octcd optimize``: every method's run on the same box, and what they ran on."""

    runs: List[MethodRun]
    currents: str
    planner: str
    horizon: int
    depths: int
    record_h: float
    seed: int
    threads: int
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def from_report(cls, r: Dict[str, Any]) -> "OptimizeResult":
        """The result of an ``optimize`` report."""
        return cls([MethodRun.from_report(run) for run in r["runs"]], r["currents"], r["planner"],
                   r["horizon"], r["depths"], r["record_h"], r["seed"], r["threads"], r)

    @property
    def best(self) -> MethodRun:
        """The run that found the best P/m_t."""
        return max(self.runs, key=lambda r: r.best.power_to_weight_kw_per_kg)

    def to_pandas(self) -> Any:
        """One row per run: its label, its best design (one column per variable, by field) and
        values, what it spent (``ImportError`` without pandas)."""
        rows: Dict[str, List[Any]] = {"label": [], "inner_evaluations": [], "wall_s": []}
        for f in FIELDS + ("power_kw", "total_mass_kg", "power_to_weight_kw_per_kg"):
            rows[f] = []
        for r in self.runs:
            rows["label"].append(r.label)
            rows["inner_evaluations"].append(r.inner_evaluations)
            rows["wall_s"].append(r.wall_s)
            for f, v in r.best.design.to_dict().items():
                rows[f].append(v)
            rows["power_kw"].append(r.best.power_kw)
            rows["total_mass_kg"].append(r.best.total_mass_kg)
            rows["power_to_weight_kw_per_kg"].append(r.best.power_to_weight_kw_per_kg)
        return table(rows, "to_pandas()")


@dataclasses.dataclass(frozen=True)
class PolishResult:
    """The exact polish from a design: the design reached, evaluated exactly, the start, and
    the inner solves it took."""

    best: ExactPoint
    start: Design
    inner_evaluations: int
    wall_s: float

    @classmethod
    def from_report(cls, r: Dict[str, Any]) -> "PolishResult":
        """The result of the extension's polish."""
        return cls(ExactPoint.from_report(r["best"]), Design.from_dict(r["start"]),
                   r["inner_evaluations"], r["wall_s"])


@dataclasses.dataclass(frozen=True)
class Certificate:
    """``octcd certify``: no design in the box has P/m_t above ``upper_bound_kw_per_kg``; the
    best design found is within ``gap`` (relative) of it. ``history`` holds the bound and the
    incumbent after each batch of boxes, as numpy arrays; ``seeds`` the seeding runs."""

    upper_bound_kw_per_kg: float
    best: ExactPoint
    gap: float
    tolerance: float
    converged: bool
    stopped_by: str
    boxes: int
    max_boxes: int
    inner_evaluations: int
    wall_s: float
    vars: str
    history: Dict[str, np.ndarray]
    seeds: List[MethodRun]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def from_report(cls, r: Dict[str, Any]) -> "Certificate":
        """The certificate of a ``certify`` report."""
        return cls(
            upper_bound_kw_per_kg=r["upper_bound_kw_per_kg"],
            best=ExactPoint.from_report(r["best"]),
            gap=r["gap"],
            tolerance=r["tolerance"],
            converged=r["converged"],
            stopped_by=str(r["stopped_by"]),
            boxes=r["boxes"],
            max_boxes=r["max_boxes"],
            inner_evaluations=r["inner_evaluations"],
            wall_s=r["wall_s"],
            vars=r["vars"],
            history=_history(r.get("history", [])),
            seeds=[MethodRun.from_report(s) for s in r.get("seeds", [])],
            report=r,
        )

    def history_frame(self) -> Any:
        """The history as a pandas DataFrame (``ImportError`` without pandas)."""
        return table(self.history, "history_frame()")


def _flat(d: Dict[str, Any]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v))
        else:
            out[k] = v
    return out


@dataclasses.dataclass(frozen=True)
class SensitivityResult:
    """``octcd sensitivity``: each variable swept over ±span of the centre design, the others
    held. ``points`` holds one numpy array per column (``var``, ``change``, the design's
    values by field, ``power_kw``, ``total_mass_kg``, ``power_to_weight_kw_per_kg``, ...)."""

    centre: Design
    span: float
    points: Dict[str, np.ndarray]
    report: Dict[str, Any] = dataclasses.field(repr=False)

    @classmethod
    def from_report(cls, r: Dict[str, Any]) -> "SensitivityResult":
        """The result of a ``sensitivity`` report."""
        rows = [_flat(p) for p in r["points"]]
        columns = {k: np.array([row[k] for row in rows]) for k in (rows[0] if rows else {})}
        return cls(Design.from_dict(r["centre"]), r["span"], columns, r)

    def to_pandas(self) -> Any:
        """The points as a pandas DataFrame (``ImportError`` without pandas)."""
        return table(self.points, "to_pandas()")
