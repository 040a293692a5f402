//! A synthetic Florida Current (MODEL.md §10) for runs without ADCP data.
//!
//! The speed at depth `z` (m) and time `t` (h) is
//!
//! ```text
//! v(z, t) = soft_clamp( U(t) * shape(z - z_c(t)) + tide(t) + noise(z, t) )
//! U(t)    = MEAN_CORE_SPEED_M_S + CORE_SPEED_SWING_M_S * m_u(t)
//! z_c(t)  = MEAN_CORE_DEPTH_M * exp(CORE_DEPTH_LOG_SWING * m_z(t))
//! shape(s) = exp(-(s / CORE_HALF_WIDTH_M)^2)               above the core (s < 0)
//!          = exp(-(sqrt(s^2 + R^2) - R) / DECAY_DEPTH_M)   below it, R = CORE_ROUNDING_M
//! ```
//!
//! `m_u`, `m_z` are unit-variance meanders (sums of sinusoids with 2–21 day periods and seeded
//! phases), `tide` is M2 + K1 + O1 with seeded phases, and `noise` is red noise: a few smooth
//! vertical modes, each an AR(1) process in time. Every random number is drawn from one
//! `ChaCha8Rng` in a fixed order, so a field depends only on the settings.

use crate::currents::CurrentField;
use chrono::{DateTime, SecondsFormat};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::f64::consts::TAU;

/// Depth of the shallowest bin (m): the paper's ADCP bins start near the surface.
const TOP_BIN_M: f64 = 10.0;
/// Bin spacing (m), as the paper's ADCP (MODEL §4: 5 m bins to 400 m).
const BIN_SPACING_M: f64 = 5.0;
/// Bins from 10 m to 400 m inclusive.
const BIN_COUNT: usize = 79;

// Every value below is a choice (MODEL §10 gives statistics, not a model), tuned so that 30
// hourly days give about 1.4 / 0.9 / 0.4 m/s mean at 50 / 150 / 300 m and a few percent of
// hours out of the baseline envelope, for most seeds and not just the default one.

/// Mean core speed (m/s): §10 puts the core near 1.7 m/s, reached here in the meanders' highs.
const MEAN_CORE_SPEED_M_S: f64 = 1.45;
/// Standard deviation of the meandering core speed (m/s), sized so that low events like
/// 25 Sep 2017 (0.87 m/s at 75 m) leave a few percent of hours out of the baseline envelope.
const CORE_SPEED_SWING_M_S: f64 = 0.27;
/// Median core depth (m): the jet is surface-intensified (§10).
const MEAN_CORE_DEPTH_M: f64 = 30.0;
/// Log-standard deviation of the core depth, so the core sometimes sinks below 50 m and the
/// band has a subsurface maximum (then depth choice matters): about 9% of hours.
const CORE_DEPTH_LOG_SWING: f64 = 0.55;
/// Gaussian half-width of the profile above the core (m): wide, so a deep core still leaves a
/// strong surface flow.
const CORE_HALF_WIDTH_M: f64 = 120.0;
/// Rounds the profile's peak so it has no kink at the core (m).
const CORE_ROUNDING_M: f64 = 30.0;
/// E-folding depth below the core (m), fitted to the 50 / 150 / 300 m means above.
const DECAY_DEPTH_M: f64 = 185.0;
/// Meander periods (days), spread over the 2–21 day band of §10; many short ones so that a
/// 30-day record sees several low events rather than one or none. Both meanders (speed and
/// depth) use these periods with independent phases.
const MEANDER_PERIODS_D: [f64; 10] = [2.0, 2.6, 3.3, 4.3, 5.6, 7.2, 9.3, 12.0, 16.0, 21.0];
/// Relative weight of each period: the longest are damped so a 30-day mean does not hinge on
/// where a 21-day swing happens to fall.
const MEANDER_WEIGHTS: [f64; 10] = [1.0, 1.0, 1.0, 1.0, 1.0, 0.9, 0.8, 0.6, 0.45, 0.35];
/// Tidal constituents (period h, amplitude m/s): the periods are M2, K1, O1 (§10); the
/// amplitudes are depth-independent (barotropic) and, with the red noise, give hour-scale
/// swings like the 0.35–1.64 m/s of the 25 Sep 2017 low event.
const TIDES: [(f64, f64); 3] = [(12.42, 0.10), (23.93, 0.06), (25.82, 0.05)];
/// Standard deviation of the red noise (m/s).
const NOISE_STD_M_S: f64 = 0.08;
/// Correlation time of the red noise (h): longer than a step, shorter than a tide.
const NOISE_CORRELATION_H: f64 = 6.0;
/// Weights of the vertical noise modes cos(m π (z - top) / span), m = 0, 1, ...: a few smooth
/// modes keep the noise correlated and smooth in depth.
const NOISE_MODE_WEIGHTS: [f64; 4] = [1.0, 0.7, 0.5, 0.35];
/// Soft floor (m/s): §10 sees 0.2 m/s as the low end over 50–350 m.
const FLOOR_M_S: f64 = 0.2;
/// Soft cap (m/s): above the 2.09 m/s of hurricane Irma at 75 m (§10).
const CAP_M_S: f64 = 2.4;
/// Width of the floor's and cap's smooth knee (m/s).
const KNEE_M_S: f64 = 0.05;
/// Guards against allocating a field nobody meant to ask for (over a century hourly).
const MAX_STEPS: usize = 1_000_000;

/// Settings of the synthetic Florida Current.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthSettings {
    /// Length of the record in days (default 30, as the paper's one month).
    pub days: f64,
    /// Time step in minutes (default 60, hourly as the paper's ADCP data); a whole number of
    /// seconds.
    pub step_minutes: f64,
    /// Seed of the random number generator (default 20170901).
    pub seed: u64,
    /// Unix time of the first step in seconds (default 2017-09-01T00:00:00Z).
    pub start_unix_s: i64,
}

impl Default for SynthSettings {
    fn default() -> Self {
        Self { days: 30.0, step_minutes: 60.0, seed: 20_170_901, start_unix_s: 1_504_224_000 }
    }
}

/// Invalid synthetic-current settings; messages name the command-line flag.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A length that must be a positive finite number is not.
    #[error("{flag} must be a positive finite number, got {value}")]
    NotPositive {
        /// The flag, e.g. `--days`.
        flag: &'static str,
        /// The value given.
        value: f64,
    },
    /// The step is not a whole (nonzero) number of seconds, so labels would drift.
    #[error("--step-minutes must be a whole number of seconds, got {step_minutes} min")]
    FractionalSecond {
        /// The step given, in minutes.
        step_minutes: f64,
    },
    /// The record has fewer than two steps or more than the guard allows.
    #[error("--days {days} at --step-minutes {step_minutes} gives {steps} steps; need 2 to {max}")]
    StepCount {
        /// Days given.
        days: f64,
        /// Step given, in minutes.
        step_minutes: f64,
        /// Resulting number of steps.
        steps: usize,
        /// Largest number of steps allowed.
        max: usize,
    },
    /// A time label would fall outside the representable calendar.
    #[error("start time {start_unix_s} s (Unix) is out of the representable range")]
    StartOutOfRange {
        /// The start given, in Unix seconds.
        start_unix_s: i64,
    },
}

impl SynthSettings {
    /// Checks the settings; on success `generate` cannot fail.
    pub fn validate(&self) -> Result<(), SynthError> {
        self.plan().map(|_| ())
    }

    /// Returns the number of steps and the step in whole seconds.
    fn plan(&self) -> Result<(usize, i64), SynthError> {
        for (flag, value) in [("--days", self.days), ("--step-minutes", self.step_minutes)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SynthError::NotPositive { flag, value });
            }
        }
        let step_s = self.step_minutes * 60.0;
        if step_s.round() < 1.0 || (step_s - step_s.round()).abs() > 1e-6 {
            return Err(SynthError::FractionalSecond { step_minutes: self.step_minutes });
        }
        // The small tolerance keeps 30 days / 60 min at exactly 720 steps despite rounding.
        let ratio = self.days * 1440.0 / self.step_minutes + 1e-9;
        let steps = if ratio >= (MAX_STEPS + 1) as f64 { MAX_STEPS + 1 } else { ratio as usize };
        if !(2..=MAX_STEPS).contains(&steps) {
            let (days, step_minutes) = (self.days, self.step_minutes);
            return Err(SynthError::StepCount { days, step_minutes, steps, max: MAX_STEPS });
        }
        let step_s = step_s.round() as i64;
        let last =
            (steps as i64 - 1).checked_mul(step_s).and_then(|d| self.start_unix_s.checked_add(d));
        if last.and_then(|s| DateTime::from_timestamp(s, 0)).is_none()
            || DateTime::from_timestamp(self.start_unix_s, 0).is_none()
        {
            return Err(SynthError::StartOutOfRange { start_unix_s: self.start_unix_s });
        }
        Ok((steps, step_s))
    }
}

/// A unit-variance sum of sinusoids over the meander periods with seeded phases.
struct Meander {
    /// (angular frequency 1/h, phase, weight) of each period.
    parts: Vec<(f64, f64, f64)>,
}

impl Meander {
    fn new(rng: &mut ChaCha8Rng) -> Self {
        let norm = (MEANDER_WEIGHTS.iter().map(|w| w * w).sum::<f64>() / 2.0).sqrt();
        let parts = MEANDER_PERIODS_D
            .iter()
            .zip(MEANDER_WEIGHTS)
            .map(|(period_d, w)| (TAU / (period_d * 24.0), TAU * rng.random::<f64>(), w / norm))
            .collect();
        Self { parts }
    }

    fn at(&self, t_h: f64) -> f64 {
        self.parts.iter().map(|(omega, phase, w)| w * (omega * t_h + phase).sin()).sum()
    }
}

/// Jet profile relative to the core speed, with `s` the depth below the core (m).
fn shape(s_m: f64) -> f64 {
    if s_m < 0.0 {
        (-(s_m / CORE_HALF_WIDTH_M).powi(2)).exp()
    } else {
        (-((s_m * s_m + CORE_ROUNDING_M * CORE_ROUNDING_M).sqrt() - CORE_ROUNDING_M)
            / DECAY_DEPTH_M)
            .exp()
    }
}

/// Smooth floor and cap: near-identity inside, never below `FLOOR_M_S` or above `CAP_M_S`.
fn soft_clamp(v_m_s: f64) -> f64 {
    // Far above the knee softplus is x to within 1e-14 m/s; skipping it saves time and overflow.
    let softplus =
        |x: f64| if x > 30.0 * KNEE_M_S { x } else { KNEE_M_S * (x / KNEE_M_S).exp().ln_1p() };
    let floored = FLOOR_M_S + softplus(v_m_s - FLOOR_M_S);
    // Rounding can push the composition a hair past the bounds; the clamp only guards that.
    (CAP_M_S - softplus(CAP_M_S - floored)).clamp(FLOOR_M_S, CAP_M_S)
}

/// Generates the synthetic current field for `settings`.
pub fn generate(settings: &SynthSettings) -> Result<CurrentField, SynthError> {
    let (steps, step_s) = settings.plan()?;
    let dt_h = step_s as f64 / 3600.0;
    let bin_depths_m: Vec<f64> =
        (0..BIN_COUNT).map(|i| TOP_BIN_M + BIN_SPACING_M * i as f64).collect();
    let span_m = bin_depths_m[BIN_COUNT - 1] - TOP_BIN_M;
    // Vertical noise modes, normalised so the noise's standard deviation is at most
    // NOISE_STD_M_S at any depth (reached at the top and bottom bins).
    let mode_norm = NOISE_MODE_WEIGHTS.iter().map(|w| w * w).sum::<f64>().sqrt();
    let modes: Vec<Vec<f64>> = NOISE_MODE_WEIGHTS
        .iter()
        .enumerate()
        .map(|(m, w)| {
            let kz = m as f64 * std::f64::consts::PI / span_m;
            bin_depths_m.iter().map(|z| w / mode_norm * (kz * (z - TOP_BIN_M)).cos()).collect()
        })
        .collect();

    // Draw order: speed meander, depth meander, tidal phases, then noise step by step.
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let speed_meander = Meander::new(&mut rng);
    let depth_meander = Meander::new(&mut rng);
    let tides: Vec<(f64, f64, f64)> = TIDES
        .iter()
        .map(|&(period_h, amp)| (TAU / period_h, TAU * rng.random::<f64>(), amp))
        .collect();
    let rho = (-dt_h / NOISE_CORRELATION_H).exp();
    let innovation = (1.0 - rho * rho).sqrt();
    let mut noise: Vec<f64> = vec![0.0; NOISE_MODE_WEIGHTS.len()];

    let mut time_labels = Vec::with_capacity(steps);
    let mut times_h = Vec::with_capacity(steps);
    let mut speed_m_s = Vec::with_capacity(steps * BIN_COUNT);
    for k in 0..steps {
        let t_h = k as f64 * dt_h;
        for a in noise.iter_mut() {
            let eps: f64 = rng.sample(StandardNormal);
            // The first step starts in the stationary distribution, not at zero.
            *a = if k == 0 { eps } else { rho * *a + innovation * eps };
        }
        let core_speed_m_s = MEAN_CORE_SPEED_M_S + CORE_SPEED_SWING_M_S * speed_meander.at(t_h);
        let core_depth_m = MEAN_CORE_DEPTH_M * (CORE_DEPTH_LOG_SWING * depth_meander.at(t_h)).exp();
        let tide_m_s: f64 =
            tides.iter().map(|(omega, phase, amp)| amp * (omega * t_h + phase).sin()).sum();
        for (i, z) in bin_depths_m.iter().enumerate() {
            let red_m_s: f64 = modes.iter().zip(&noise).map(|(mode, a)| mode[i] * a).sum();
            let raw = core_speed_m_s * shape(z - core_depth_m) + tide_m_s + NOISE_STD_M_S * red_m_s;
            speed_m_s.push(soft_clamp(raw));
        }
        let unix_s = settings.start_unix_s + k as i64 * step_s;
        let label = DateTime::from_timestamp(unix_s, 0).expect("range checked in plan");
        time_labels.push(label.to_rfc3339_opts(SecondsFormat::Secs, true));
        times_h.push(t_h);
    }
    Ok(CurrentField { time_labels, times_h, dt_h, bin_depths_m, speed_m_s })
}
