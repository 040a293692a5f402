use super::*;

const BAND: Band = Band { min_depth_m: 50.0, max_depth_m: 150.0 };

/// Hourly UTC profiles at 2017-09-01 at bins 40, 100, 160 m with speed 1 + 0.1 k + 0.01 bin.
fn hourly(steps: usize) -> Profiles {
    let t0 = 1_504_224_000.0 / 3600.0;
    let bins = vec![40.0, 100.0, 160.0];
    let mut speed = Vec::new();
    for k in 0..steps {
        for b in 0..3 {
            speed.push(1.0 + 0.1 * k as f64 + 0.01 * b as f64);
        }
    }
    Profiles {
        clock: Clock::Utc,
        times_h: (0..steps).map(|k| t0 + k as f64).collect(),
        labels: None,
        bin_depths_m: bins,
        speed_m_s: speed,
    }
}

fn how() -> Resample {
    Resample { band: Some(BAND), ..Resample::default() }
}

#[test]
fn a_uniform_complete_record_is_taken_as_it_is() {
    let mut p = hourly(5);
    p.labels = Some((0..5).map(|k| format!("label {k}")).collect());
    let expected = p.speed_m_s.clone();
    let (field, report) = regularize(p, &how()).unwrap();
    assert!(report.as_read);
    assert_eq!(field.speed_m_s, expected);
    assert_eq!(field.time_labels[4], "label 4");
    assert_eq!((field.dt_h, report.native_step_minutes), (1.0, 60.0));
    assert!(report.bins.iter().all(|b| b.kept && b.valid_fraction == 1.0));
}

#[test]
fn generated_labels_are_rfc3339_utc() {
    let (field, _) = regularize(hourly(3), &how()).unwrap();
    assert_eq!(field.time_labels[0], "2017-09-01T00:00:00Z");
    assert_eq!(field.time_labels[2], "2017-09-01T02:00:00Z");
    assert_eq!(time_label(Clock::Hours, 2.5), "2.5");
}

#[test]
fn a_missing_hour_is_filled_by_interpolation_and_counted() {
    let mut p = hourly(6);
    p.speed_m_s[3 * 3 + 1] = f64::NAN; // step 3, bin 100 m
    let (field, report) = regularize(p, &how()).unwrap();
    assert!(!report.as_read);
    assert_eq!((report.filled_cells, report.filled_gaps, report.resampled_cells), (1, 1, 0));
    assert!((field.speeds_at(3)[1] - 1.31).abs() < 1e-12);
    // A whole profile missing: one filled cell per bin.
    let mut p = hourly(6);
    p.times_h.remove(2);
    p.speed_m_s.drain(6..9);
    let (field, report) = regularize(p, &how()).unwrap();
    assert_eq!((field.steps(), report.filled_cells, report.filled_gaps), (6, 3, 3));
    assert!((field.speeds_at(2)[0] - 1.2).abs() < 1e-12);
}

#[test]
fn a_gap_longer_than_the_limit_is_refused_in_the_band_and_dropped_outside() {
    let mut p = hourly(20);
    for k in 2..5 {
        p.speed_m_s[k * 3 + 1] = f64::NAN; // three hours missing at 100 m
    }
    let e = regularize(p.clone(), &how()).unwrap_err();
    assert!(matches!(e, RecordError::Gap { missing_steps: 3, max_gap: 2, .. }), "{e:?}");
    let text = e.to_string();
    assert!(
        text.contains("2017-09-01T01:00:00Z") && text.contains("2017-09-01T05:00:00Z"),
        "{text}"
    );
    // With --max-gap 3 it is filled.
    let (_, report) = regularize(p, &Resample { max_gap_steps: 3, ..how() }).unwrap();
    assert_eq!((report.filled_cells, report.filled_gaps), (3, 1));
    // Outside the band (a bin at 10 m above the 40 m one), the bin is dropped.
    let mut p = hourly(20);
    p.bin_depths_m = vec![10.0, 40.0, 160.0];
    p.bin_depths_m[1] = 40.0;
    for k in 2..5 {
        p.speed_m_s[k * 3] = f64::NAN;
    }
    let (field, report) = regularize(p, &how()).unwrap();
    assert_eq!(field.bin_depths_m, vec![40.0, 160.0]);
    assert_eq!(report.dropped_bins.len(), 1);
    assert!(report.dropped_bins[0].reason.contains("longer than --max-gap 2"));
    assert!(!report.bins[0].kept && report.bins[1].kept);
}

#[test]
fn a_sparse_bin_in_the_band_is_refused() {
    let mut p = hourly(20);
    for k in (0..20).step_by(3) {
        p.speed_m_s[k * 3 + 1] = f64::NAN; // 7 of 20 missing, never two in a row
    }
    let e = regularize(p, &how()).unwrap_err();
    assert!(matches!(e, RecordError::Sparse { depth_m: 100.0, .. }), "{e:?}");
    assert!(e.to_string().contains("35%"), "{e}");
}

#[test]
fn data_ending_above_the_band_are_refused_naming_the_depth() {
    let mut p = hourly(4);
    for k in 0..4 {
        p.speed_m_s[k * 3 + 2] = f64::NAN; // nothing at 160 m: the seabed
    }
    let e = regularize(p, &how()).unwrap_err();
    assert!(matches!(e, RecordError::BandNotCovered { deep_end: true, depth_m: 100.0, .. }));
    assert!(e.to_string().contains("end at 100 m, above the bottom of the band 50–150 m"), "{e}");
}

#[test]
fn jittered_times_are_resampled_on_the_median_step() {
    let mut p = hourly(8);
    let t0 = p.times_h[0];
    let jitter_min = [0.0, -0.1, 0.05, 0.0, -0.05, 0.02, 0.0, 0.0];
    for (k, j) in jitter_min.iter().enumerate() {
        p.times_h[k] = t0 + k as f64 + j / 60.0;
    }
    let (field, report) = regularize(p, &how()).unwrap();
    assert_eq!(field.steps(), 8);
    assert!((report.native_step_minutes - 60.0).abs() < 0.11);
    assert_eq!(report.filled_cells, 0);
    assert!(report.resampled_cells > 0);
    assert!((field.dt_h - report.native_step_minutes / 60.0).abs() < 1e-12);
}

#[test]
fn step_minutes_sets_the_planning_step() {
    let (field, report) =
        regularize(hourly(3), &Resample { step_minutes: Some(30.0), ..how() }).unwrap();
    assert_eq!((field.steps(), field.dt_h), (5, 0.5));
    assert_eq!(report.resampled_cells, 2 * 3);
    assert!((field.speeds_at(1)[0] - 1.05).abs() < 1e-12);
    for bad in [0.0, -5.0, f64::NAN, 1e-3, 2000.0] {
        let e = regularize(hourly(3), &Resample { step_minutes: Some(bad), ..how() });
        assert!(matches!(e, Err(RecordError::Step(_))), "{bad}");
    }
    let e = regularize(hourly(3), &Resample { step_minutes: Some(1.0 / 60.0), ..how() });
    assert!(e.is_ok());
}

#[test]
fn empty_profiles_at_the_ends_are_trimmed_and_edges_filled() {
    let mut p = hourly(8);
    p.speed_m_s[..3].fill(f64::NAN);
    p.speed_m_s[7 * 3..].fill(f64::NAN);
    p.speed_m_s[3 + 2] = f64::NAN; // the first kept profile lacks 160 m
    let (field, report) = regularize(p, &how()).unwrap();
    assert_eq!((report.trimmed_profiles, field.steps()), (2, 6));
    assert_eq!(field.time_labels[0], "2017-09-01T01:00:00Z");
    assert_eq!(report.filled_cells, 1);
    assert_eq!(field.speeds_at(0)[2], field.speeds_at(1)[2]);
}

#[test]
fn a_record_without_values_and_too_many_cells_are_refused() {
    let mut p = hourly(3);
    p.speed_m_s.fill(f64::NAN);
    assert_eq!(regularize(p, &how()).unwrap_err(), RecordError::NoData);
    let mut p = hourly(5);
    p.times_h[4] = p.times_h[0] + 24.0 * 365.0 * 20.0;
    let e = regularize(p, &Resample { step_minutes: Some(0.02), ..how() }).unwrap_err();
    assert!(matches!(e, RecordError::TooManyCells { .. }), "{e:?}");
}

#[test]
fn bin_statistics_describe_the_values_as_read() {
    let mut p = hourly(20);
    p.speed_m_s[3] = f64::NAN;
    let (_, report) = regularize(p, &how()).unwrap();
    let b = &report.bins[0];
    assert_eq!(b.valid_fraction, 0.95);
    assert!((b.max_m_s - 2.9).abs() < 1e-12);
    assert!((b.p95_m_s - 2.9).abs() < 1e-12);
    assert!((b.mean_m_s - (1.0 + (1.2 + 2.9) * 18.0 / 2.0) / 19.0).abs() < 1e-12);
}

#[test]
fn times_at_the_edge_of_f64_and_records_shorter_than_a_step_are_refused() {
    // Found by the fuzz harness: an infinite span made an empty grid.
    let mut p = hourly(3);
    p.times_h[1] = f64::MAX;
    p.times_h[2] = f64::INFINITY;
    p.speed_m_s[4] = f64::NAN;
    assert!(matches!(regularize(p, &how()), Err(RecordError::Field(_))));
    let e = regularize(hourly(2), &Resample { step_minutes: Some(120.0), ..how() });
    assert_eq!(e.unwrap_err(), RecordError::Field(FieldError::TooFewSteps(1)));
}

/// Issue 31, item 2: a record whose own step is past the 1-day limit of a planning step
/// (Unix seconds read as hours) was planned on its 3600-hour steps. It is refused, naming the
/// step, and for plain numbers the likely cause and --time-units; a daily record is not.
#[test]
fn a_native_step_past_a_day_is_refused_naming_the_step() {
    let mut p = hourly(4);
    p.clock = Clock::Hours;
    for (k, t) in p.times_h.iter_mut().enumerate() {
        *t = 900.0 * k as f64;
    }
    let e = regularize(p.clone(), &how()).unwrap_err();
    assert_eq!(e, RecordError::NativeStep { native_minutes: 54_000.0, plain_hours: true });
    let text = e.to_string();
    assert!(text.starts_with("the record's median step is 54000 min (900 h)"), "{text}");
    assert!(text.contains("--time-units \"seconds since 1970-01-01\""), "{text}");
    // Whatever the planning step asked for.
    let e = regularize(p.clone(), &Resample { step_minutes: Some(60.0), ..how() }).unwrap_err();
    assert!(matches!(e, RecordError::NativeStep { .. }), "{e:?}");
    // Dates: the step is named, without the hint for plain numbers.
    p.clock = Clock::Utc;
    let text = regularize(p, &how()).unwrap_err().to_string();
    assert!(text.ends_with("limit of 1440 min (1 day)"), "{text}");
    let mut p = hourly(4);
    for (k, t) in p.times_h.iter_mut().enumerate() {
        *t = 24.0 * k as f64;
    }
    assert_eq!(regularize(p, &how()).unwrap().0.dt_h, 24.0);
}

/// Issue 30: a 5-minute record read as it is had the step of its hours since 1970,
/// 0.08333333331393078 h. A record that keeps to its step is taken on k dt exactly, as a
/// resampled one, so that a copy with stamps to the microsecond plans alike.
#[test]
fn a_record_taken_as_read_has_its_step_without_the_rounding_of_hours_since_1970() {
    let mut p = hourly(6);
    let t0 = 443_750.0;
    for (k, t) in p.times_h.iter_mut().enumerate() {
        *t = t0 + k as f64 * (5.0 / 60.0);
    }
    assert_ne!(p.times_h[1] - p.times_h[0], 5.0 / 60.0, "the case needs rounding");
    let (field, report) = regularize(p, &how()).unwrap();
    assert!(report.as_read);
    assert_eq!(field.dt_h, 5.0 / 60.0);
    assert_eq!(field.times_h[5], 5.0 * (5.0 / 60.0));
}

/// Issue 31, item 11: a gap of a plain-hours record read "no data from 0 to 2 (1 steps of 60
/// min missing)", times that read as step indices and a plural for one. Times now carry their
/// unit, and one step, one bin are singular.
#[test]
fn gaps_are_named_by_times_with_their_unit_and_counted_in_the_singular() {
    let mut p = hourly(8);
    p.clock = Clock::Hours;
    for (k, t) in p.times_h.iter_mut().enumerate() {
        *t = k as f64;
    }
    // Hour 1 missing at 100 and 160 m: a gap of one step in two bins the band needs.
    p.speed_m_s[4] = f64::NAN;
    p.speed_m_s[5] = f64::NAN;
    let how = Resample { max_gap_steps: 0, ..how() };
    let text = regularize(p.clone(), &how).unwrap_err().to_string();
    assert_eq!(
        text,
        "depth 100 m: no data from 0 h to 2 h (1 step of 60 min missing), longer than --max-gap \
         0 steps; 1 more bin the band needs is unusable: 160 m (no data from 0 h to 2 h (1 step \
         missing), longer than --max-gap 0)"
    );
    p.speed_m_s[7] = f64::NAN;
    p.speed_m_s[8] = f64::NAN;
    let text = regularize(p, &how).unwrap_err().to_string();
    assert!(text.contains("no data from 0 h to 3 h (2 steps of 60 min missing)"), "{text}");
}

/// Issue 31, item 11: "1 filled in 1 gaps": what resampling did counts one in the singular.
#[test]
fn the_resampling_note_counts_one_in_the_singular() {
    let mut p = hourly(6);
    p.speed_m_s[7] = f64::NAN;
    let (_, report) = regularize(p, &how()).unwrap();
    assert_eq!(report.note().as_deref(), Some("1 cell filled in 1 gap"));
}
