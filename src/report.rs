//! What a run reports: the `plan` result as JSON (docs/cli.md "plan --json"), as a short human
//! summary, and its path as CSV.
//!
//! The plan's path is never held as rows: [`PathRows`] keeps the cells and the depth indices and
//! makes each row as it is serialized, so a report of 10 million cells costs no more memory than
//! the plan itself, and the JSON and CSV go straight to their writer.

use serde::Serialize;
use serde::ser::SerializeSeq;
use std::fmt::Write as _;

use crate::cells::Cells;
use crate::codesign::methods::{Method, MethodRun};
use crate::codesign::smoothed::SurrogateKind;
use crate::codesign::{DesignVar, VarSet};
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
    /// `dp`, `mpc`, `relaxed` or `soft`.
    pub planner: PlannerName,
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
    /// `gradient   d soft/d(d, Pg, nu) = 12.3456 kW/m, 0.00012 kW/kW, 0.1234 kW/m3`.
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
        };
        let (d, m) = (&self.design, &self.mass_kg);
        let mut s = String::new();
        let _ =
            writeln!(s, "currents   {} ({} steps of {} h)", self.currents, self.steps, self.dt_h);
        let _ = writeln!(s, "planner    {planner}, {} depths", self.depths);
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
        let _ = writeln!(
            s,
            "energy     {} ({})",
            self.metrics.human(),
            energy_basis(self.steps as f64 * self.dt_h)
        );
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
                m.temperature_kw,
                m.generator_smoothing_kw,
                m.fill_smoothing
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

/// The result of `octcd optimize` (docs/cli.md `optimize --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizeReport {
    /// Where the current data came from.
    pub currents: String,
    /// The exact planner that verified every design (`dp` or `mpc`).
    pub planner: &'static str,
    /// Its horizon in steps (for the DP, K).
    pub horizon: usize,
    /// Planning depths.
    pub depths: usize,
    /// Length of the record, h (steps × step): what the AEP is scaled from.
    pub record_h: f64,
    /// Seed of every method.
    pub seed: u64,
    /// Worker threads for population evaluations.
    pub threads: usize,
    /// One entry per method.
    pub runs: Vec<MethodRun>,
}

impl OptimizeReport {
    /// The comparison table: every number exact-planner verified; gap to the best in percent.
    pub fn human(&self) -> String {
        let best = self
            .runs
            .iter()
            .map(|r| r.best.power_to_weight_kw_per_kg)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "co-design of P/m_t on {} ({} planner, horizon {}, {} depths; seed {}, {} threads)",
            self.currents, self.planner, self.horizon, self.depths, self.seed, self.threads
        );
        let vars_width = self.runs.iter().map(|r| r.vars.label().len()).fold(4, usize::max);
        let mut header = format!(
            "{:<12} {:<vars_width$} {:<9} {:>12} {:>8}",
            "method", "vars", "objective", "inner solves", "wall s"
        );
        for var in DesignVar::ALL {
            let _ = write!(header, " {:>8}", format!("{} {}", var.symbol(), var.unit_ascii()));
        }
        let _ = writeln!(
            s,
            "{header} {:>9} {:>8} {:>13} {:>7} {:>10} {:>5} {:>8}",
            "P kW", "m_t kg", "P/m_t kW/kg", "W/kg", "AEP MWh/yr", "CF %", "gap %"
        );
        for r in &self.runs {
            let d = &r.best.design;
            let gap = 100.0 * (best - r.best.power_to_weight_kw_per_kg) / best;
            let mut row = format!(
                "{:<12} {:<vars_width$} {:<9} {:>12} {:>8.3}",
                r.method.name(),
                r.vars.label(),
                r.objective.to_string(),
                r.inner_evaluations,
                r.wall_s
            );
            for var in DesignVar::ALL {
                let _ = write!(row, " {:>8}", var.format(d[var]));
            }
            let m = r.best.metrics();
            let _ = writeln!(
                s,
                "{row} {:>9.3} {:>8.0} {:>13.6e} {:>7.4} {:>10.0} {:>5.1} {:>8.4}",
                r.best.power_kw,
                r.best.total_mass_kg,
                r.best.power_to_weight_kw_per_kg,
                m.power_to_weight_w_per_kg,
                m.annual_energy_mwh,
                100.0 * m.capacity_factor,
                gap
            );
        }
        let _ = writeln!(s, "AEP and CF: {}", energy_basis(self.record_h));
        s
    }

    /// Convergence histories, long format: method, inner solves, best exact P/m_t.
    pub fn history_csv(&self) -> Result<String, csv::Error> {
        history_csv(&self.runs)
    }

    /// One row per method with the verified best design.
    pub fn runs_csv(&self) -> Result<String, csv::Error> {
        runs_csv(&self.runs)
    }
}

/// `rows` as CSV text through `csv::Writer`, with a header from the row type's field names, so
/// every field that needs quoting (a `d,pg,nu` variable set) is quoted.
pub fn csv_table<T: Serialize>(rows: impl IntoIterator<Item = T>) -> Result<String, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    let bytes = writer.into_inner().map_err(|e| csv::Error::from(e.into_error()))?;
    Ok(String::from_utf8(bytes).expect("serde_csv writes the UTF-8 it is given"))
}

/// One row of `history.csv`.
#[derive(Debug, Serialize)]
struct HistoryRow<'a> {
    vars: &'a VarSet,
    method: Method,
    surrogate: Option<SurrogateKind>,
    evaluations: usize,
    wall_s: f64,
    best_power_to_weight_kw_per_kg: f64,
}

/// Convergence histories of `runs`, long format: one row per history point.
pub fn history_csv<'a>(
    runs: impl IntoIterator<Item = &'a MethodRun>,
) -> Result<String, csv::Error> {
    csv_table(runs.into_iter().flat_map(|r| {
        r.history.iter().map(move |h| HistoryRow {
            vars: &r.vars,
            method: r.method,
            surrogate: r.surrogate,
            evaluations: h.evaluations,
            wall_s: h.wall_s,
            best_power_to_weight_kw_per_kg: h.best_power_to_weight_kw_per_kg,
        })
    }))
}

/// One row per run with its verified best design and what it spent.
pub fn runs_csv<'a>(runs: impl IntoIterator<Item = &'a MethodRun>) -> Result<String, csv::Error> {
    csv_table(runs.into_iter().map(|r| {
        let mut row = CsvRow::default()
            .text("vars", r.vars.label())
            .text("method", r.method.name())
            .text("surrogate", r.surrogate.map(|k| k.to_string()).unwrap_or_default())
            .text("objective", r.objective.to_string())
            .design(&r.best.design);
        row = row
            .number("power_kw", r.best.power_kw)
            .number("total_mass_kg", r.best.total_mass_kg)
            .number("power_to_weight_kw_per_kg", r.best.power_to_weight_kw_per_kg)
            .metrics(&r.best.metrics())
            .count("inner_evaluations", r.inner_evaluations)
            .count("qp_solves", r.qp_solves)
            .count("soft_solves", r.soft_solves)
            .number("wall_s", r.wall_s);
        row
    }))
}

/// How the AEP and the capacity factor were made, for the human outputs: "net power × 8766 h,
/// scaled from a 30-day record; P / Pg".
pub fn energy_basis(record_h: f64) -> String {
    format!(
        "mean net power × {} h, scaled from a {}-day record; P / Pg",
        crate::model::HOURS_PER_YEAR,
        record_days(record_h)
    )
}

/// A record's length in days to 0.1 day, as the AEP's basis names it: "30", "2.5".
pub fn record_days(record_h: f64) -> String {
    crate::input::number((record_h / 24.0 * 10.0).round() / 10.0)
}

/// A CSV row built column by column, so that the design's columns come from the design table
/// ([`CsvRow::design`]): serialized as a struct, so [`csv_table`] writes its header.
#[derive(Debug, Clone, Default)]
pub struct CsvRow(Vec<(&'static str, CsvCell)>);

/// One cell of a [`CsvRow`].
#[derive(Debug, Clone)]
enum CsvCell {
    Number(f64),
    Count(usize),
    Text(String),
    Empty,
}

impl CsvRow {
    /// Adds a number column.
    pub fn number(mut self, name: &'static str, value: f64) -> CsvRow {
        self.0.push((name, CsvCell::Number(value)));
        self
    }

    /// Adds a number column that may be empty.
    pub fn optional(mut self, name: &'static str, value: Option<f64>) -> CsvRow {
        self.0.push((name, value.map_or(CsvCell::Empty, CsvCell::Number)));
        self
    }

    /// Adds a count column.
    pub fn count(mut self, name: &'static str, value: usize) -> CsvRow {
        self.0.push((name, CsvCell::Count(value)));
        self
    }

    /// Adds a text column (an empty text is an empty field).
    pub fn text(mut self, name: &'static str, value: impl Into<String>) -> CsvRow {
        let value = value.into();
        self.0.push((name, if value.is_empty() { CsvCell::Empty } else { CsvCell::Text(value) }));
        self
    }

    /// Adds the metrics' columns (docs/model.md §8.2), under their JSON names.
    pub fn metrics(self, m: &Metrics) -> CsvRow {
        self.number("power_to_weight_w_per_kg", m.power_to_weight_w_per_kg)
            .number("annual_energy_mwh", m.annual_energy_mwh)
            .number("capacity_factor", m.capacity_factor)
    }

    /// Adds one column per design component, under its field name, in the table's order.
    pub fn design(mut self, design: &Design) -> CsvRow {
        for var in DesignVar::ALL {
            self.0.push((var.field(), CsvCell::Number(design[var])));
        }
        self
    }
}

impl Serialize for CsvRow {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut row = serializer.serialize_struct("row", self.0.len())?;
        for (name, cell) in &self.0 {
            match cell {
                CsvCell::Number(x) => row.serialize_field(name, x)?,
                CsvCell::Count(n) => row.serialize_field(name, n)?,
                CsvCell::Text(t) => row.serialize_field(name, t)?,
                CsvCell::Empty => row.serialize_field(name, &None::<f64>)?,
            }
        }
        row.end()
    }
}

/// The result of `octcd sensitivity` (the paper's Fig. 5 data).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityReport {
    /// Where the current data came from.
    pub currents: String,
    /// The exact planner.
    pub planner: &'static str,
    /// Its horizon in steps.
    pub horizon: usize,
    /// Planning depths.
    pub depths: usize,
    /// Half-width of the sweep, as a fraction of each variable's value at the centre.
    pub span: f64,
    /// The design the sweep is centred on: the others are held at its values.
    pub centre: Design,
    /// Whether `centre` is the base design (the scenario's `[design]`, else Table I's).
    pub centre_is_base: bool,
    /// Every point of the sweeps.
    pub points: Vec<crate::codesign::SensitivityPoint>,
}

impl SensitivityReport {
    /// A table: change in percent against P/m_t of each variable.
    pub fn human(&self) -> String {
        let mut s = String::new();
        let others = match self.centre_is_base {
            true => "others at base".to_string(),
            false => format!("others at {}", design_human(&self.centre)),
        };
        let _ = writeln!(
            s,
            "sensitivity of P/m_t (kW/kg) to each design variable, {others} ({} planner, {})",
            self.planner, self.currents
        );
        let mut header = format!("{:>10}", "change %");
        for var in DesignVar::ALL {
            let _ = write!(header, " {:>13}", var.symbol());
        }
        let _ = writeln!(s, "{header}");
        let column = |var: DesignVar| self.points.iter().filter(move |p| p.var == var);
        let first = DesignVar::ALL[0];
        for (i, point) in column(first).enumerate() {
            let mut row = format!("{:>10.2}", point.change_percent);
            for var in DesignVar::ALL {
                match column(var).nth(i) {
                    Some(p) => write!(row, " {:>13.6e}", p.point.power_to_weight_kw_per_kg),
                    None => write!(row, " {:>13}", ""),
                }
                .ok();
            }
            let _ = writeln!(s, "{row}");
        }
        s
    }

    /// Long CSV: one row per point, with the change of P/m_t against the base design.
    pub fn csv(&self) -> Result<String, csv::Error> {
        let base = self
            .points
            .iter()
            .find(|p| p.change_percent == 0.0)
            .map(|p| p.point.power_to_weight_kw_per_kg);
        csv_table(self.points.iter().map(|p| {
            CsvRow::default()
                .text("var", p.var.name())
                .number("change_percent", p.change_percent)
                .design(&p.point.design)
                .number("power_kw", p.point.power_kw)
                .number("total_mass_kg", p.point.total_mass_kg)
                .number("power_to_weight_kw_per_kg", p.point.power_to_weight_kw_per_kg)
                .optional(
                    "power_to_weight_change_percent",
                    base.map(|b| 100.0 * (p.point.power_to_weight_kw_per_kg / b - 1.0)),
                )
        }))
    }
}

/// A design in one line with its numbers as given, e.g. `d 20 m, Pg 700 kW, nu 31.215 m3`.
pub fn design_numbers(design: &Design) -> String {
    DesignVar::ALL
        .map(|var| {
            format!("{} {} {}", var.symbol(), crate::input::number(design[var]), var.unit_ascii())
        })
        .join(", ")
}

/// The box of the free variables `vars` in one line, e.g. `d 2-22 m, pg 70-770 kW`.
pub fn box_human(bounds: &crate::model::DesignBox, vars: &VarSet) -> String {
    let parts: Vec<String> = vars
        .vars()
        .iter()
        .map(|&var| {
            format!(
                "{} {}-{} {}",
                var.name(),
                // Computed bounds (1.1 x 700 is 770.0000000000001) shown to 12 digits.
                crate::input::rounded(bounds.lower[var]),
                crate::input::rounded(bounds.upper[var]),
                var.unit_ascii()
            )
        })
        .collect();
    format!("the box {}", parts.join(", "))
}

/// A design in one line, e.g. `d 20.000 m, Pg 700.0 kW, nu 31.215 m3` (nu is each tank's).
pub fn design_human(design: &Design) -> String {
    DesignVar::ALL
        .map(|var| format!("{} {} {}", var.symbol(), var.format(design[var]), var.unit_ascii()))
        .join(", ")
}

/// `octcd mass`'s summary of `design`'s masses: one line per part, the rest of the structure
/// and the total.
pub fn mass_human(design: &Design, mass: &MassBreakdown) -> String {
    let mut s = format!("design {}\n", design_human(design));
    for var in DesignVar::ALL {
        let _ = writeln!(s, "{:<10} {:>9.0} kg", var.part(), mass.part_kg(var));
    }
    let _ = writeln!(s, "{:<10} {:>9.0} kg", "rest", mass.rest_kg());
    let _ = writeln!(s, "{:<10} {:>9.0} kg", "total", mass.total_kg);
    s
}
