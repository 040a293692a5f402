//! The validated current field (docs/model.md §4), the bottom of the data flow beside
//! [`crate::model`]: [`CurrentField`], v(z, t) on depth bins at uniformly spaced times, built
//! only through [`CurrentField::new`], which checks what docs/model.md §4 rejects whatever the
//! source (shape, at least 2 steps and 1 bin, strictly increasing bins and uniform times,
//! finite and plausible speeds); and the [`Profiles`] every reader hands over, put on the
//! planning step by [`regularize`] (docs/model.md §4, "Irregular and gappy data").
//!
//! Nothing here reads or writes a file: the readers and writers of current data (long CSV,
//! NetCDF, and the field's constructors from them, [`CurrentField::from_path`] among them) are
//! the I/O layer above, [`crate::currents`], and the synthetic generator ([`crate::synth`])
//! builds its fields through [`CurrentField::new`] too.

mod profiles;
mod resample;

pub use profiles::{Clock, Profiles, step_words, time_label};
pub use resample::{
    Band, BinStats, DEFAULT_MAX_GAP_STEPS, DroppedBin, LISTED_BINS, MAX_GAP_STEPS_LIMIT,
    MAX_MISSING_FRACTION, RecordError, Resample, Resampling, Survey, regularize, survey,
};

use crate::input::{approx, echo, number};
use crate::model::{MAX_CURRENT_SPEED_M_S, MAX_OCEAN_DEPTH_M};

/// A current field v(z, t) on depth bins z_1 < ... < z_n at uniformly spaced times.
///
/// Build one with [`CurrentField::new`] (or a reader), which validates it; the fields are public
/// for reading, and [`CurrentField::validate`] checks a field assembled by hand.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentField {
    /// The time stamp of each step as it appeared in the source (RFC 3339 or hours).
    pub time_labels: Vec<String>,
    /// Hours from the first time stamp to each step (0 for the first).
    pub times_h: Vec<f64>,
    /// Time step in hours (uniform).
    pub dt_h: f64,
    /// Depth of each bin in metres, strictly increasing (positive down).
    pub bin_depths_m: Vec<f64>,
    /// Current speed in m/s, row-major: `speed_m_s[step * bin_depths_m.len() + bin]`.
    pub speed_m_s: Vec<f64>,
}

/// Largest number of data rows (and so of cells, steps × bins) a reader accepts: ten years of
/// hourly 79-bin profiles are 6.9 million. Checked row by row, before the field is allocated.
pub const MAX_CELLS: usize = 10_000_000;

/// Consecutive time steps may differ from the first step by this fraction of it (docs/model.md §4 says
/// 1e-6 h for hourly data; relative, so it stays below a short step).
pub const TIME_STEP_RELATIVE_TOLERANCE: f64 = 1e-6;

/// Shortest time step, h (one second, the finest ADCP sampling): below it the pumping powers
/// zeta kappa dv / dt of docs/model.md §6 run to infinity.
pub const MIN_TIME_STEP_H: f64 = 1.0 / 3600.0;

/// Time stamps as hours lose a few units in the last place (RFC 3339 stamps are hours since
/// 1970, about 4e5); steps are compared to within this many units of the larger stamp besides
/// the relative tolerance.
const TIME_ROUNDING_ULPS: f64 = 8.0;

/// What a single-depth record can be planned with, as the refusals of the planners that move
/// say it (docs/model.md §7, "The fixed-depth evaluation").
pub const HOLD_HINT: &str = "--planner hold holds the turbine at its depth, in plan, optimize, \
     certify and sensitivity (docs/model.md §7)";

/// A current field that breaks a rule of docs/model.md §4, whatever its source. Steps and bins are
/// 0-based indices; a reader turns them into its own locations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldError {
    /// The vectors do not fit together.
    #[error(
        "{labels} time labels, {times} times, {bins} bins and {speeds} speeds do not make a \
         steps × bins field"
    )]
    Shape {
        /// Time labels given.
        labels: usize,
        /// Times given.
        times: usize,
        /// Bins given.
        bins: usize,
        /// Speeds given.
        speeds: usize,
    },
    /// Fewer than two time stamps.
    #[error("needs at least 2 time steps, found {0}")]
    TooFewSteps(usize),
    /// Fewer than two depth bins where a band of depths is needed.
    #[error(
        "needs at least 2 depth bins to interpolate, found {0}: the planners move the turbine \
         across a band of depths, which a single-depth record (a current meter) does not \
         describe; {HOLD_HINT}, and octcd currents shows the record"
    )]
    TooFewBins(usize),
    /// A bin depth that is not finite, negative, too deep or not above the previous one.
    #[error("depth bin {bin} at {} m {problem}", number(*.depth_m))]
    BinDepth {
        /// The bin.
        bin: usize,
        /// Its depth, m.
        depth_m: f64,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// A time that is not a finite number of hours.
    #[error("the time of step {step} is {} h, not a finite number", number(*.time_h))]
    Time {
        /// The step.
        step: usize,
        /// Its time, h.
        time_h: f64,
    },
    /// Times that do not strictly increase.
    #[error(
        "time step of {} h after `{time}` is not positive: times must strictly increase",
        number(*.got_h)
    )]
    NonPositiveStep {
        /// The step that does not follow its predecessor.
        step: usize,
        /// The previous time stamp as written (echoed).
        time: String,
        /// This step, h.
        got_h: f64,
    },
    /// A time step shorter than [`MIN_TIME_STEP_H`].
    #[error(
        "time step of {} h after `{time}` is shorter than one second ({} h)",
        number(*.got_h),
        number(MIN_TIME_STEP_H)
    )]
    StepTooShort {
        /// The previous time stamp as written (echoed).
        time: String,
        /// The first step, h.
        got_h: f64,
    },
    /// Time stamps not evenly spaced.
    #[error(
        "time step of {} h after `{time}`, expected {} h like the first step",
        number(*.got_h),
        number(*.expected_h)
    )]
    NonUniformStep {
        /// The step that breaks the spacing.
        step: usize,
        /// The previous time stamp as written (echoed).
        time: String,
        /// The first step, h.
        expected_h: f64,
        /// This step, h.
        got_h: f64,
    },
    /// A hand-built field whose times do not start at 0 or whose `dt_h` is not its first step.
    #[error(
        "times_h must start at 0 and dt_h be the first step ({} h); got times_h[0] = {} h, \
         dt_h = {} h",
        number(*.first_step_h),
        number(*.first_h),
        number(*.dt_h)
    )]
    Origin {
        /// `times_h[0]`, h.
        first_h: f64,
        /// `times_h[1] - times_h[0]`, h.
        first_step_h: f64,
        /// The field's dt_h, h.
        dt_h: f64,
    },
    /// A speed that is not finite, negative or implausibly fast.
    #[error("speed {} m/s at step {step}, bin {bin} {problem}", approx(*.speed_m_s))]
    Speed {
        /// The step.
        step: usize,
        /// The bin.
        bin: usize,
        /// The speed, m/s.
        speed_m_s: f64,
        /// The rule it breaks.
        problem: &'static str,
    },
    /// Every speed is 0.
    #[error("{NO_CURRENT_RULE}")]
    NoCurrent,
}

/// A field whose every speed is 0: no design generates anything on it, so every P/m_t is 0
/// and every comparison of designs (a change in percent, a gap) is 0/0.
pub(crate) const NO_CURRENT_RULE: &str = "every speed is 0 m/s: a field without current generates no power, \
     so no design can be compared with another";

/// What a speed at or above [`MAX_CURRENT_SPEED_M_S`] breaks, in words.
pub(crate) const SPEED_LIMIT_RULE: &str = "is above the limit of 10 m/s: ocean currents stay far below it (docs/model.md §10: about 2 m/s)";

/// What a bin deeper than [`MAX_OCEAN_DEPTH_M`] breaks, in words.
pub(crate) const DEPTH_LIMIT_RULE: &str = "is deeper than any ocean (11000 m)";

impl CurrentField {
    /// A field from its parts, validated against docs/model.md §4 whatever their source.
    ///
    /// `times_h` may start anywhere (hours since 1970 for instance); the field stores them from
    /// the first, and its step `dt_h` is the first difference. Checked, in this order: the
    /// lengths fit (`speed_m_s` has `times_h.len() * bin_depths_m.len()` values, one label per
    /// time), at least 2 steps and 1 bin (a single-depth record, which only `--planner hold`
    /// plans: docs/model.md §7), bins finite in [0, [`MAX_OCEAN_DEPTH_M`]] and
    /// strictly increasing, times finite and strictly increasing, the first step at least
    /// [`MIN_TIME_STEP_H`], every step within [`TIME_STEP_RELATIVE_TOLERANCE`] of the first,
    /// speeds finite in [0, [`MAX_CURRENT_SPEED_M_S`]] and not all 0.
    pub fn new(
        time_labels: Vec<String>,
        times_h: Vec<f64>,
        bin_depths_m: Vec<f64>,
        speed_m_s: Vec<f64>,
    ) -> Result<CurrentField, FieldError> {
        let t0 = times_h.first().copied().unwrap_or(0.0);
        let dt_h = if times_h.len() >= 2 { times_h[1] - t0 } else { 0.0 };
        let mut field = CurrentField { time_labels, times_h, dt_h, bin_depths_m, speed_m_s };
        field.check()?;
        if t0 != 0.0 {
            for t in &mut field.times_h {
                *t -= t0;
            }
        }
        Ok(field)
    }

    /// Checks a field against the rules of [`CurrentField::new`], and that its times start at
    /// 0 with `dt_h` the first step; for fields assembled by hand.
    pub fn validate(&self) -> Result<(), FieldError> {
        self.check()?;
        let first_step_h = self.times_h[1] - self.times_h[0];
        if self.times_h[0] != 0.0 || self.dt_h != first_step_h {
            return Err(FieldError::Origin {
                first_h: self.times_h[0],
                first_step_h,
                dt_h: self.dt_h,
            });
        }
        Ok(())
    }

    /// The checks of [`CurrentField::new`], on times from any origin.
    fn check(&self) -> Result<(), FieldError> {
        let (steps, bins) = (self.times_h.len(), self.bin_depths_m.len());
        if self.time_labels.len() != steps || steps.checked_mul(bins) != Some(self.speed_m_s.len())
        {
            return Err(FieldError::Shape {
                labels: self.time_labels.len(),
                times: steps,
                bins,
                speeds: self.speed_m_s.len(),
            });
        }
        if steps < 2 {
            return Err(FieldError::TooFewSteps(steps));
        }
        if bins < 1 {
            return Err(FieldError::TooFewBins(bins));
        }
        check_bins(&self.bin_depths_m)?;
        if let Some(step) = self.times_h.iter().position(|t| !t.is_finite()) {
            return Err(FieldError::Time { step, time_h: self.times_h[step] });
        }
        let dt_h = self.times_h[1] - self.times_h[0];
        for step in 1..steps {
            let (before, now) = (self.times_h[step - 1], self.times_h[step]);
            let got_h = now - before;
            let time = || echo(&self.time_labels[step - 1]);
            if got_h <= 0.0 {
                return Err(FieldError::NonPositiveStep { step, time: time(), got_h });
            }
            if step == 1 && got_h < MIN_TIME_STEP_H {
                return Err(FieldError::StepTooShort { time: time(), got_h });
            }
            let rounding = TIME_ROUNDING_ULPS * f64::EPSILON * before.abs().max(now.abs());
            if (got_h - dt_h).abs() > TIME_STEP_RELATIVE_TOLERANCE * dt_h + rounding {
                let expected_h = dt_h;
                return Err(FieldError::NonUniformStep { step, time: time(), expected_h, got_h });
            }
        }
        let plausible = 0.0..=MAX_CURRENT_SPEED_M_S;
        if let Some(i) = self.speed_m_s.iter().position(|v| !plausible.contains(v)) {
            let speed_m_s = self.speed_m_s[i];
            let problem = if !speed_m_s.is_finite() {
                "is not a finite number"
            } else if speed_m_s < 0.0 {
                "is negative"
            } else {
                SPEED_LIMIT_RULE
            };
            return Err(FieldError::Speed { step: i / bins, bin: i % bins, speed_m_s, problem });
        }
        if self.speed_m_s.iter().all(|&v| v == 0.0) {
            return Err(FieldError::NoCurrent);
        }
        Ok(())
    }

    /// Number of time steps.
    pub fn steps(&self) -> usize {
        self.times_h.len()
    }

    /// The speeds of all bins at one step.
    pub fn speeds_at(&self, step: usize) -> &[f64] {
        let n = self.bin_depths_m.len();
        &self.speed_m_s[step * n..(step + 1) * n]
    }
}

/// The bins' depths finite in [0, [`MAX_OCEAN_DEPTH_M`]] and strictly increasing: the rule of
/// [`CurrentField::new`] and of every reader's [`Profiles`].
fn check_bins(bin_depths_m: &[f64]) -> Result<(), FieldError> {
    for (bin, &depth_m) in bin_depths_m.iter().enumerate() {
        let problem = if !depth_m.is_finite() {
            "is not a finite number"
        } else if depth_m < 0.0 {
            "is negative (depth is positive down)"
        } else if depth_m > MAX_OCEAN_DEPTH_M {
            DEPTH_LIMIT_RULE
        } else if bin > 0 && depth_m <= bin_depths_m[bin - 1] {
            "is not deeper than the bin before: bins must strictly increase"
        } else {
            continue;
        };
        return Err(FieldError::BinDepth { bin, depth_m, problem });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(steps: usize) -> (Vec<String>, Vec<f64>, Vec<f64>, Vec<f64>) {
        let labels = (0..steps).map(|k| format!("{k}")).collect();
        let times = (0..steps).map(|k| k as f64).collect();
        (labels, times, vec![40.0, 100.0, 160.0], vec![1.2; steps * 3])
    }

    #[test]
    fn a_valid_field_is_built_from_its_first_time() {
        let (labels, _, bins, speeds) = parts(3);
        let f =
            CurrentField::new(labels, vec![420_000.0, 420_000.5, 420_001.0], bins, speeds).unwrap();
        assert_eq!((f.times_h.clone(), f.dt_h), (vec![0.0, 0.5, 1.0], 0.5));
        assert!(f.validate().is_ok());
    }

    #[test]
    fn shape_and_counts_are_checked() {
        let (labels, times, bins, mut speeds) = parts(3);
        speeds.pop();
        assert!(matches!(
            CurrentField::new(labels.clone(), times.clone(), bins.clone(), speeds),
            Err(FieldError::Shape { speeds: 8, .. })
        ));
        let (l1, t1, _, _) = parts(1);
        assert_eq!(
            CurrentField::new(l1, t1, bins.clone(), vec![1.0; 3]),
            Err(FieldError::TooFewSteps(1))
        );
        // A single-depth record is a field (of `--planner hold`); no bin is none.
        assert!(CurrentField::new(labels.clone(), times.clone(), vec![40.0], vec![1.0; 3]).is_ok());
        assert!(matches!(
            CurrentField::new(labels, times, vec![], vec![]),
            Err(FieldError::Shape { .. } | FieldError::TooFewBins(0))
        ));
    }

    #[test]
    fn bins_must_be_finite_shallow_enough_and_increasing() {
        for (bins, bad_bin) in [
            (vec![40.0, 40.0, 160.0], 1),
            (vec![40.0, 30.0, 160.0], 1),
            (vec![-1.0, 100.0, 160.0], 0),
            (vec![40.0, 100.0, f64::NAN], 2),
            (vec![40.0, 100.0, 20_000.0], 2),
        ] {
            let (labels, times, _, speeds) = parts(3);
            match CurrentField::new(labels, times, bins, speeds) {
                Err(FieldError::BinDepth { bin, .. }) => assert_eq!(bin, bad_bin),
                other => panic!("{other:?}"),
            }
        }
    }

    #[test]
    fn times_must_strictly_increase_by_a_positive_uniform_step() {
        let (labels, _, bins, speeds) = parts(3);
        let with = |times: Vec<f64>| {
            CurrentField::new(labels.clone(), times, bins.clone(), speeds.clone()).unwrap_err()
        };
        assert!(matches!(with(vec![0.0, 0.0, 1.0]), FieldError::NonPositiveStep { step: 1, .. }));
        assert!(matches!(with(vec![1.0, 0.0, -1.0]), FieldError::NonPositiveStep { step: 1, .. }));
        assert!(matches!(with(vec![0.0, 1.0, 1.0]), FieldError::NonPositiveStep { step: 2, .. }));
        assert!(matches!(with(vec![0.0, 1.0, 2.5]), FieldError::NonUniformStep { step: 2, .. }));
        assert!(matches!(with(vec![0.0, f64::INFINITY, 2.0]), FieldError::Time { step: 1, .. }));
        assert!(matches!(with(vec![0.0, 1e-6, 2e-6]), FieldError::StepTooShort { .. }));
    }

    #[test]
    fn time_tolerance_is_relative_to_the_step() {
        let (labels, _, bins, speeds) = parts(3);
        let build = |times: Vec<f64>| {
            CurrentField::new(labels.clone(), times, bins.clone(), speeds.clone())
        };
        // Hourly: 0.5e-6 h off is within 1e-6 of the step.
        assert!(build(vec![0.0, 1.0, 2.0 + 0.5e-6]).is_ok());
        assert!(build(vec![0.0, 1.0, 2.0 + 2e-6]).is_err());
        // One-second steps: the same 0.5e-6 h is 0.18 % of the step, far off; the former
        // absolute 1e-6 h tolerance accepted it.
        let s = 1.0 / 3600.0;
        assert!(build(vec![0.0, s, 2.0 * s]).is_ok());
        assert!(matches!(
            build(vec![0.0, s, 2.0 * s + 0.5e-6]),
            Err(FieldError::NonUniformStep { step: 2, .. })
        ));
        // Hours since 1970 in 1 s steps round in the last places, and are still uniform.
        let t0 = 480_000.0;
        assert!(build(vec![t0, t0 + s, t0 + 2.0 * s]).is_ok());
    }

    #[test]
    fn speeds_must_be_finite_non_negative_and_plausible() {
        for (value, problem) in [
            (f64::NAN, "finite"),
            (-0.1, "negative"),
            (1e6, "10 m/s"),
            (f64::INFINITY, "finite"),
            (10.000_001, "10 m/s"),
        ] {
            let (labels, times, bins, mut speeds) = parts(3);
            speeds[5] = value;
            let e = CurrentField::new(labels, times, bins, speeds).unwrap_err();
            assert!(matches!(e, FieldError::Speed { step: 1, bin: 2, .. }), "{e:?}");
            assert!(e.to_string().contains(problem), "{e}");
        }
        let (labels, times, bins, mut speeds) = parts(3);
        speeds[5] = MAX_CURRENT_SPEED_M_S;
        assert!(CurrentField::new(labels, times, bins, speeds).is_ok());
    }

    #[test]
    fn a_field_without_current_is_refused() {
        let (labels, times, bins, _) = parts(3);
        let e = CurrentField::new(labels.clone(), times.clone(), bins.clone(), vec![0.0; 9]);
        assert_eq!(e.unwrap_err(), FieldError::NoCurrent);
        let mut speeds = vec![0.0; 9];
        speeds[8] = 0.01; // one moving cell is a field
        assert!(CurrentField::new(labels, times, bins, speeds).is_ok());
    }

    #[test]
    fn the_limit_rules_say_the_limits() {
        assert!(SPEED_LIMIT_RULE.contains(&number(MAX_CURRENT_SPEED_M_S)));
        assert!(DEPTH_LIMIT_RULE.contains(&number(MAX_OCEAN_DEPTH_M)));
    }

    #[test]
    fn hand_built_fields_are_checked_for_their_origin_and_step() {
        let (labels, times, bins, speeds) = parts(3);
        let mut f = CurrentField::new(labels, times, bins, speeds).unwrap();
        f.dt_h = 2.0;
        assert!(matches!(f.validate(), Err(FieldError::Origin { .. })));
        f.dt_h = 1.0;
        f.times_h = vec![1.0, 2.0, 3.0];
        assert!(matches!(f.validate(), Err(FieldError::Origin { .. })));
    }
}
