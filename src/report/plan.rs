//! `octcd plan`'s report (docs/cli.md "plan --json"): its numbers, its path and what the
//! relaxation or the soft DP add.
//!
//! The plan's path is never held as rows: [`PathRows`] keeps the cells and the depth indices and
//! makes each row as it is serialized, so a report of 10 million cells costs no more memory than
//! the plan itself, and the JSON and CSV go straight to their writer.

use std::fmt::Write as _;

use serde::Serialize;
use serde::ser::SerializeSeq;

use super::{Report, Writes, design_human, energy_basis};
use crate::cells::Cells;
use crate::codesign::DesignVar;
use crate::field::CurrentField;
use crate::model::{Design, DesignVector, MassBreakdown, Metrics};
use crate::plan::{PathSummary, step_powers};
use crate::scenario::PlannerName;
use crate::soft::SoftSettings;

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
pub struct PathPoint<'a> {
    /// Hours since the first step.
    pub time_h: f64,
    /// The time stamp as written in the data.
    pub time: &'a str,
    /// Depth, m.
    pub depth_m: f64,
    /// Current speed at that depth, m/s.
    pub speed_m_s: f64,
    /// Fill fraction needed to hold the cell.
    pub fill_fraction: f64,
    /// Whether the step is in the envelope (docs/model.md §5).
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

/// The result of `octcd plan`: its numbers and its path, as docs/cli.md gives them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanReport<'a> {
    /// Every number but the path, at the top level.
    #[serde(flatten)]
    pub summary: PlanSummary,
    /// The path, one point per step, made as it is serialized.
    pub path: PathRows<'a>,
}

/// The numbers of `octcd plan` but its path: the docs/cli.md fields and a few more. Owns what
/// it holds, so that it outlives the cells (the Python package keeps it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanSummary {
    /// Where the current data came from.
    pub currents: String,
    /// The design evaluated.
    pub design: Design,
    /// Its masses, kg.
    pub mass_kg: MassBreakdown,
    /// `dp`, `mpc`, `relaxed`, `soft` or `hold`.
    pub planner: PlannerName,
    /// With `--planner hold`: the depth held, m (docs/model.md §7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hold_depth_m: Option<f64>,
    /// MPC window in steps; for the DP (and the relaxed and soft planners), the whole horizon K.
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
    /// W/kg, AEP and capacity factor of P (docs/model.md §8.2), fields at the top level.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// Steps with no feasible cell (docs/model.md §5).
    pub out_of_envelope_steps: usize,
    /// Moves beyond the slew limit, made where no move within it was possible (docs/model.md §6).
    pub slew_overrides: usize,
    /// The seabed's depth H the plan used, m.
    pub seabed_depth_m: f64,
    /// Where it came from: `--seabed`, the scenario, the data file, or the defaults.
    pub seabed_source: String,
    /// Seconds.
    pub timing_s: Timing,
    /// With `--planner relaxed`: the relaxation's values (docs/cli.md fields at the top level).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub relaxed: Option<RelaxedReport>,
    /// With `--planner soft`: the soft DP's values (docs/cli.md fields at the top level).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub soft: Option<SoftReport>,
}

/// A planned path and what its rows are made of: serialized as a sequence of [`PathPoint`]s,
/// each made when it is written.
#[derive(Debug, Clone, PartialEq)]
pub struct PathRows<'a> {
    /// The cells the path was planned on.
    cells: Cells<'a>,
    /// The field of the cells, for the time stamps.
    field: &'a CurrentField,
    /// Depth index at each step.
    path: Vec<usize>,
}

impl<'a> PathRows<'a> {
    /// The rows of `path` on `cells` (one depth index per step), timed by `field`.
    pub fn new(cells: Cells<'a>, field: &'a CurrentField, path: Vec<usize>) -> PathRows<'a> {
        PathRows { cells, field, path }
    }

    /// Number of rows: the steps.
    pub fn len(&self) -> usize {
        self.path.len()
    }

    /// Whether the path has no step.
    pub fn is_empty(&self) -> bool {
        self.path.is_empty()
    }

    /// The rows, one per step.
    pub fn points(&self) -> impl Iterator<Item = PathPoint<'_>> + '_ {
        let (cells, path) = (&self.cells, &self.path);
        step_powers(cells, path).enumerate().map(move |(k, p)| {
            let cell = cells.at(k, path[k]);
            PathPoint {
                time_h: self.field.times_h[k],
                time: &self.field.time_labels[k],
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
    }
}

impl Serialize for PathRows<'_> {
    /// As a sequence of [`PathPoint`]s, made one at a time.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.len()))?;
        for point in self.points() {
            seq.serialize_element(&point)?;
        }
        seq.end()
    }
}

/// What `plan --planner relaxed` adds (docs/cli.md): the LP bound, the smoothed value and its
/// gradient, and the exact DP value at the same design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RelaxedReport {
    /// LP optimum (lambda = 0, no smoothing), kW: >= the exact DP value.
    pub bound_kw: f64,
    /// Value of the smoothed relaxation, kW.
    pub smoothed_kw: f64,
    /// Gradient of `smoothed_kw` by the envelope theorem.
    pub gradient: GradientReport,
    /// The exact full-horizon DP value at the same design, kW.
    pub exact_dp_kw: f64,
    /// The two Clarabel solves: overall status (the worse), iterations and time summed.
    pub solver: SolverReport,
}

/// What `plan --planner soft` adds (docs/cli.md): the soft value and its gradient, the exact DP
/// value (the path's), and the smoothing used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoftReport {
    /// The soft DP value S, kW (docs/model.md §7.2).
    pub soft_kw: f64,
    /// Gradient of `soft_kw`, from the cell marginals.
    pub gradient: GradientReport,
    /// The exact full-horizon DP value at the same design, kW.
    pub exact_dp_kw: f64,
    /// The smoothing of the soft DP.
    pub smoothing: SmoothingReport,
    /// Step transitions the log-space kernel computed (the rest: the factored kernel).
    pub log_kernel_steps: usize,
}

/// The soft DP's smoothing parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SmoothingReport {
    /// gamma, kW.
    pub temperature_kw: f64,
    /// mu, kW.
    pub generator_smoothing_kw: f64,
    /// tau, fill fraction.
    pub fill_smoothing: f64,
}

impl From<&SoftSettings> for SmoothingReport {
    fn from(s: &SoftSettings) -> Self {
        SmoothingReport {
            temperature_kw: s.temperature_kw,
            generator_smoothing_kw: s.generator_smoothing_kw,
            fill_smoothing: s.fill_smoothing,
        }
    }
}

/// d value / d(design): one key per design component, `{name}_kw_per_{unit}` (`d_kw_per_m`,
/// `pg_kw_per_kw`, `nu_kw_per_m3`, ...), in kW per unit of the component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientReport(pub DesignVector);

impl Serialize for GradientReport {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(DesignVar::COUNT))?;
        for var in DesignVar::ALL {
            map.serialize_entry(&var.gradient_key(), &self.0[var.index()])?;
        }
        map.end()
    }
}

impl GradientReport {
    /// The summary line of the gradient of `value`, e.g.
    /// `gradient   d soft/d(d, Pg, nu, L) = 12.34560 kW/m, ...`: a term per design variable.
    pub fn human(&self, value: &str) -> String {
        let symbols = DesignVar::ALL.map(DesignVar::symbol).join(", ");
        let parts = DesignVar::ALL
            .map(|var| format!("{:.5} kW/{}", self.0[var.index()], var.unit_ascii()))
            .join(", ");
        format!("gradient   d {value}/d({symbols}) = {parts}")
    }
}

impl From<DesignVector> for GradientReport {
    fn from(g: DesignVector) -> Self {
        GradientReport(g)
    }
}

/// One or more Clarabel solves.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverReport {
    /// `Solved`, or `AlmostSolved` if any solve was only almost solved.
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's own solve time, s.
    pub solve_s: f64,
    /// The LP bound's solve alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<Box<SolverReport>>,
    /// The smoothed solve alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothed: Option<Box<SolverReport>>,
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
    pub planner: PlannerName,
    /// Its window in steps (K for every planner but MPC).
    pub horizon: usize,
    /// Timings.
    pub timing: Timing,
    /// The seabed's depth, m, and where it came from ([`crate::session::Session::seabed_source`]).
    pub seabed: (f64, &'a str),
}

impl<'a> PlanReport<'a> {
    /// The report of `path` on `cells`, which it keeps to make the path's rows when they are
    /// written.
    pub fn new(
        context: PlanContext<'a>,
        cells: Cells<'a>,
        path: Vec<usize>,
        summary: &PathSummary,
    ) -> Self {
        let summary = PlanSummary {
            currents: context.currents.to_string(),
            design: context.design,
            mass_kg: context.mass,
            planner: context.planner,
            hold_depth_m: match context.planner {
                PlannerName::Hold => cells.grid.depths_m.first().copied(),
                _ => None,
            },
            horizon: context.horizon,
            depths: cells.depth_count(),
            steps: cells.steps,
            dt_h: cells.grid.dt_h,
            mean_net_power_kw: summary.mean_net_power_kw,
            mean_generated_kw: summary.mean_generated_kw,
            mean_hold_pump_kw: summary.mean_hold_pump_kw,
            mean_change_pump_kw: summary.mean_change_pump_kw,
            power_to_weight_kw_per_kg: summary.mean_net_power_kw / context.mass.total_kg,
            metrics: Metrics::of(&context.design, summary.mean_net_power_kw, context.mass.total_kg),
            out_of_envelope_steps: cells.out_of_envelope_steps(),
            slew_overrides: summary.slew_overrides,
            seabed_depth_m: context.seabed.0,
            seabed_source: context.seabed.1.to_string(),
            timing_s: context.timing,
            relaxed: None,
            soft: None,
        };
        PlanReport { summary, path: PathRows::new(cells, context.field, path) }
    }
}

impl PlanSummary {
    /// A short readable summary.
    pub fn human(&self) -> String {
        let planner = match self.planner {
            PlannerName::Dp => "exact DP (full horizon)".to_string(),
            PlannerName::Relaxed => "convex relaxation (Clarabel), rounded to the grid".to_string(),
            PlannerName::Soft => "soft DP (its value and gradient), exact DP path".to_string(),
            PlannerName::Mpc => format!("MPC, horizon {} steps", self.horizon),
            PlannerName::Hold => format!(
                "held at {} m, without depth control",
                crate::input::approx(self.hold_depth_m.unwrap_or(f64::NAN))
            ),
        };
        let (d, m) = (&self.design, &self.mass_kg);
        let mut s = String::new();
        let step = crate::field::step_words(self.dt_h);
        let _ = writeln!(s, "currents   {} ({} steps of {step})", self.currents, self.steps);
        let _ = writeln!(
            s,
            "seabed     {} m, from {}",
            crate::input::rounded(self.seabed_depth_m),
            self.seabed_source
        );
        match self.planner {
            PlannerName::Hold => writeln!(s, "planner    {planner}"),
            _ => writeln!(s, "planner    {planner}, {} depths", self.depths),
        }
        .ok();
        let _ = writeln!(s, "design     {}", design_human(d));
        let parts =
            DesignVar::ALL.map(|var| format!("{} {:.0} kg", var.part(), m.part_kg(var))).join(", ");
        let _ = writeln!(s, "mass       {parts}, total {:.0} kg", m.total_kg);
        let _ = writeln!(
            s,
            "power      generated {:.2} kW - hold pumping {:.2} kW - depth-change pumping {:.2} kW = net {:.2} kW",
            self.mean_generated_kw,
            self.mean_hold_pump_kw,
            self.mean_change_pump_kw,
            self.mean_net_power_kw
        );
        let _ = writeln!(
            s,
            "P/m_t      {:.4e} kW/kg ({:.4} W/kg)",
            self.power_to_weight_kw_per_kg, self.metrics.power_to_weight_w_per_kg
        );
        match self.mean_net_power_kw > 0.0 {
            true => writeln!(
                s,
                "energy     {} ({})",
                self.metrics.human(),
                energy_basis(self.steps as f64 * self.dt_h)
            ),
            // An AEP and a capacity factor of no (or negative) power say nothing true.
            false => writeln!(
                s,
                "energy     no net power (mean net power {} kW): the pumping costs at least what \
                 the current gives",
                crate::input::approx(self.mean_net_power_kw)
            ),
        }
        .ok();
        if let Some(r) = &self.relaxed {
            let gap = 100.0 * (r.bound_kw - r.exact_dp_kw) / r.exact_dp_kw.abs().max(1e-12);
            let _ = writeln!(
                s,
                "relaxed    LP bound {:.3} kW >= exact DP {:.3} kW (gap {gap:.3}%); smoothed {:.3} kW; rounded path above",
                r.bound_kw, r.exact_dp_kw, r.smoothed_kw
            );
            let _ = writeln!(s, "{}", r.gradient.human("smoothed"));
            let _ = writeln!(
                s,
                "solver     {} in {} iterations, {:.1} ms (LP and smoothed solves)",
                r.solver.status,
                r.solver.iterations,
                r.solver.solve_s * 1e3
            );
        }
        if let Some(r) = &self.soft {
            let m = &r.smoothing;
            let _ = writeln!(
                s,
                "soft       soft DP {:.3} kW, exact DP {:.3} kW (gamma {} kW, mu {} kW, tau {})",
                r.soft_kw,
                r.exact_dp_kw,
                crate::input::number(m.temperature_kw),
                crate::input::number(m.generator_smoothing_kw),
                crate::input::number(m.fill_smoothing)
            );
            let _ = writeln!(s, "{}", r.gradient.human("soft"));
        }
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
}

impl PlanReport<'_> {
    /// A short readable summary ([`PlanSummary::human`]).
    pub fn human(&self) -> String {
        self.summary.human()
    }

    /// Writes the path as CSV to `out`, one row per step, through a buffer.
    pub fn write_path_csv(&self, out: impl std::io::Write) -> Result<(), csv::Error> {
        let mut writer = csv::Writer::from_writer(std::io::BufWriter::new(out));
        for point in self.path.points() {
            writer.serialize(point)?;
        }
        writer.flush()?;
        Ok(())
    }
}

impl Report for PlanReport<'_> {
    const JSON_NAME: &'static str = "plan.json";

    fn human(&self) -> String {
        self.summary.human()
    }

    fn files(&self) -> Vec<(&'static str, Writes<'_>)> {
        vec![("path.csv", Box::new(|out| self.write_path_csv(out).map_err(super::csv_io)))]
    }
}
