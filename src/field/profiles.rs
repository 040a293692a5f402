//! What every reader of current data hands over (docs/model.md §4): [`Profiles`], speeds at
//! fixed depth bins at increasing times with NaN where a value is missing, on a [`Clock`];
//! [`super::regularize`] puts them on the planning step.

#[cfg(doc)]
use super::CurrentField;
use super::{FieldError, check_bins};
use crate::input::number;
#[cfg(doc)]
use crate::model::MAX_OCEAN_DEPTH_M;

/// What the profile times count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// Hours since 1970-01-01T00:00:00Z.
    Utc,
    /// Plain hours from an unstated origin (a CSV of numbers of hours).
    Hours,
}

/// Speeds at fixed depth bins at increasing times, as a reader found them.
#[derive(Debug, Clone, PartialEq)]
pub struct Profiles {
    /// What the times count.
    pub clock: Clock,
    /// The time of each profile, h, strictly increasing.
    pub times_h: Vec<f64>,
    /// The time stamps as written, one per profile, if the source has them (a CSV's): a record
    /// taken as it is keeps them.
    pub labels: Option<Vec<String>>,
    /// Depth of each bin, m, positive down, strictly increasing.
    pub bin_depths_m: Vec<f64>,
    /// Speed, m/s, row-major `[profile * bins + bin]`; NaN where missing.
    pub speed_m_s: Vec<f64>,
}

impl Profiles {
    /// Profiles from arrays held elsewhere (the Python package's `CurrentField`), checked as a
    /// reader checks its axes: one speed per (time, bin), at least 2 of each, times finite and
    /// strictly increasing, bins finite in [0, [`MAX_OCEAN_DEPTH_M`]] and strictly increasing,
    /// each speed NaN (missing) or finite. The speeds' range is checked on the planning field,
    /// as for every reader ([`CurrentField::new`]).
    pub fn new(
        clock: Clock,
        times_h: Vec<f64>,
        bin_depths_m: Vec<f64>,
        speed_m_s: Vec<f64>,
    ) -> Result<Profiles, FieldError> {
        let (steps, bins) = (times_h.len(), bin_depths_m.len());
        if steps.checked_mul(bins) != Some(speed_m_s.len()) {
            let speeds = speed_m_s.len();
            return Err(FieldError::Shape { labels: steps, times: steps, bins, speeds });
        }
        if steps < 2 {
            return Err(FieldError::TooFewSteps(steps));
        }
        if bins < 2 {
            return Err(FieldError::TooFewBins(bins));
        }
        check_bins(&bin_depths_m)?;
        for (step, &time_h) in times_h.iter().enumerate() {
            if !time_h.is_finite() {
                return Err(FieldError::Time { step, time_h });
            }
            if step > 0 && time_h <= times_h[step - 1] {
                let before = times_h[step - 1];
                let time = time_label(clock, before);
                return Err(FieldError::NonPositiveStep { step, time, got_h: time_h - before });
            }
        }
        if let Some(i) = speed_m_s.iter().position(|v| v.is_infinite()) {
            let (step, bin, speed_m_s) = (i / bins, i % bins, speed_m_s[i]);
            let problem = "is not a finite number (NaN marks a missing value)";
            return Err(FieldError::Speed { step, bin, speed_m_s, problem });
        }
        Ok(Profiles { clock, times_h, labels: None, bin_depths_m, speed_m_s })
    }
}

/// A time step for people: `5 min` below an hour, else `3 h`, to six significant digits, so
/// that the rounding of hours since 1970 (a 5-minute step read as 0.08333333331393078 h)
/// does not show.
pub fn step_words(dt_h: f64) -> String {
    match dt_h < 1.0 {
        true => format!("{} min", crate::input::approx(dt_h * 60.0)),
        false => format!("{} h", crate::input::approx(dt_h)),
    }
}

/// The time `t_h` as a label on `clock`: RFC 3339 UTC, or a number of hours.
pub fn time_label(clock: Clock, t_h: f64) -> String {
    match clock {
        Clock::Hours => number(t_h),
        Clock::Utc => {
            // To the microsecond, as an instrument's clock may stamp (00:22:30.001030); but
            // hours since 1970 in f64 carry about 0.2 µs of rounding, and a planning step's
            // multiple of them a few times more, which printed .72 s as 17:52:30.720001Z: a
            // time within 2 µs of a whole millisecond is that millisecond.
            let exact_us = t_h * 3.6e9;
            let ms_us = (t_h * 3.6e6).round() * 1e3;
            let us = match (exact_us - ms_us).abs() <= 2.0 {
                true => ms_us,
                false => exact_us.round(),
            };
            let secs = (us / 1e6).floor();
            let nanos = ((us - secs * 1e6) * 1e3).clamp(0.0, 999_999_999.0) as u32;
            match chrono::DateTime::from_timestamp(secs as i64, nanos) {
                Some(t) => t.to_rfc3339_opts(chrono::SecondsFormat::AutoSi, true),
                None => format!("{} h since 1970", number(t_h)),
            }
        }
    }
}
