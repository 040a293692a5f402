//! What a run reports: the `plan` result as JSON (CONTRACT "plan --json"), as a short human
//! summary, and its path as CSV.

use serde::Serialize;
use std::fmt::Write as _;

use crate::cells::Cells;
use crate::currents::CurrentField;
use crate::model::{Design, MassBreakdown};
use crate::plan::{PathSummary, PlannerKind, step_powers};

/// Seconds spent reading the data and in the planner itself (cells + recursion + path).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Timing {
    /// Reading and validating the current data, s.
    pub load: f64,
    /// Building the cells, planning and evaluating the path, s.
    pub plan: f64,
}

/// One step of a planned path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathPoint {
    /// Hours since the first step.
    pub time_h: f64,
    /// The time stamp as written in the data.
    pub time: String,
    /// Depth, m.
    pub depth_m: f64,
    /// Current speed at that depth, m/s.
    pub speed_m_s: f64,
    /// Fill fraction needed to hold the cell.
    pub fill_fraction: f64,
    /// Whether the step is in the envelope (MODEL §5).
    pub in_envelope: bool,
    /// Generated power, kW.
    pub p_oct_kw: f64,
    /// Pumping to hold depth, kW.
    pub p_hd_kw: f64,
    /// Pumping to change depth, kW.
    pub p_cd_kw: f64,
    /// Net power, kW.
    pub p_net_kw: f64,
}

/// The result of `octcd plan`: the CONTRACT fields and a few more.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport {
    /// Where the current data came from.
    pub currents: String,
    /// The design evaluated.
    pub design: Design,
    /// Its masses, kg.
    pub mass_kg: MassBreakdown,
    /// `dp` or `mpc`.
    pub planner: &'static str,
    /// MPC window in steps; for the DP, the whole horizon K.
    pub horizon: usize,
    /// Number of planning depths.
    pub depths: usize,
    /// Number of time steps K.
    pub steps: usize,
    /// Time step, h.
    pub dt_h: f64,
    /// P(upsilon), kW.
    pub mean_net_power_kw: f64,
    /// Mean P_OCT, kW.
    pub mean_generated_kw: f64,
    /// Mean P_HD, kW.
    pub mean_hold_pump_kw: f64,
    /// Mean P_CD, kW.
    pub mean_change_pump_kw: f64,
    /// P(upsilon) / m_t(upsilon), kW/kg.
    pub power_to_weight_kw_per_kg: f64,
    /// Steps with no feasible cell (MODEL §5).
    pub out_of_envelope_steps: usize,
    /// Moves beyond the slew limit, made where no move within it was possible (MODEL §6).
    pub slew_overrides: usize,
    /// Seconds.
    pub timing_s: Timing,
    /// The path, one point per step.
    pub path: Vec<PathPoint>,
}

/// What [`PlanReport::new`] needs besides the cells and the path.
pub struct PlanContext<'a> {
    /// Where the current data came from.
    pub currents: &'a str,
    /// The field the cells were built from (for the time labels).
    pub field: &'a CurrentField,
    /// The design.
    pub design: Design,
    /// Its masses.
    pub mass: MassBreakdown,
    /// The planner that made the path.
    pub planner: PlannerKind,
    /// Timings.
    pub timing: Timing,
}

impl PlanReport {
    /// Collects the report of `path` on `cells`.
    pub fn new(
        context: PlanContext<'_>,
        cells: &Cells<'_>,
        path: &[usize],
        summary: &PathSummary,
    ) -> Self {
        let horizon = match context.planner {
            PlannerKind::Dp => cells.steps,
            PlannerKind::Mpc { horizon_steps } => horizon_steps,
        };
        let points = step_powers(cells, path)
            .enumerate()
            .map(|(k, p)| {
                let cell = cells.at(k, path[k]);
                PathPoint {
                    time_h: context.field.times_h[k],
                    time: context.field.time_labels[k].clone(),
                    depth_m: cells.grid.depths_m[path[k]],
                    speed_m_s: cells.grid.speed_m_s[cell],
                    fill_fraction: cells.fill_fraction[cell],
                    in_envelope: cells.in_envelope[k],
                    p_oct_kw: p.p_oct_kw,
                    p_hd_kw: p.p_hd_kw,
                    p_cd_kw: p.p_cd_kw,
                    p_net_kw: p.net_kw(),
                }
            })
            .collect();
        PlanReport {
            currents: context.currents.to_string(),
            design: context.design,
            mass_kg: context.mass,
            planner: context.planner.name(),
            horizon,
            depths: cells.depth_count(),
            steps: cells.steps,
            dt_h: cells.grid.dt_h,
            mean_net_power_kw: summary.mean_net_power_kw,
            mean_generated_kw: summary.mean_generated_kw,
            mean_hold_pump_kw: summary.mean_hold_pump_kw,
            mean_change_pump_kw: summary.mean_change_pump_kw,
            power_to_weight_kw_per_kg: summary.mean_net_power_kw / context.mass.total_kg,
            out_of_envelope_steps: cells.out_of_envelope_steps(),
            slew_overrides: summary.slew_overrides,
            timing_s: context.timing,
            path: points,
        }
    }

    /// A short readable summary.
    pub fn human(&self) -> String {
        let planner = match self.planner {
            "dp" => "exact DP (full horizon)".to_string(),
            _ => format!("MPC, horizon {} steps", self.horizon),
        };
        let (d, m) = (&self.design, &self.mass_kg);
        let mut s = String::new();
        let _ =
            writeln!(s, "currents   {} ({} steps of {} h)", self.currents, self.steps, self.dt_h);
        let _ = writeln!(s, "planner    {planner}, {} depths", self.depths);
        let _ = writeln!(
            s,
            "design     rotor {:.3} m, generator {:.1} kW, tanks 2 x {:.3} m3",
            d.rotor_diameter_m, d.generator_rating_kw, d.tank_volume_m3
        );
        let _ = writeln!(
            s,
            "mass       rotor {:.0} kg, generator {:.0} kg, tanks {:.0} kg, total {:.0} kg",
            m.rotor_kg, m.generator_kg, m.tanks_kg, m.total_kg
        );
        let _ = writeln!(
            s,
            "power      generated {:.2} kW - hold pumping {:.2} kW - depth-change pumping {:.2} kW = net {:.2} kW",
            self.mean_generated_kw,
            self.mean_hold_pump_kw,
            self.mean_change_pump_kw,
            self.mean_net_power_kw
        );
        let _ = writeln!(s, "P/m_t      {:.4e} kW/kg", self.power_to_weight_kw_per_kg);
        let _ = write!(
            s,
            "envelope   {} of {} steps out of envelope",
            self.out_of_envelope_steps, self.steps
        );
        if self.slew_overrides > 0 {
            let _ = write!(
                s,
                "; {} moves over the slew limit (no move within it)",
                self.slew_overrides
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "time       load {:.1} ms, plan {:.3} ms",
            self.timing_s.load * 1e3,
            self.timing_s.plan * 1e3
        );
        s
    }

    /// The path as CSV, one row per step.
    pub fn path_csv(&self) -> String {
        let mut s = String::from(
            "time_h,time,depth_m,speed_m_s,fill_fraction,in_envelope,p_oct_kw,p_hd_kw,p_cd_kw,p_net_kw\n",
        );
        for p in &self.path {
            let _ = writeln!(
                s,
                "{},{},{},{:.6},{:.6},{},{:.6},{:.6},{:.6},{:.6}",
                p.time_h,
                p.time,
                p.depth_m,
                p.speed_m_s,
                p.fill_fraction,
                p.in_envelope,
                p.p_oct_kw,
                p.p_hd_kw,
                p.p_cd_kw,
                p.p_net_kw
            );
        }
        s
    }
}
