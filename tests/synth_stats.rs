//! The synthetic Florida Current (`octcd::synth`): its statistics against MODEL.md §10 and the
//! targets of the default record, determinism, time labels and settings validation.

use chrono::DateTime;
use octcd::currents::CurrentField;
use octcd::synth::{SynthError, SynthSettings, generate};

/// Speed at `depth_m` and `step`, linearly interpolated between bins (MODEL §4).
fn speed_at(field: &CurrentField, step: usize, depth_m: f64) -> f64 {
    let bins = &field.bin_depths_m;
    let upper = bins.iter().position(|&z| z >= depth_m).expect("depth within the bins");
    let speeds = field.speeds_at(step);
    if upper == 0 {
        return speeds[0];
    }
    let w = (depth_m - bins[upper - 1]) / (bins[upper] - bins[upper - 1]);
    speeds[upper - 1] * (1.0 - w) + speeds[upper] * w
}

fn mean_speed_m_s(field: &CurrentField, depth_m: f64) -> f64 {
    (0..field.steps()).map(|k| speed_at(field, k, depth_m)).sum::<f64>() / field.steps() as f64
}

/// Fraction of steps where no planning depth of the baseline design is feasible (MODEL §5 with
/// Table I constants and nu = nu_b, so the fill bounds are 0 and 1).
fn out_of_envelope_fraction(field: &CurrentField) -> f64 {
    let out = (0..field.steps())
        .filter(|&k| {
            !(0..17).any(|j| {
                let depth_m = 50.0 + 6.25 * j as f64;
                let fill =
                    0.4677 + 0.65 * (speed_at(field, k, depth_m) - 1.6) - 0.0026 * (depth_m - 50.0);
                (0.0..=1.0).contains(&fill)
            })
        })
        .count();
    out as f64 / field.steps() as f64
}

#[track_caller]
fn assert_in(name: &str, value: f64, lo: f64, hi: f64) {
    assert!((lo..=hi).contains(&value), "{name} = {value:.4}, expected {lo}..={hi}");
}

/// Checks every value is a plausible speed and returns (min, max).
#[track_caller]
fn assert_speeds_in_range(field: &CurrentField) -> (f64, f64) {
    assert_eq!(field.speed_m_s.len(), field.steps() * field.bin_depths_m.len());
    let min = field.speed_m_s.iter().copied().fold(f64::INFINITY, f64::min);
    let max = field.speed_m_s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(field.speed_m_s.iter().all(|v| v.is_finite()));
    assert_in("min speed", min, 0.2, 2.4);
    assert_in("max speed", max, 0.2, 2.4);
    (min, max)
}

#[test]
fn default_record_matches_the_site_statistics() {
    let field = generate(&SynthSettings::default()).unwrap();
    assert_eq!(field.steps(), 720);
    assert_eq!(field.dt_h, 1.0);
    let expected_bins: Vec<f64> = (0..79).map(|i| 10.0 + 5.0 * i as f64).collect();
    assert_eq!(field.bin_depths_m, expected_bins);

    assert_in("mean at 50 m", mean_speed_m_s(&field, 50.0), 1.3, 1.5);
    assert_in("mean at 150 m", mean_speed_m_s(&field, 150.0), 0.8, 1.0);
    assert_in("mean at 300 m", mean_speed_m_s(&field, 300.0), 0.3, 0.5);
    let (min, max) = assert_speeds_in_range(&field);
    // Not pinned to the floor and cap all the time: the record spans the §10 range.
    assert!(min < 0.4 && max > 1.9, "range {min:.3}..{max:.3} too narrow");
    assert_in("out-of-envelope fraction", out_of_envelope_fraction(&field), 0.02, 0.06);

    // The core sometimes sinks below 50 m, so the band has a subsurface maximum.
    let subsurface = (0..field.steps())
        .filter(|&k| speed_at(&field, k, 80.0) > speed_at(&field, k, 50.0))
        .count() as f64
        / field.steps() as f64;
    assert_in("fraction with v(80 m) > v(50 m)", subsurface, 0.01, 0.3);

    // Smooth in depth (second difference over 5 m bins) and in time (hourly change).
    let n = field.bin_depths_m.len();
    for k in 0..field.steps() {
        let v = field.speeds_at(k);
        for i in 1..n - 1 {
            let curvature = (v[i + 1] - 2.0 * v[i] + v[i - 1]).abs();
            assert!(curvature < 0.03, "step {k} bin {i}: second difference {curvature:.3} m/s");
        }
        if k > 0 {
            let prev = field.speeds_at(k - 1);
            for i in 0..n {
                let change = (v[i] - prev[i]).abs();
                assert!(change < 0.3, "step {k} bin {i}: hourly change {change:.3} m/s");
            }
        }
    }
}

#[test]
fn other_seeds_land_near_the_targets() {
    for seed in [1, 2, 3] {
        let field = generate(&SynthSettings { seed, ..SynthSettings::default() }).unwrap();
        assert_in("mean at 50 m", mean_speed_m_s(&field, 50.0), 1.3, 1.5);
        assert_in("mean at 150 m", mean_speed_m_s(&field, 150.0), 0.8, 1.0);
        assert_in("mean at 300 m", mean_speed_m_s(&field, 300.0), 0.3, 0.5);
        assert_speeds_in_range(&field);
        assert_in("out-of-envelope fraction", out_of_envelope_fraction(&field), 0.01, 0.08);
    }
}

#[test]
fn long_and_coarse_records_stay_in_range() {
    let year = generate(&SynthSettings { days: 365.0, ..SynthSettings::default() }).unwrap();
    assert_eq!(year.steps(), 8760);
    assert_speeds_in_range(&year);
    assert_in("mean at 50 m", mean_speed_m_s(&year, 50.0), 1.3, 1.5);
    assert_in("mean at 300 m", mean_speed_m_s(&year, 300.0), 0.3, 0.5);
    assert_in("out-of-envelope fraction", out_of_envelope_fraction(&year), 0.02, 0.06);

    let weekly = SynthSettings { days: 365.0, step_minutes: 7.0 * 1440.0, ..Default::default() };
    let weekly = generate(&weekly).unwrap();
    assert_eq!(weekly.steps(), 52);
    assert_eq!(weekly.dt_h, 168.0);
    assert_eq!(weekly.time_labels[1], "2017-09-08T00:00:00Z");
    assert_speeds_in_range(&weekly);
}

#[test]
fn same_seed_same_field_other_seed_differs() {
    let settings = SynthSettings::default();
    let first = generate(&settings).unwrap();
    assert_eq!(first, generate(&settings).unwrap());

    let other = generate(&SynthSettings { seed: settings.seed + 1, ..settings.clone() }).unwrap();
    assert_eq!(other.time_labels, first.time_labels);
    let differing = first.speed_m_s.iter().zip(&other.speed_m_s).filter(|(a, b)| a != b).count();
    assert!(differing > first.speed_m_s.len() / 2, "only {differing} values differ");

    // A shorter record is the start of a longer one: draws depend only on the seed and step.
    let short = generate(&SynthSettings { days: 10.0, ..settings }).unwrap();
    assert_eq!(short.steps(), 240);
    assert_eq!(short.speed_m_s[..], first.speed_m_s[..short.speed_m_s.len()]);
}

#[test]
fn quarter_hour_steps_over_two_days() {
    let settings = SynthSettings { days: 2.0, step_minutes: 15.0, ..SynthSettings::default() };
    let field = generate(&settings).unwrap();
    assert_eq!(field.steps(), 192);
    assert_eq!(field.time_labels.len(), 192);
    assert_eq!(field.dt_h, 0.25);
    assert_eq!(field.time_labels[0], "2017-09-01T00:00:00Z");
    assert_eq!(field.time_labels[1], "2017-09-01T00:15:00Z");
    assert_eq!(field.time_labels[191], "2017-09-02T23:45:00Z");
    for k in 1..192 {
        let t0 = DateTime::parse_from_rfc3339(&field.time_labels[k - 1]).unwrap();
        let t1 = DateTime::parse_from_rfc3339(&field.time_labels[k]).unwrap();
        assert_eq!((t1 - t0).num_seconds(), 900, "labels {} -> {}", k - 1, k);
        assert!((field.times_h[k] - 0.25 * k as f64).abs() < 1e-12);
    }
    assert_speeds_in_range(&field);
}

#[test]
fn invalid_settings_name_the_flag() {
    let base = SynthSettings::default();
    let cases = [
        (SynthSettings { days: 0.0, ..base.clone() }, "--days"),
        (SynthSettings { days: f64::NAN, ..base.clone() }, "--days"),
        (SynthSettings { days: f64::INFINITY, ..base.clone() }, "--days"),
        (SynthSettings { step_minutes: -1.0, ..base.clone() }, "--step-minutes"),
        (SynthSettings { step_minutes: f64::NAN, ..base.clone() }, "--step-minutes"),
        // 0.01 min = 0.6 s: not a whole number of seconds.
        (SynthSettings { step_minutes: 0.01, ..base.clone() }, "--step-minutes"),
        // One weekly step in a day: fewer than two steps.
        (SynthSettings { days: 1.0, step_minutes: 10080.0, ..base.clone() }, "--days"),
    ];
    for (settings, flag) in cases {
        let err = settings.validate().unwrap_err();
        assert!(err.to_string().contains(flag), "{settings:?}: {err}");
        assert_eq!(generate(&settings).unwrap_err().to_string(), err.to_string());
    }
    assert!(matches!(
        SynthSettings { step_minutes: 0.01, ..base.clone() }.validate(),
        Err(SynthError::FractionalSecond { .. })
    ));
    assert!(matches!(
        SynthSettings { start_unix_s: i64::MAX, ..base.clone() }.validate(),
        Err(SynthError::StartOutOfRange { .. })
    ));
    assert!(base.validate().is_ok());
}
