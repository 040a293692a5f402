//! The study's Markdown summary (`summary.md`, and `reproduce`'s standard output): the cases,
//! the Table II layout, the sensitivity, the single-variable co-designs, the methods compared on
//! each compared case and the certificate. Rows and columns of design values come from the
//! design table ([`DesignVar::ALL`]), the cases from [`CASES`].

use std::fmt::Write as _;

use crate::codesign::certify::Certificate;
use crate::codesign::methods::MethodRun;
use crate::codesign::{DesignVar, ExactPoint, VarSet};
use crate::model::{Constants, Design, DesignBox};
use crate::plan::PlannerKind;

use super::{CASES, Case, CaseDesign, CaseSpec, StudyResults};

impl StudyResults {
    /// The tables as Markdown, readable alone: what the cases are, the Table II analogue with
    /// the gains, the sensitivity, the single-variable co-designs and the method comparison.
    /// Values on a bound of the design box are marked †.
    pub fn summary_markdown(&self, constants: &Constants) -> String {
        let cells = Cells { bounds: constants.design_box(), baseline: self.baseline() };
        let mut s = String::new();
        self.write_introduction(&mut s);
        self.write_cases(&mut s, &cells);
        self.write_calibration(&mut s, &cells);
        self.write_sensitivity(&mut s);
        self.write_single_variable(&mut s, &cells);
        for spec in &CASES {
            if let Some(vars) = spec.compared_vars() {
                self.write_compared(&mut s, &cells, spec, &vars);
                if let Some(c) = self.certificate_of(spec) {
                    write_certificate(&mut s, spec, c);
                }
            }
        }
        s
    }

    /// The certificate of `spec`, if it was certified: the one over its variables.
    pub fn certificate_of(&self, spec: &CaseSpec) -> Option<&Certificate> {
        let vars = spec.compared_vars()?;
        spec.certificate?;
        self.certificates.iter().find(|c| c.vars == vars)
    }

    /// P/m_t of the baseline (the first case), kW/kg.
    fn baseline(&self) -> Option<f64> {
        self.cases.first().map(|c| c.point.power_to_weight_kw_per_kg)
    }

    /// The title, the data and planner, and what each case is.
    fn write_introduction(&self, s: &mut String) {
        let _ = writeln!(s, "# octcd reproduce: summary\n");
        let _ = writeln!(
            s,
            "Data: `{}`; exact planner: {}; seed {}. Every P and P/m_t below is the exact \
             planner's value (docs/model.md §8); P/m_t is in kW/kg (× 1000 in W/kg). The annual \
             energy AEP is the mean net power × {} h, scaled from this {}-day record: it holds \
             no season the record does not; the capacity factor is P / Pg. Run time {:.1} s.\n",
            self.currents,
            self.planner,
            self.seed,
            crate::model::HOURS_PER_YEAR,
            crate::report::record_days(self.record_h),
            self.wall_s
        );
        let _ = writeln!(s, "## The cases\n");
        for c in &self.cases {
            let by =
                c.found_by.as_deref().map_or(String::new(), |m| format!(" Design found by {m}."));
            let _ = writeln!(s, "- **{}**: {}.{by}", c.name, c.description);
        }
        let choices: Vec<String> = CASES
            .iter()
            .filter_map(|spec| {
                let compared = spec.candidates(&self.single_variable, &self.all_variables).len();
                spec.choice(compared).map(|choice| (spec.name, choice))
            })
            .enumerate()
            .map(|(i, (name, choice))| match i {
                0 => format!("{name} reports {choice}"),
                _ => format!("{name} {choice}"),
            })
            .collect();
        let _ = writeln!(
            s,
            "\n{}. The design box is 0.1–1.1 × base; † marks a value on its bound.\n",
            and_list(&choices)
        );
        if !self.skipped.is_empty() {
            let _ = writeln!(
                s,
                "Left out of this run at the user's request (`reproduce --skip`): {}.\n",
                and_list(&self.skipped)
            );
        }
    }

    /// The Table II layout: design, part masses, power, P/m_t and gains, one column per case.
    fn write_cases(&self, s: &mut String, cells: &Cells) {
        let _ = writeln!(s, "## Designs and masses (the paper's Table II layout)\n");
        let _ = writeln!(
            s,
            "| quantity | {} |",
            self.cases.iter().map(|c| c.name).collect::<Vec<_>>().join(" | ")
        );
        let _ = writeln!(s, "|---|{}", "---:|".repeat(self.cases.len()));
        let design_rows = DesignVar::ALL.map(|var| {
            let cell: Box<dyn Fn(&Case) -> String + '_> =
                Box::new(move |c: &Case| cells.value(&c.point.design, var));
            (format!("{} ({})", var.label(), var.unit()), cell)
        });
        let mass_rows = DesignVar::ALL.map(|var| {
            let cell: Box<dyn Fn(&Case) -> String + '_> =
                Box::new(move |c: &Case| format!("{:.0}", c.mass_kg.part_kg(var)));
            (format!("{} (kg)", var.part_label()), cell)
        });
        let fixed: [TableRow<'_>; 10] = [
            ("total mass m_t (kg)", &|c| format!("{:.0}", c.mass_kg.total_kg)),
            ("mean net power P (kW)", &|c| format!("{:.2}", c.point.power_kw)),
            ("P/m_t (kW/kg)", &|c| format!("{:.4e}", c.point.power_to_weight_kw_per_kg)),
            ("P/m_t (W/kg)", &|c| format!("{:.4}", c.point.metrics().power_to_weight_w_per_kg)),
            ("annual energy AEP (MWh/yr)", &|c| {
                format!("{:.0}", c.point.metrics().annual_energy_mwh)
            }),
            ("capacity factor P/Pg (%)", &|c| {
                format!("{:.1}", 100.0 * c.point.metrics().capacity_factor)
            }),
            ("P/m_t over Case I (%)", &|c| cells.gain(&c.point)),
            ("P holding 50 m (kW)", &|c| format!("{:.2}", c.hold_depth_power_kw)),
            ("planning gain over holding 50 m (%)", &|c| {
                format!("{:+.1}", c.planning_gain_percent())
            }),
            ("found by", &|c| c.found_by.clone().unwrap_or_else(|| "–".into())),
        ];
        let rows = design_rows.into_iter().chain(mass_rows).chain(fixed.into_iter().map(
            |(name, cell)| {
                let cell: Box<dyn Fn(&Case) -> String + '_> = Box::new(cell);
                (name.to_string(), cell)
            },
        ));
        for (name, cell) in rows {
            let _ = writeln!(
                s,
                "| {name} | {} |",
                self.cases.iter().map(cell).collect::<Vec<_>>().join(" | ")
            );
        }
    }

    /// The change of P/m_t at both ends of each variable's sweep.
    fn write_sensitivity(&self, s: &mut String) {
        let _ = writeln!(s, "\n## Sensitivity (each variable alone, the others at base)\n");
        let base = self
            .sensitivity
            .iter()
            .find(|p| p.change_percent == 0.0)
            .map(|p| p.point.power_to_weight_kw_per_kg);
        let (Some(base), Some((lo, hi))) = (base, self.sweep_ends()) else { return };
        let _ = writeln!(
            s,
            "Change of P/m_t, percent, for the variable at {lo:+.0}% and {hi:+.0}% of its base:\n"
        );
        let _ = writeln!(s, "| variable | {lo:+.0}% | {hi:+.0}% |");
        let _ = writeln!(s, "|---|---:|---:|");
        for var in DesignVar::ALL {
            let at = |change: f64| {
                self.sensitivity
                    .iter()
                    .find(|p| p.var == var && p.change_percent == change)
                    .map_or(String::from("–"), |p| {
                        format!("{:+.2}", 100.0 * (p.point.power_to_weight_kw_per_kg / base - 1.0))
                    })
            };
            let _ = writeln!(s, "| {} | {} | {} |", var.label(), at(lo), at(hi));
        }
    }

    /// What the data were calibrated to give, and what a bound of the box forces (Case II).
    fn write_calibration(&self, s: &mut String, cells: &Cells) {
        let _ = writeln!(s, "\n## What was calibrated and what was found\n");
        if self.currents == crate::currents::EMBEDDED_DEFAULT_NAME {
            let _ = writeln!(
                s,
                "The embedded record is the synthetic site of docs/model.md §10, calibrated until it \
                 gave the paper's outcomes: the planning gain over holding 50 m, Case I's power, \
                 Case II's gain over Case I, and Case III's generator rating and tank volume. \
                 Those rows match the paper by construction: they check the calibration, not the \
                 method. The soft DP's smoothing (gamma, mu, tau) was chosen by running L-BFGS + \
                 polish on Case III over this record and six other seeds of the site \
                 (docs/model.md §7.2): the methods' comparison below is on a record it was chosen \
                 on (the README repeats it on a generated year). Nothing else was tuned: the \
                 certificates, Case IV, the sensitivity to Pg, nu and L, and the energy metrics \
                 are outcomes."
            );
        } else {
            let _ = writeln!(
                s,
                "These data are not the embedded record the synthetic site was calibrated on: \
                 nothing below was tuned to them."
            );
        }
        let rotor = DesignVar::RotorDiameter;
        let single = |c: &&Case| {
            CASES.iter().any(|spec| {
                spec.name == c.name
                    && matches!(spec.design, CaseDesign::BestSingle(v) if v == rotor)
            })
        };
        let (Some(base), Some(case)) = (self.cases.first(), self.cases.iter().find(single)) else {
            return;
        };
        let (d, upper) = (case.point.design[rotor], cells.bounds.upper[rotor]);
        if (d - upper).abs() > 1e-9 * upper {
            return;
        }
        let area = (d / base.point.design[rotor]).powi(2);
        let forced = area * base.mass_kg.total_kg / case.mass_kg.total_kg - 1.0;
        let measured =
            case.point.power_to_weight_kw_per_kg / base.point.power_to_weight_kw_per_kg - 1.0;
        let _ = writeln!(
            s,
            "\n{} puts the rotor diameter on the box's upper bound, {} m: its power is {:.4} × \
             {}'s, against (d/d_b)² = {area:.4} for an unchanged path, so its gain is the box's \
             doing: (d/d_b)² × m_t({}) / m_t({}) − 1 = {:+.2}%, against {:+.2}% measured. A \
             wider box (`optimize --bounds d=LO:HI`) moves it.",
            case.name,
            rotor.format(d),
            case.point.power_kw / base.point.power_kw,
            base.name,
            base.name,
            case.name,
            100.0 * forced,
            100.0 * measured
        );
    }

    /// The lowest and highest change of the sweep, percent, when they differ.
    fn sweep_ends(&self) -> Option<(f64, f64)> {
        let mut changes: Vec<f64> = self.sensitivity.iter().map(|p| p.change_percent).collect();
        changes.sort_by(f64::total_cmp);
        match (changes.first(), changes.last()) {
            (Some(&lo), Some(&hi)) if lo < hi => Some((lo, hi)),
            _ => None,
        }
    }

    /// Each variable alone, by each single-variable method.
    fn write_single_variable(&self, s: &mut String, cells: &Cells) {
        let _ = writeln!(s, "\n## Single-variable co-design (the others at base)\n");
        let _ = writeln!(s, "| variable | method {}", run_header());
        let _ = writeln!(s, "|---|---|{}", run_rule());
        for r in &self.single_variable {
            let _ = writeln!(s, "| {} | {} | {} |", r.vars, r.label(), cells.run(r));
        }
    }

    /// The methods compared on `spec`'s variables, with their gaps to the best of them and,
    /// for the certified case, to the certified bound.
    fn write_compared(&self, s: &mut String, cells: &Cells, spec: &CaseSpec, vars: &VarSet) {
        let symbols = vars.vars().iter().map(|v| v.symbol()).collect::<Vec<_>>().join(", ");
        let _ = writeln!(s, "\n## Methods compared on {} ({symbols} together)\n", spec.name);
        let _ = writeln!(
            s,
            "Inner solves count every planner run and surrogate solve, polish and verification \
             included; QP and soft solves are the surrogate's part.\n"
        );
        let runs: Vec<&MethodRun> = self.all_variables.iter().filter(|r| &r.vars == vars).collect();
        let best = runs.iter().map(|r| r.best.power_to_weight_kw_per_kg).fold(f64::MIN, f64::max);
        let bound = self.certificate_of(spec).map(|c| c.upper_bound_kw_per_kg);
        let _ = writeln!(
            s,
            "| method | objective {} gap to best (%) | certified gap (%) |",
            run_header()
        );
        let _ = writeln!(s, "|---|---|{}---:|---:|", run_rule());
        for r in runs {
            let p = r.best.power_to_weight_kw_per_kg;
            let gap = 100.0 * (best - p) / best;
            let certified = bound.map_or("–".into(), |u| format!("{:.4}", 100.0 * (u - p) / p));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {gap:.4} | {certified} |",
                r.label(),
                r.objective,
                cells.run(r)
            );
        }
    }
}

/// The certificate: the bound, the best design and how close it is.
fn write_certificate(s: &mut String, spec: &CaseSpec, c: &Certificate) {
    let _ = writeln!(
        s,
        "\n## {}: certified global optimum (branch and bound, docs/model.md §8)\n",
        spec.name
    );
    let symbols: Vec<String> = c.vars.vars().iter().map(|v| v.symbol().to_string()).collect();
    let design = DesignVar::ALL
        .map(|var| format!("{} {}", var.format(c.best.design[var]), var.unit()))
        .join(", ");
    let _ = writeln!(
        s,
        "Over the whole box (0.1–1.1 × base in {}), with the {} objective: no design has P/m_t \
         above **{:.6e} kW/kg**. The best design evaluated, ({design}), has {:.6e} kW/kg, so it \
         is within **{:.4}%** of the global optimum{}. {} boxes bounded, {} exact evaluations, \
         {:.2} s, tolerance {}. The certified gap above is (bound − method) / method.",
        and_list(&symbols),
        c.objective,
        c.upper_bound_kw_per_kg,
        c.best.power_to_weight_kw_per_kg,
        100.0 * c.gap,
        if c.converged { "" } else { " (the search stopped at a limit before the tolerance)" },
        c.boxes,
        c.inner_evaluations,
        c.wall_s,
        c.tolerance
    );
    if c.objective != PlannerKind::Dp && c.slew_limit_may_bind {
        let _ = writeln!(
            s,
            "\nThe bound covers the MPC objective wherever the MPC path uses no slew override; \
             the best design's path uses {}.",
            c.best_slew_overrides
        );
    }
}

/// A row of the Table II analogue: its name and how to format one case's value.
type TableRow<'a> = (&'static str, &'a dyn Fn(&Case) -> String);

/// How the summary formats design values and gains.
struct Cells {
    /// The design box, whose bounds are marked †.
    bounds: DesignBox,
    /// P/m_t of the baseline, kW/kg.
    baseline: Option<f64>,
}

impl Cells {
    /// A design value, marked when it sits on a bound of the box (docs/model.md §2).
    fn value(&self, design: &Design, var: DesignVar) -> String {
        let (x, lo, hi) = (design[var], self.bounds.lower[var], self.bounds.upper[var]);
        let tol = 1e-9 * (hi - lo);
        let on_bound = (x - lo).abs() <= tol || (x - hi).abs() <= tol;
        format!("{}{}", var.format(x), if on_bound { " †" } else { "" })
    }

    /// The change of P/m_t over the baseline, percent.
    fn gain(&self, point: &ExactPoint) -> String {
        self.baseline.map_or(String::new(), |b| {
            format!("{:+.2}", 100.0 * (point.power_to_weight_kw_per_kg / b - 1.0))
        })
    }

    /// A run's cells under [`run_header`]: its design, exact values and solve counts.
    fn run(&self, r: &MethodRun) -> String {
        let b = &r.best;
        format!(
            "{} | {:.2} | {:.0} | {:.6e} | {:.4} | {} | {} | {} | {} | {:.2}",
            DesignVar::ALL.map(|var| self.value(&b.design, var)).join(" | "),
            b.power_kw,
            b.total_mass_kg,
            b.power_to_weight_kw_per_kg,
            b.metrics().power_to_weight_w_per_kg,
            self.gain(b),
            r.inner_evaluations,
            r.qp_solves,
            r.soft_solves,
            r.wall_s
        )
    }
}

/// The columns of a run after its name: the design, then the values of [`Cells::run`].
fn run_header() -> String {
    let design: String =
        DesignVar::ALL.map(|var| format!("| {} ({}) ", var.symbol(), var.unit())).concat();
    format!(
        "{design}| P (kW) | m_t (kg) | P/m_t (kW/kg) | P/m_t (W/kg) | over Case I (%) | inner solves \
         | QP solves \
         | soft solves | wall (s) |"
    )
}

/// The alignment row under [`run_header`].
fn run_rule() -> String {
    "---:|".repeat(DesignVar::COUNT + 9)
}

/// "a", "a and b", "a, b and c".
fn and_list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}
