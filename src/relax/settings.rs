//! The relaxation's settings: a plain struct with [`Default`], validated once, then read-only.

use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder};
use serde::{Deserialize, Serialize};

use crate::model::InvalidSetting;

/// Settings of the relaxation: the three smoothing parameters and the solver's limits.
///
/// Read from the scenario file's `[relaxation]` table (every field optional, unknown keys
/// rejected) and validated once by [`RelaxSettings::validate`].
///
/// The defaults come from sweeps on the embedded default data (720 hourly steps, 17 depths):
/// docs/relaxation.md, Measurements.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RelaxSettings {
    /// mu, kW: width of the smooth minimum that replaces min(P_rotor, Pg)
    /// ([`smooth_min`](crate::smoothing::smooth_min)).
    pub generator_smoothing_kw: f64,
    /// tau, fill fraction: width of the ramp that replaces the hard upper fill mask
    /// ([`fill_ramp`](crate::smoothing::fill_ramp)).
    pub fill_smoothing: f64,
    /// lambda, kW: weight of the quadratic term (lambda/K) sum w², which makes the smoothed
    /// optimum unique. The smoothed value of a 0/1 path is its mean P_net minus lambda.
    pub weight_penalty_kw: f64,
    /// Clarabel's iteration limit (`max_iter`).
    pub max_iterations: u32,
    /// Clarabel's absolute and relative duality-gap tolerances (`tol_gap_abs`, `tol_gap_rel`).
    pub gap_tolerance: f64,
    /// Clarabel's primal and dual feasibility tolerance (`tol_feas`).
    pub feasibility_tolerance: f64,
    /// Keep one solver per program and update its data per design (Clarabel's `update_q`,
    /// `update_b`) instead of building a new solver from the cached matrices each time. Same
    /// answers (tests/suite/relax.rs), 10–17 % faster per new design (docs/relaxation.md,
    /// Measurements).
    pub reuse_solver: bool,
    /// Clarabel's sparse LDL factorization of the KKT system (`direct_solve_method`): `"qdldl"`
    /// (the default) or, when octcd is built with its `faer` feature, `"faer"`, which was no
    /// faster on this banded system (docs/relaxation.md, LDL solver: qdldl or faer).
    pub direct_solve_method: DirectSolveMethod,
}

/// Which of Clarabel's sparse LDL solvers factors the KKT system. Written in lower case in a
/// scenario file; any other name is rejected when the file is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DirectSolveMethod {
    /// Clarabel's own QDLDL (built in).
    Qdldl,
    /// The faer crate's sparse LDL (octcd's `faer` feature, Clarabel's `faer-sparse`).
    #[cfg(feature = "faer")]
    Faer,
}

impl DirectSolveMethod {
    /// The name Clarabel's `direct_solve_method` setting takes.
    pub fn clarabel_name(self) -> &'static str {
        match self {
            DirectSolveMethod::Qdldl => "qdldl",
            #[cfg(feature = "faer")]
            DirectSolveMethod::Faer => "faer",
        }
    }
}

impl Default for RelaxSettings {
    /// mu = 5 kW, tau = 0.05, lambda = 0.5 kW, Clarabel's default tolerances (1e-8): chosen by
    /// the sweeps in docs/relaxation.md, Measurements.
    fn default() -> Self {
        RelaxSettings {
            generator_smoothing_kw: 5.0,
            fill_smoothing: 0.05,
            weight_penalty_kw: 0.5,
            max_iterations: 200,
            gap_tolerance: 1e-8,
            feasibility_tolerance: 1e-8,
            reuse_solver: true,
            direct_solve_method: DirectSolveMethod::Qdldl,
        }
    }
}

impl RelaxSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        let bad = |field, value, reason| {
            Err(InvalidSetting { table: "relaxation", field, value, reason })
        };
        let positive = [
            ("generator_smoothing_kw", self.generator_smoothing_kw),
            ("fill_smoothing", self.fill_smoothing),
            ("weight_penalty_kw", self.weight_penalty_kw),
            ("gap_tolerance", self.gap_tolerance),
            ("feasibility_tolerance", self.feasibility_tolerance),
        ];
        for (field, value) in positive {
            if !value.is_finite() || value <= 0.0 {
                return bad(field, value, "must be a positive finite number");
            }
        }
        for (field, value) in [
            ("gap_tolerance", self.gap_tolerance),
            ("feasibility_tolerance", self.feasibility_tolerance),
        ] {
            if value >= 1.0 {
                return bad(field, value, "must be below 1");
            }
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "must be at least 1");
        }
        Ok(())
    }

    /// Clarabel's settings for these (validated) settings.
    pub(super) fn solver_settings(&self) -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(self.max_iterations)
            .tol_gap_abs(self.gap_tolerance)
            .tol_gap_rel(self.gap_tolerance)
            .tol_feas(self.feasibility_tolerance)
            // Data updates are refused once presolve or zero-dropping changed the structure.
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .direct_solve_method(self.direct_solve_method.clarabel_name().to_string())
            .build()
            .expect("every field set here is valid for Clarabel")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_validation_names_the_field() {
        let s = RelaxSettings { fill_smoothing: 0.0, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "fill_smoothing");
        let s = RelaxSettings { gap_tolerance: f64::NAN, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "gap_tolerance");
        let s = RelaxSettings { max_iterations: 0, ..RelaxSettings::default() };
        assert_eq!(s.validate().unwrap_err().field, "max_iterations");
        assert!(RelaxSettings::default().validate().is_ok());
        let parsed: RelaxSettings = toml::from_str("weight_penalty_kw = 2.0").unwrap();
        assert_eq!(parsed.weight_penalty_kw, 2.0);
        assert!(toml::from_str::<RelaxSettings>("lambda = 2.0").is_err());
        let parsed: RelaxSettings = toml::from_str(r#"direct_solve_method = "qdldl""#).unwrap();
        assert_eq!(parsed.direct_solve_method, DirectSolveMethod::Qdldl);
        let bad = toml::from_str::<RelaxSettings>(r#"direct_solve_method = "mkl""#).unwrap_err();
        assert!(bad.to_string().contains("qdldl"), "{bad}");
        let faer = toml::from_str::<RelaxSettings>(r#"direct_solve_method = "faer""#);
        assert_eq!(faer.is_ok(), cfg!(feature = "faer"), "faer only with the faer feature");
    }
}
