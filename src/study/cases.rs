//! The study's cases as data: what each is and which runs its design comes from. A case is one
//! entry of [`CASES`]; the runs, the summary, the tables and the figures follow the table.

use crate::codesign::methods::{self, MethodRun};
use crate::codesign::{DesignVar, ExactPoint, VarSet};

use super::SINGLE_VARIABLE;

/// Where a case's design comes from.
#[derive(Debug, Clone, Copy)]
pub enum CaseDesign {
    /// The base design of the constants (Case I).
    Base,
    /// The best of the [`SINGLE_VARIABLE`] runs on this variable alone, the others at base
    /// (Case II: the rotor diameter).
    BestSingle(DesignVar),
    /// The best of the compared methods ([`super::StudyConfig::compared`]) on these variables together (Case III: the
    /// paper's three, [`VarSet::paper`]).
    BestCompared(fn() -> VarSet),
}

/// One case of the study (a column of the paper's Table II).
#[derive(Debug, Clone, Copy)]
pub struct CaseSpec {
    /// "Case I", "Case II", ...
    pub name: &'static str,
    /// What the case is, as the summary lists it.
    pub description: &'static str,
    /// Where its design comes from.
    pub design: CaseDesign,
    /// Whether the study certifies it by branch and bound over the box of its variables,
    /// seeded with its runs' designs (a [`CaseDesign::BestCompared`] case), and with what
    /// tolerance and time limit.
    pub certificate: Option<CaseCertificate>,
}

/// How a case's certificate is run: the study's settings ([`super::certify_settings`]),
/// except where the case sets its own, and the user's over both (`reproduce`'s flags).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CaseCertificate {
    /// Relative tolerance, instead of the study's.
    pub tolerance: Option<f64>,
    /// Box budget, instead of the study's.
    pub max_boxes: Option<usize>,
    /// Time limit, s: only the user's (`reproduce --certify-time-limit-s`). No case sets one,
    /// so that the committed results do not depend on the machine's speed: a case's
    /// certificate ends on its tolerance or its box budget.
    pub time_limit_s: Option<f64>,
}

/// The study's own settings.
const STUDY_SETTINGS: CaseCertificate =
    CaseCertificate { tolerance: None, max_boxes: None, time_limit_s: None };

/// Case IV's certificate: 0.1%. A fourth dimension multiplies the boxes: at the study's 0.01%
/// the search takes many more (README, Speed); the study's box budget bounds it either way.
pub const CASE_IV_CERTIFICATE: CaseCertificate =
    CaseCertificate { tolerance: Some(1e-3), max_boxes: None, time_limit_s: None };

/// The cases, in the order of the tables; the first is the baseline the gains are against.
pub const CASES: [CaseSpec; 4] = [
    CaseSpec {
        name: "Case I",
        description: "the baseline design",
        design: CaseDesign::Base,
        certificate: None,
    },
    CaseSpec {
        name: "Case II",
        description: "co-design of the rotor diameter alone, Pg and nu held at base",
        design: CaseDesign::BestSingle(DesignVar::RotorDiameter),
        certificate: None,
    },
    CaseSpec {
        name: "Case III",
        description: "co-design of all three variables",
        design: CaseDesign::BestCompared(VarSet::paper),
        certificate: Some(STUDY_SETTINGS),
    },
    CaseSpec {
        name: "Case IV",
        description: "co-design of all four variables, the mooring cable's length L with the \
                      paper's three (this project's extension, docs/model.md §11)",
        design: CaseDesign::BestCompared(VarSet::all),
        certificate: Some(CASE_IV_CERTIFICATE),
    },
];

impl CaseSpec {
    /// The variables of the compared runs the case reports, if it is a compared case.
    pub fn compared_vars(&self) -> Option<VarSet> {
        match self.design {
            CaseDesign::BestCompared(vars) => Some(vars()),
            CaseDesign::Base | CaseDesign::BestSingle(_) => None,
        }
    }

    /// The runs this case chooses its design from, among the study's runs.
    pub fn candidates<'r>(
        &self,
        single_variable: &'r [MethodRun],
        compared: &'r [MethodRun],
    ) -> Vec<&'r MethodRun> {
        let (runs, vars) = match self.design {
            CaseDesign::Base => return Vec::new(),
            CaseDesign::BestSingle(var) => (single_variable, VarSet::single(var)),
            CaseDesign::BestCompared(vars) => (compared, vars()),
        };
        runs.iter().filter(|r| r.vars == vars).collect()
    }

    /// How the case chose its design, for the summary ("the better of its two runs (GA,
    /// L-BFGS + polish (soft))"), among `compared` methods for a compared case; `None` for the
    /// baseline.
    pub fn choice(&self, compared: usize) -> Option<String> {
        match self.design {
            CaseDesign::Base => None,
            CaseDesign::BestSingle(_) => {
                let labels = SINGLE_VARIABLE
                    .map(|(method, surrogate)| methods::label(method, Some(surrogate)))
                    .join(", ");
                Some(format!(
                    "the {} of its {} runs ({labels})",
                    superlative(SINGLE_VARIABLE.len()),
                    count_word(SINGLE_VARIABLE.len())
                ))
            }
            CaseDesign::BestCompared(_) => Some(format!(
                "the {} of the {} methods compared below",
                superlative(compared),
                count_word(compared)
            )),
        }
    }
}

/// The best run by exact P/m_t, the first of equals.
pub fn best_of<'r>(runs: &[&'r MethodRun]) -> Option<&'r MethodRun> {
    runs.iter().copied().fold(None::<&MethodRun>, |best, r| match best {
        Some(b) if b.best.power_to_weight_kw_per_kg >= r.best.power_to_weight_kw_per_kg => Some(b),
        _ => Some(r),
    })
}

/// The point a case reports: its best run's, or `base` (the baseline, or a case without runs).
pub fn case_point(found_by: Option<&MethodRun>, base: ExactPoint) -> ExactPoint {
    found_by.map_or(base, |r| r.best)
}

/// "better" of two, "best" of more.
fn superlative(count: usize) -> &'static str {
    if count == 2 { "better" } else { "best" }
}

/// A count in words up to ten, in digits above.
fn count_word(count: usize) -> String {
    const WORDS: [&str; 11] =
        ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten"];
    WORDS.get(count).map_or_else(|| count.to_string(), |w| w.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_baseline_comes_first_and_only_compared_cases_are_certified() {
        assert!(matches!(CASES[0].design, CaseDesign::Base));
        for case in CASES.iter().filter(|c| c.certificate.is_some()) {
            assert!(case.compared_vars().is_some(), "{} is certified without runs", case.name);
        }
    }

    /// Issue 30: a certificate stopped by a time limit depends on the machine's speed and
    /// load, so no case of the study may end on one unless the user asks for it.
    #[test]
    fn the_study_certificates_end_on_boxes_or_tolerance_never_on_time() {
        use crate::codesign::methods::OptimizeSettings;
        use crate::plan::PlannerKind;
        use crate::relax::RelaxSettings;
        use crate::soft::SoftSettings;
        use crate::study::{COMPARED, STUDY_CERTIFY_MAX_BOXES, StudyConfig, certify_settings};
        let mut config = StudyConfig {
            planner: PlannerKind::Mpc { horizon_steps: 2 },
            relaxation: RelaxSettings::default(),
            soft: SoftSettings::default(),
            optimize: OptimizeSettings::default(),
            sensitivity_span: 0.1,
            sensitivity_points: 21,
            compared: COMPARED.to_vec(),
            certify: Some(certify_settings(crate::request::REPRODUCE_CERTIFY_TOLERANCE)),
            certify_override: CaseCertificate::default(),
        };
        let certified: Vec<CaseCertificate> = CASES.iter().filter_map(|c| c.certificate).collect();
        assert_eq!(certified.len(), 2, "Case III and Case IV");
        for own in &certified {
            assert_eq!(own.time_limit_s, None);
            let settings = config.certificate_settings(*own).unwrap();
            assert_eq!(settings.time_limit_s, f64::INFINITY);
            assert_eq!(settings.max_boxes, STUDY_CERTIFY_MAX_BOXES);
            settings.validate().unwrap();
        }
        // The user's own limit still applies when given.
        config.certify_override.time_limit_s = Some(30.0);
        assert_eq!(config.certificate_settings(certified[1]).unwrap().time_limit_s, 30.0);
    }

    #[test]
    fn the_choice_names_the_runs() {
        assert_eq!(
            CASES[1].choice(5).as_deref(),
            Some("the better of its two runs (GA, L-BFGS + polish (soft))")
        );
        assert_eq!(
            CASES[2].choice(5).as_deref(),
            Some("the best of the five methods compared below")
        );
        assert_eq!(
            CASES[2].choice(4).as_deref(),
            Some("the best of the four methods compared below")
        );
        assert_eq!(CASES[0].choice(5), None);
    }
}
