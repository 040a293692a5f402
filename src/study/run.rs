//! The study's runs: the optimizers on each case's variables, the cases' designs, the
//! certificate and the sensitivity sweep.

use std::sync::Mutex;
use std::time::Instant;

use crate::cells::{Cells, SpeedGrid};
use crate::codesign::certify::{Certificate, CertifySettings, certify};
use crate::codesign::methods::{self, Method, MethodRun};
use crate::codesign::smoothed::{SoftSurrogate, Surrogate, SurrogateKind};
use crate::codesign::{DesignSpace, DesignVar, ExactObjective, ExactPoint, VarSet, sensitivity};
use crate::model::{Constants, Design};
use crate::relax::Relaxation;

use super::cases::{best_of, case_point};
use super::{CASES, Case, CaseSpec, SINGLE_VARIABLE, StudyConfig, StudyError, StudyResults};

/// Runs the study on `grid`; `progress` hears one line per stage.
pub fn run_study(
    currents: &str,
    grid: &SpeedGrid,
    constants: &Constants,
    config: &StudyConfig,
    mut progress: impl FnMut(&str),
) -> Result<StudyResults, StudyError> {
    let started = Instant::now();
    let runner = Runner::new(grid, constants, config)?;
    let mut single_variable = Vec::new();
    for var in DesignVar::ALL {
        let vars = VarSet::single(var);
        for (method, surrogate) in SINGLE_VARIABLE {
            single_variable.push(runner.optimize(&vars, method, surrogate, &mut progress)?);
        }
    }
    let mut all_variables = Vec::new();
    for vars in compared_var_sets() {
        for &(method, surrogate) in &config.compared {
            all_variables.push(runner.optimize(&vars, method, surrogate, &mut progress)?);
        }
    }

    // The base point and the sweep move every variable of the table.
    let space = DesignSpace::new(constants, VarSet::all());
    let objective = ExactObjective::new(grid, constants, &space, config.planner);
    let base = objective.point(&constants.base_design())?;
    let cases = CASES
        .iter()
        .map(|spec| {
            let found_by = best_of(&spec.candidates(&single_variable, &all_variables));
            case(grid, constants, spec, found_by, case_point(found_by, base))
        })
        .collect();
    let mut certificates = Vec::new();
    for spec in &CASES {
        let Some(settings) = spec.certificate.and_then(|own| config.certificate_settings(own))
        else {
            continue;
        };
        certificates.push(runner.certify(spec, &all_variables, &settings, &mut progress)?);
    }
    let t = Instant::now();
    let sweep = sensitivity(&objective, config.sensitivity_span, config.sensitivity_points)?;
    progress(&format!(
        "sensitivity  ±{:.0}%, {} exact solves, {:.2} s",
        100.0 * config.sensitivity_span,
        sweep.len(),
        t.elapsed().as_secs_f64()
    ));
    Ok(StudyResults {
        currents: currents.to_string(),
        planner: config.planner.to_string(),
        seed: config.optimize.seed,
        cases,
        single_variable,
        all_variables,
        sensitivity: sweep,
        certificates,
        skipped: skipped(config),
        record_h: grid.steps() as f64 * grid.dt_h,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// What `config` leaves out of the whole study, in the summary's words.
fn skipped(config: &StudyConfig) -> Vec<String> {
    let mut out: Vec<String> = super::COMPARED
        .iter()
        .filter(|m| !config.compared.contains(m))
        .map(|&(method, surrogate)| {
            format!("the run of {}", methods::label(method, Some(surrogate)))
        })
        .collect();
    if config.certify.is_none() {
        out.push("the certificates".into());
    }
    out
}

/// The variable sets of the compared cases, each once, in the cases' order.
fn compared_var_sets() -> Vec<VarSet> {
    let mut sets: Vec<VarSet> = Vec::new();
    for vars in CASES.iter().filter_map(CaseSpec::compared_vars) {
        if !sets.contains(&vars) {
            sets.push(vars);
        }
    }
    sets
}

/// A case's column: its design's exact values, masses and the power of holding 50 m.
fn case(
    grid: &SpeedGrid,
    constants: &Constants,
    spec: &CaseSpec,
    found_by: Option<&MethodRun>,
    point: ExactPoint,
) -> Case {
    let cells = Cells::new(grid, constants, &point.design);
    Case {
        name: spec.name,
        description: spec.description,
        found_by: found_by.map(MethodRun::label),
        mass_kg: constants.mass(&point.design),
        hold_depth_power_kw: crate::plan::hold_depth(&cells, 0).mean_net_power_kw,
        point,
    }
}

/// What every run of the study shares: the data, the settings and the two surrogates, each
/// built once.
struct Runner<'a> {
    grid: &'a SpeedGrid,
    constants: &'a Constants,
    config: &'a StudyConfig,
    qp: Mutex<Relaxation>,
    soft: Mutex<SoftSurrogate<'a>>,
}

impl<'a> Runner<'a> {
    fn new(
        grid: &'a SpeedGrid,
        constants: &'a Constants,
        config: &'a StudyConfig,
    ) -> Result<Runner<'a>, StudyError> {
        Ok(Runner {
            grid,
            constants,
            config,
            qp: Mutex::new(Relaxation::new(grid, constants, &config.relaxation)?),
            soft: Mutex::new(SoftSurrogate::new(grid, constants, config.soft.clone())?),
        })
    }

    /// One method on `vars`, its smoothed steps on `surrogate`; says its result to `progress`.
    fn optimize(
        &self,
        vars: &VarSet,
        method: Method,
        surrogate: SurrogateKind,
        progress: &mut impl FnMut(&str),
    ) -> Result<MethodRun, StudyError> {
        let t = Instant::now();
        let space = DesignSpace::new(self.constants, vars.clone());
        let objective = ExactObjective::new(self.grid, self.constants, &space, self.config.planner);
        let surrogate: &Mutex<dyn Surrogate + '_> = match surrogate {
            SurrogateKind::Soft => &self.soft,
            SurrogateKind::Qp => &self.qp,
        };
        let run = methods::run(method, &objective, Some(surrogate), &self.config.optimize)
            .map_err(|e| StudyError::Optimizer {
                method: method.name(),
                vars: vars.label(),
                message: e.to_string(),
            })?;
        let name = match run.surrogate {
            Some(kind) => format!("{method} ({kind})"),
            None => method.to_string(),
        };
        progress(&format!(
            "{name:<18} on {:<8} P/m_t {:.6e} kW/kg, {:>5} inner solves, {:.2} s",
            vars.label(),
            run.best.power_to_weight_kw_per_kg,
            run.inner_evaluations,
            t.elapsed().as_secs_f64()
        ));
        Ok(run)
    }

    /// Branch and bound over the box of `spec`'s variables (every variable for a case without
    /// compared runs), seeded with the designs of its compared runs.
    fn certify(
        &self,
        spec: &CaseSpec,
        compared: &[MethodRun],
        settings: &CertifySettings,
        progress: &mut impl FnMut(&str),
    ) -> Result<Certificate, StudyError> {
        let t = Instant::now();
        let vars = spec.compared_vars().unwrap_or_else(VarSet::all);
        let space = DesignSpace::new(self.constants, vars);
        let seeds: Vec<Design> =
            spec.candidates(&[], compared).iter().map(|r| r.best.design).collect();
        let certificate = certify(
            self.grid,
            self.constants,
            &space,
            self.config.planner,
            &seeds,
            settings,
            &mut |_| {},
        )?;
        progress(&format!(
            "certify      {}: no design in the box beats {:.6e} kW/kg (gap {:.4}%, {}), {} \
             boxes, {:.2} s",
            spec.name,
            certificate.upper_bound_kw_per_kg,
            100.0 * certificate.gap,
            if certificate.converged { "converged" } else { "stopped by a limit" },
            certificate.boxes,
            t.elapsed().as_secs_f64()
        ));
        Ok(certificate)
    }
}
