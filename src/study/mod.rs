//! The paper's whole study, end to end (`octcd reproduce`): Case I (the baseline), the
//! single-variable co-designs (Case II is the rotor one), Case III (the paper's three variables
//! together), each by the GA and by L-BFGS + polish on the soft DP, the method comparison on
//! Case III (GA, PSO, Nelder-Mead and L-BFGS on the soft DP, L-BFGS on the QP relaxation), its
//! branch-and-bound certificate and the ±10% sensitivity sweep; then the tables and figures.
//!
//! One file per part: the cases as data (`cases.rs`), the runs (`run.rs`), the Markdown summary
//! (`summary.rs`), the CSV tables (`tables.rs`), the results folder's README (`readme.rs`),
//! the figures' data (`figures.rs`) and the writing of the folder (`output.rs`). A case is one
//! entry of [`CASES`]: adding one is a local change there.

mod cases;
mod figures;
mod output;
mod readme;
mod run;
mod summary;
mod tables;

use serde::Serialize;

use crate::codesign::certify::{Certificate, CertifyError, CertifySettings};
use crate::codesign::methods::{Method, MethodRun, OptimizeSettings};
use crate::codesign::smoothed::SurrogateKind;
use crate::codesign::{ExactPoint, SensitivityPoint};
use crate::figures::FigureError;
use crate::model::MassBreakdown;
use crate::plan::{PlanError, PlannerKind};
use crate::relax::{RelaxError, RelaxSettings};
use crate::soft::{SoftError, SoftSettings};

pub use cases::{CASES, CaseCertificate, CaseDesign, CaseSpec};
pub use output::write_outputs;
pub use run::run_study;

/// What the study runs with.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyConfig {
    /// The exact planner (paper: MPC, T = 2).
    pub planner: PlannerKind,
    /// The relaxation's smoothing and solver settings (the QP surrogate).
    pub relaxation: RelaxSettings,
    /// The soft DP's smoothing (the default surrogate).
    pub soft: SoftSettings,
    /// Budgets and seed of the optimizers.
    pub optimize: OptimizeSettings,
    /// Half-width of the sensitivity sweep (paper: 0.1).
    pub sensitivity_span: f64,
    /// Points per sweep.
    pub sensitivity_points: usize,
    /// The methods compared on each compared case, each with its surrogate: [`COMPARED`], or
    /// fewer (`reproduce --skip qp` leaves out L-BFGS on the QP relaxation).
    pub compared: Vec<(Method, SurrogateKind)>,
    /// Branch and bound on the certified cases ([`CaseSpec::certificate`]) after the methods
    /// (docs/model.md §8), seeded with their designs; `None` skips it.
    pub certify: Option<CertifySettings>,
    /// The user's own certificate tolerance and time limit (`reproduce --certify-tolerance`,
    /// `--certify-time-limit-s`): each given one applies to every certified case, over the
    /// case's own ([`CaseSpec::certificate`]) and the study's.
    pub certify_override: CaseCertificate,
}

/// The box budget of each of the study's certificates: far above what they need (Case III at
/// 0.01% and Case IV at 0.1% close in a few hundred boxes, README "Speed"), and what ends one
/// asked for a finer tolerance.
pub const STUDY_CERTIFY_MAX_BOXES: usize = 100_000;

/// The study's certificate settings at `tolerance`: ended by the tolerance or by
/// [`STUDY_CERTIFY_MAX_BOXES`], never by a time limit, so that the same input gives the same
/// certificate (boxes, bound, evaluations) on any machine, however loaded; only the wall
/// times reported vary.
pub fn certify_settings(tolerance: f64) -> CertifySettings {
    CertifySettings {
        tolerance,
        max_boxes: STUDY_CERTIFY_MAX_BOXES,
        time_limit_s: f64::INFINITY,
        ..CertifySettings::default()
    }
}

impl StudyConfig {
    /// The certificate settings of a case that sets `own`: the user's value where given, else
    /// the case's, else the study's.
    pub fn certificate_settings(&self, own: CaseCertificate) -> Option<CertifySettings> {
        let study = self.certify?;
        let user = self.certify_override;
        Some(CertifySettings {
            tolerance: user.tolerance.or(own.tolerance).unwrap_or(study.tolerance),
            max_boxes: user.max_boxes.or(own.max_boxes).unwrap_or(study.max_boxes),
            time_limit_s: user.time_limit_s.or(own.time_limit_s).unwrap_or(study.time_limit_s),
            started: None,
            ..study
        })
    }
}

/// One column of the Table II analogue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    /// "Case I", "Case II", "Case III".
    pub name: &'static str,
    /// What the case is.
    pub description: &'static str,
    /// The method whose design the case reports (none for the baseline).
    pub found_by: Option<String>,
    /// The design and its exact values.
    pub point: ExactPoint,
    /// Its masses, kg.
    pub mass_kg: MassBreakdown,
    /// Mean net power of the same design holding 50 m (z_min) all along, kW
    /// ([`crate::plan::hold_depth`]): the baseline of the planning gain.
    pub hold_depth_power_kw: f64,
}

impl Case {
    /// What depth planning gains over holding 50 m, percent.
    pub fn planning_gain_percent(&self) -> f64 {
        100.0 * (self.point.power_kw / self.hold_depth_power_kw - 1.0)
    }
}

/// Everything the study found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResults {
    /// Where the current data came from.
    pub currents: String,
    /// Exact planner name and horizon.
    pub planner: String,
    /// Seed of every method.
    pub seed: u64,
    /// The cases of [`CASES`] (paper Table II), in its order.
    pub cases: Vec<Case>,
    /// The methods of [`SINGLE_VARIABLE`] for each variable alone, variable by variable.
    pub single_variable: Vec<MethodRun>,
    /// The methods of [`StudyConfig::compared`] on the variables of each compared case (Case
    /// III: the paper's three), case by case.
    pub all_variables: Vec<MethodRun>,
    /// The ±span sweep of each variable.
    pub sensitivity: Vec<SensitivityPoint>,
    /// The certificates of the certified cases ([`CaseSpec::certificate`]), in the cases'
    /// order, when run: a certified upper bound on P/m_t over the box of each case's
    /// variables.
    pub certificates: Vec<Certificate>,
    /// What the run left out at the user's request (`reproduce --skip`), as the summary says
    /// it, e.g. "the QP comparison (L-BFGS + polish (qp))"; empty for the whole study.
    pub skipped: Vec<String>,
    /// Length of the record, h (steps × step): what the AEP is scaled from.
    pub record_h: f64,
    /// Wall-clock time of the runs, s.
    pub wall_s: f64,
}

/// Why the study stopped.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The relaxation could not be built or solved.
    #[error(transparent)]
    Relax(#[from] RelaxError),
    /// The soft DP could not be set up.
    #[error(transparent)]
    Soft(#[from] SoftError),
    /// An exact evaluation failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The branch and bound refused its input or failed.
    #[error(transparent)]
    Certify(#[from] CertifyError),
    /// An optimizer failed.
    #[error("{method} on {vars}: {message}")]
    Optimizer {
        /// The method.
        method: &'static str,
        /// Its free variables.
        vars: String,
        /// argmin's error.
        message: String,
    },
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A table could not be written.
    #[error("{path}: cannot write: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
}

/// The methods run on each variable alone, each with the surrogate its smoothed runs use.
pub const SINGLE_VARIABLE: [(Method, SurrogateKind); 2] =
    [(Method::Ga, SurrogateKind::Soft), (Method::Lbfgs, SurrogateKind::Soft)];

/// The methods compared on a compared case (Case III), each with the surrogate its smoothed
/// runs use.
pub const COMPARED: [(Method, SurrogateKind); 5] = [
    (Method::Ga, SurrogateKind::Soft),
    (Method::Pso, SurrogateKind::Soft),
    (Method::NelderMead, SurrogateKind::Soft),
    (Method::Lbfgs, SurrogateKind::Soft),
    (Method::Lbfgs, SurrogateKind::Qp),
];
