"""octcd's inner loop as an OpenMDAO component (docs/python.md, "OpenMDAO").

``PlannerComp`` takes the free design variables as inputs and gives the turbine's mean net
power ``P`` (kW), its total mass ``m_t`` (kg) and ``P_per_m_t`` (kW/kg), with analytic
partials from the soft DP (docs/model.md §7.2): one soft solve gives the value and its exact
gradient with respect to the design, so that a gradient-based driver (``ScipyOptimizeDriver``
with SLSQP, say) can embed the path planning in a larger model.
"""

from __future__ import annotations

from typing import Optional, Tuple

import openmdao.api as om

from ._design import NAMES, PAPER_VARS, TABLE, Design, var_names
from ._fields import CurrentField
from ._planning import Planner

# OpenMDAO's spelling of the design variables' units.
_UNITS = {"m": "m", "kW": "kW", "m3": "m**3"}


class PlannerComp(om.ExplicitComponent):
    """The inner loop at a design: ``P``, ``m_t`` and ``P_per_m_t`` of the free variables.

    Options:
        field: the :class:`octcd.CurrentField` (default the embedded record).
        vars: the free variables, the component's inputs (default d, pg, nu), in their units
            (m, kW, m**3).
        design: the values of the variables held, and the inputs' defaults (default the
            scenario's design, or the baseline).
        power: ``"soft"`` (default): ``P`` is the soft DP's smooth value, consistent with its
            partials; ``"exact"``: ``P`` is the exact planner's (``planner``), the partials
            still the soft DP's, a smooth surrogate of a piecewise-smooth function.
        planner, horizon: the exact planner, for ``power="exact"`` (default the MPC, T = 2).
        depths, scenario, temperature_kw, generator_smoothing_kw, fill_smoothing: as
            :func:`octcd.soft`.

    The scenario is read and the field put on the planning grid once, in ``setup``
    (an :class:`octcd.Planner`).
    """

    def initialize(self):
        self.options.declare("field", default=None, allow_none=True, desc="the current field (default the embedded record)")
        self.options.declare("vars", default=PAPER_VARS, desc="the free design variables")
        self.options.declare("design", default=None, allow_none=True, desc="the held variables' values")
        self.options.declare("power", default="soft", values=("soft", "exact"), desc="P from the soft DP or the exact planner")
        self.options.declare("planner", default=None, allow_none=True, values=(None, "dp", "mpc"))
        self.options.declare("horizon", default=None, allow_none=True)
        self.options.declare("depths", default=None, allow_none=True)
        self.options.declare("scenario", default=None, allow_none=True)
        self.options.declare("temperature_kw", default=None, allow_none=True)
        self.options.declare("generator_smoothing_kw", default=None, allow_none=True)
        self.options.declare("fill_smoothing", default=None, allow_none=True)
        self._last: Optional[Tuple[list, tuple]] = None

    def setup(self):
        names = var_names(self.options["vars"])
        o = self.options
        field = o["field"]
        if field is not None and not isinstance(field, CurrentField):
            raise TypeError(f"PlannerComp: field is a CurrentField, not {type(field).__name__}")
        self._names = names
        self._index = [NAMES.index(n) for n in names]
        # One planner for the whole run: the scenario read and the field put on the planning
        # grid once. With power="soft" no exact planner runs, so none is asked for.
        self._planner = Planner(field, o["design"], planner=o["planner"] if o["power"] == "exact" else "soft",
                                horizon=o["horizon"], depths=o["depths"], scenario=o["scenario"],
                                temperature_kw=o["temperature_kw"],
                                generator_smoothing_kw=o["generator_smoothing_kw"],
                                fill_smoothing=o["fill_smoothing"])
        values = self._planner.design.to_array(names)
        for name, value in zip(names, values):
            var = TABLE[NAMES.index(name)]
            self.add_input(name, val=value, units=_UNITS.get(var.unit, var.unit), desc=var.field)
        self.add_output("P", units="kW", desc="mean net power (soft DP or exact planner)")
        self.add_output("m_t", units="kg", desc="total mass")
        self.add_output("P_per_m_t", units="kW/kg", desc="power-to-weight")
        self.declare_partials(["P", "m_t", "P_per_m_t"], list(names))

    def _values(self, inputs) -> list:
        """Every design variable's value at the inputs, the held ones the planner's design."""
        values = list(self._planner._base)
        for i, name in zip(self._index, self._names):
            values[i] = float(inputs[name][0])
        return values

    def _soft(self, inputs) -> tuple:
        """The soft solve at the inputs, kept for the partials at the same point."""
        values = self._values(inputs)
        if self._last is None or self._last[0] != values:
            self._last = (values, self._planner._soft(values, self._index))
        return self._last[1]

    def compute(self, inputs, outputs):
        value, _, mass_kg, _, ptw, _, _ = self._soft(inputs)
        if self.options["power"] == "exact":
            result = self._planner.plan(Design(*self._values(inputs)))
            value, ptw = result.mean_net_power_kw, result.power_to_weight_kw_per_kg
        outputs["P"] = value
        outputs["m_t"] = mass_kg
        outputs["P_per_m_t"] = ptw

    def compute_partials(self, inputs, partials):
        _, gradient, _, mass_gradient, _, ptw_gradient, _ = self._soft(inputs)
        for i, name in enumerate(self._names):
            partials["P", name] = gradient[i]
            partials["m_t", name] = mass_gradient[i]
            partials["P_per_m_t", name] = ptw_gradient[i]
