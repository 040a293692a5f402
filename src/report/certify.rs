//! `octcd certify`'s report (docs/cli.md "certify --json"): the certificate, the seeding runs
//! and the box searched.

use super::{Report, box_human, design_human};
use crate::codesign::certify::{self, Certificate};
use crate::codesign::methods::MethodRun;
use crate::model::DesignBox;
use crate::plan::PlannerKind;

/// What `octcd certify` reports: the certificate and the seeding runs.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CertifyReport {
    /// Where the current data came from.
    pub currents: String,
    /// The certificate (docs/cli.md fields at the top level).
    #[serde(flatten)]
    pub certificate: Certificate,
    /// The methods that seeded the incumbent, each verified exactly.
    pub seeds: Vec<MethodRun>,
    /// The box searched (`--bounds`, the scenario's `[bounds]`, else 0.1-1.1 x base); the
    /// held variables sit at the design's values.
    pub bounds: DesignBox,
    /// With `--planner hold`: the depth held, m (docs/model.md §7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_depth_m: Option<f64>,
}

impl CertifyReport {
    /// A short summary: the bound, the best design, the gap, where the bound holds.
    pub fn human(&self) -> String {
        let c = &self.certificate;
        let d = &c.best.design;
        let mut s = format!(
            "certify {} over {} on {} ({})\n",
            c.vars,
            box_human(&self.bounds, &c.vars),
            self.currents,
            match self.hold_depth_m {
                Some(z) => format!("held at {} m, without depth control", crate::input::approx(z)),
                None => c.objective.to_string(),
            }
        );
        for r in &self.seeds {
            s += &format!(
                "seed       {}: {:.6e} kW/kg\n",
                r.label(),
                r.best.power_to_weight_kw_per_kg
            );
        }
        s += &format!(
            "bound      no design in the box has P/m_t above {:.6e} kW/kg ({:.4} W/kg)\n",
            c.upper_bound_kw_per_kg,
            1000.0 * c.upper_bound_kw_per_kg
        );
        let m = c.best.metrics();
        s += &format!(
            "best       {}: P {:.2} kW, P/m_t {:.6e} kW/kg ({:.4} W/kg), {}\n",
            design_human(d),
            c.best.power_kw,
            c.best.power_to_weight_kw_per_kg,
            m.power_to_weight_w_per_kg,
            m.human()
        );
        s += &format!(
            "gap        {:.4}% ({}; tolerance {}%)\n",
            100.0 * c.gap,
            if c.converged {
                "converged".to_string()
            } else {
                format!("stopped by {}", c.stopped_by)
            },
            crate::input::approx(100.0 * c.tolerance)
        );
        if matches!(c.objective, PlannerKind::Mpc { .. }) && c.slew_limit_may_bind {
            s += &format!(
                "holds      for the MPC objective wherever its path uses no slew override; the best design's path uses {}\n",
                c.best_slew_overrides
            );
        }
        let limit = match c.stopped_by {
            // An even limit cannot be reached: the root, then two boxes per split.
            certify::StopReason::BoxLimit if c.boxes < c.max_boxes => format!(
                " (the limit {} allows {}: the root, then two per split)",
                c.max_boxes, c.boxes
            ),
            _ => String::new(),
        };
        s += &format!(
            "search     {} boxes{limit}, {} exact evaluations, {:.2} s\n",
            c.boxes, c.inner_evaluations, c.wall_s
        );
        s
    }
}

impl Report for CertifyReport {
    const JSON_NAME: &'static str = "certify.json";

    fn human(&self) -> String {
        CertifyReport::human(self)
    }
}
