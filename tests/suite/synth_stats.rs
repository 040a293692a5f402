//! The synthetic Florida Current (`octcd::synth`): its statistics against docs/model.md §10, the
//! published outcomes the default record is calibrated to (issue 10), the periods of its
//! components, determinism, time labels and settings validation.

use chrono::DateTime;
use octcd::cells::{Cells, SpeedGrid};
use octcd::codesign::methods::{OptimizeSettings, run_ga};
use octcd::codesign::{DesignSpace, ExactObjective, ExactPoint, VarSet};
use octcd::field::CurrentField;
use octcd::model::{Constants, Design, DesignVar};
use octcd::plan::{PlannerKind, evaluate};
use octcd::synth::{
    SiteParameters, SiteProfile, SynthError, SynthSettings, generate, generate_with,
};

/// Speed at `depth_m` and `step`, linearly interpolated between bins (docs/model.md §4).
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

/// Fraction of steps where no planning depth of the baseline design is feasible (docs/model.md §5 with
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
    // Not pinned to the floor and cap all the time: the record spans most of the §10 range.
    // The top stays under 2 m/s on purpose: the seed paper's turbine meets at most about
    // 1.83 m/s, which is what lets Case III's generator shrink (see `synth`'s documentation).
    assert!(min < 0.4 && max > 1.8, "range {min:.3}..{max:.3} too narrow");
    assert!(max < 2.0, "peak {max:.3} m/s: Case III's generator would grow past base");
    assert_in("out-of-envelope fraction", out_of_envelope_fraction(&field), 0.02, 0.06);

    // The core meanders through the band, so a subsurface maximum is common: the speed at
    // 80 m beats that at 50 m in about a third of the hours, and the fastest of the 17
    // planning depths lies below 50 m in about half of them.
    let steps = field.steps() as f64;
    let subsurface =
        (0..field.steps()).filter(|&k| speed_at(&field, k, 80.0) > speed_at(&field, k, 50.0));
    assert_in("fraction with v(80 m) > v(50 m)", subsurface.count() as f64 / steps, 0.2, 0.5);
    let deeper_best = (0..field.steps()).filter(|&k| {
        let v: Vec<f64> = (0..17).map(|j| speed_at(&field, k, 50.0 + 6.25 * j as f64)).collect();
        v[1..].iter().any(|&x| x > v[0])
    });
    assert_in(
        "fraction with the band's maximum below 50 m",
        deeper_best.count() as f64 / steps,
        0.4,
        0.7,
    );

    // Smooth in depth (second difference over 5 m bins) and in time (hourly change).
    let n = field.bin_depths_m.len();
    let mut band_changes = Vec::new();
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
                if (50.0..=150.0).contains(&field.bin_depths_m[i]) {
                    band_changes.push(change);
                }
            }
        }
    }
    // In the turbine's band the meanders, tides and internal waves move the speed by under
    // 0.25 m/s in any hour (0.19 m/s in this record) and by under 0.15 m/s in 99% of hours.
    band_changes.sort_by(f64::total_cmp);
    let p99 = band_changes[band_changes.len() * 99 / 100];
    let largest = band_changes[band_changes.len() - 1];
    assert!(largest < 0.25, "largest hourly change in 50-150 m: {largest:.3} m/s");
    assert!(p99 < 0.15, "99th percentile of hourly changes in 50-150 m: {p99:.3} m/s");
}

/// Mean net power of holding 50 m (depth index 0) all along, kW: `plan::hold_depth`, checked
/// here against the definition written out again (where the envelope rule forbids 50 m the
/// turbine generates nothing; its pumping P_HD still follows the speed changes at 50 m).
fn hold_50_m_kw(cells: &Cells<'_>) -> f64 {
    let total: f64 = (0..cells.steps)
        .map(|k| {
            let cell = cells.at(k, 0);
            let generated = if cells.allowed[cell] { cells.p_oct_kw[cell] } else { 0.0 };
            let pumping = if k > 0 { cells.hold_pump_kw(k, 0, 0) } else { 0.0 };
            generated - pumping
        })
        .sum();
    let held = total / cells.steps as f64;
    let library = octcd::plan::hold_depth(cells, 0).mean_net_power_kw;
    assert!((held - library).abs() <= 1e-9 * held.abs(), "{held} vs plan::hold_depth {library}");
    held
}

/// MPC T = 2 over holding 50 m on `field` with the baseline design and 17 depths: (P_MPC,
/// P_hold) in kW.
fn planning_gain(field: &CurrentField) -> (f64, f64) {
    let c = Constants::default();
    let grid = SpeedGrid::new(field, &c, 17).unwrap();
    let cells = Cells::new(&grid, &c, &c.base_design());
    let path = PlannerKind::Mpc { horizon_steps: 2 }.planner().plan(&cells).unwrap();
    (evaluate(&cells, &path).mean_net_power_kw, hold_50_m_kw(&cells))
}

/// The best exact point along one variable of `space`'s box from `start`: a scan of `points`
/// evenly spaced values, then a scan of 21 values over the two intervals around the best.
fn scan(
    objective: &ExactObjective<'_>,
    start: ExactPoint,
    var: usize,
    points: usize,
) -> ExactPoint {
    let v = DesignVar::ALL[var];
    let (lo, hi) = (objective.space.lower[v], objective.space.upper[v]);
    let at = |x: f64| {
        let mut values = start.design.to_array();
        values[var] = x.clamp(lo, hi);
        objective.point(&Design::from_array(values)).unwrap()
    };
    let better = |a: ExactPoint, b: ExactPoint| {
        if b.power_to_weight_kw_per_kg > a.power_to_weight_kw_per_kg { b } else { a }
    };
    let step = (hi - lo) / (points - 1) as f64;
    let coarse = (0..points).map(|i| at(lo + step * i as f64)).fold(start, better);
    let centre = coarse.design.to_array()[var];
    (0..21).map(|i| at(centre + step * (i as f64 - 10.0) / 10.0)).fold(coarse, better)
}

/// The default record against the published outcomes at the site (docs/model.md §9–§10), with the
/// baseline design, MPC T = 2 and 17 depths: what the default site is calibrated to.
#[test]
fn default_record_reproduces_the_published_outcomes() {
    let field = CurrentField::embedded_default();
    let c = Constants::default();
    let grid = SpeedGrid::new(&field, &c, 17).unwrap();
    let mpc = PlannerKind::Mpc { horizon_steps: 2 };

    // Depth planning pays: TCST measured +17% for MPC over holding 50 m at this site.
    let (planned, held) = planning_gain(&field);
    assert_in("MPC gain over holding 50 m", (planned - held) / held, 0.12, 0.22);

    let base = c.base_design();
    // Case II's interval for d is 2..22 m (the box's 0.1 x base is the same 2 m).
    let rotor_space = DesignSpace {
        lower: base.with(DesignVar::RotorDiameter, 2.0),
        ..DesignSpace::new(&c, "d".parse().unwrap())
    };
    let all_space = DesignSpace::new(&c, VarSet::paper());
    let exact = |space| ExactObjective::new(&grid, &c, space, mpc);
    let (rotor, all) = (exact(&rotor_space), exact(&all_space));

    // Case I: the baseline design (paper: 212.34 kW).
    let case_1 = rotor.point(&base).unwrap();
    assert_eq!(case_1.power_kw, planned);
    assert_in("Case I mean net power (kW)", case_1.power_kw, 195.0, 230.0);

    // Case II: the best rotor diameter, Pg and nu at base (paper: +16.4% in P/m_t, at the
    // upper bound 22 m).
    let case_2 = scan(&rotor, case_1, 0, 81);
    let ratio_2 = case_2.power_to_weight_kw_per_kg / case_1.power_to_weight_kw_per_kg - 1.0;
    assert_in("Case II over Case I in P/m_t", ratio_2, 0.14, 0.18);

    // Case III: all three over the box 0.1-1.1 x base, by a modest GA and then scans along
    // each variable from its best (the paper: 22 m, 495 kW, 60% of the base tank). The
    // generator falls below base and the tank shrinks until its upper fill bound costs power.
    let settings = OptimizeSettings { ga_population: 16, ga_generations: 12, ..Default::default() };
    let mut case_3 = run_ga(&all, &settings).unwrap().best;
    for _round in 0..2 {
        for var in [1, 2, 0] {
            case_3 = scan(&all, case_3, var, 41);
        }
    }
    assert!(case_3.power_to_weight_kw_per_kg >= case_2.power_to_weight_kw_per_kg);
    let (pg, nu) = (case_3.design.generator_rating_kw(), case_3.design.tank_volume_m3());
    assert!(pg < base.generator_rating_kw(), "Case III generator {pg:.1} kW is not below base");
    assert_in("Case III generator rating (kW)", pg, 70.0, 630.0);
    assert_in("Case III tank over base", nu / base.tank_volume_m3(), 0.5, 0.7);
    println!(
        "MPC {planned:.2} kW, hold 50 m {held:.2} kW, gain {:.1}%; Case II d = {:.3} m, \
         {:+.2}% P/m_t; Case III ({:.3} m, {pg:.1} kW, {nu:.3} m3 = {:.0}% of base), \
         P {:.2} kW, P/m_t {:.4e} kW/kg",
        100.0 * (planned - held) / held,
        case_2.design.rotor_diameter_m(),
        100.0 * ratio_2,
        case_3.design.rotor_diameter_m(),
        100.0 * nu / base.tank_volume_m3(),
        case_3.power_kw,
        case_3.power_to_weight_kw_per_kg
    );
}

/// The contrast that motivated issue 10: on the original surface jet, depth planning gains
/// about 2%, far from the 12-22% the default site is calibrated to.
#[test]
fn the_surface_jet_profile_leaves_depth_planning_little_to_gain() {
    let settings = SynthSettings { profile: SiteProfile::SurfaceJet, ..Default::default() };
    let (planned, held) = planning_gain(&generate(&settings).unwrap());
    assert_in("MPC gain over holding 50 m, surface jet", (planned - held) / held, 0.0, 0.05);
}

/// The surface jet is the generator that made the embedded record before issue 10: a few of
/// that record's lines (the file had md5 2b3d08fd05415a0bbf48858bde36d586) come out again.
#[test]
fn the_surface_jet_profile_regenerates_the_former_default_record() {
    let settings = SynthSettings { profile: SiteProfile::SurfaceJet, ..Default::default() };
    let mut csv = Vec::new();
    generate(&settings).unwrap().write_synthetic_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 56_881);
    for (line, text) in [
        (2, "2017-09-01T00:00:00Z,10,1.5742"),
        (12, "2017-09-01T00:00:00Z,60,1.4025"),
        (28_450, "2017-09-16T00:00:00Z,50,1.0623"),
        (30_000, "2017-09-16T19:00:00Z,295,0.2341"),
        (56_880, "2017-09-30T23:00:00Z,395,0.2728"),
    ] {
        assert_eq!(lines[line - 1], text, "line {line}");
    }
}

/// Amplitude of the least-squares sinusoid of period `period_h` in an hourly `series`.
fn amplitude_at(series: &[f64], period_h: f64) -> f64 {
    let omega = std::f64::consts::TAU / period_h;
    let (sin, cos) = series.iter().enumerate().fold((0.0, 0.0), |(s, c), (k, x)| {
        let (sk, ck) = (omega * k as f64).sin_cos();
        (s + x * sk, c + x * ck)
    });
    2.0 * sin.hypot(cos) / series.len() as f64
}

/// What one component adds to the speed at `depth_m`: the default site minus the same site
/// (same seed) with the component switched off by `off`.
fn component(days: f64, depth_m: f64, off: impl Fn(&mut SiteParameters)) -> Vec<f64> {
    let settings = SynthSettings { days, ..Default::default() };
    let full = generate(&settings).unwrap();
    let mut site = SiteProfile::SubsurfaceCore.parameters();
    off(&mut site);
    let without = generate_with(&settings, &site).unwrap();
    (0..full.steps())
        .map(|k| speed_at(&full, k, depth_m) - speed_at(&without, k, depth_m))
        .collect()
}

#[test]
fn tides_internal_tide_and_inertial_oscillation_have_their_periods() {
    const M2: f64 = 12.42;
    const K1: f64 = 23.93;
    const O1: f64 = 25.82;
    let inertial_h = 12.0 / 26.09_f64.to_radians().sin();
    assert!((inertial_h - 27.3).abs() < 0.05);

    // The barotropic tides add their amplitudes (0.10, 0.06, 0.05 m/s) at every depth.
    let tides = component(60.0, 200.0, |p| p.tides.iter_mut().for_each(|t| t.1 = 0.0));
    for (period_h, amp) in [(M2, 0.10), (K1, 0.06), (O1, 0.05)] {
        let fitted = amplitude_at(&tides, period_h);
        assert!((fitted - amp).abs() < 0.01, "tide of {period_h} h: {fitted:.4} m/s, not {amp}");
    }

    // The near-inertial current turns at the local inertial period, 27.3 h: its mean period
    // between upward zero crossings (its amplitude drifts over days, so the period is not a
    // sharp line) lies within an hour of it, clear of K1's 23.9 h and O1's 25.8 h.
    let inertial = component(90.0, 60.0, |p| p.inertial_m_s = 0.0);
    let rms = (inertial.iter().map(|x| x * x).sum::<f64>() / inertial.len() as f64).sqrt();
    assert!(rms > 0.01, "inertial rms {rms:.4} m/s at 60 m");
    let crossings: Vec<usize> =
        (1..inertial.len()).filter(|&k| inertial[k - 1] < 0.0 && inertial[k] >= 0.0).collect();
    let cycles = (crossings.len() - 1) as f64;
    let mean_period_h = (crossings[crossings.len() - 1] - crossings[0]) as f64 / cycles;
    assert!(
        (mean_period_h - inertial_h).abs() < 1.0,
        "inertial component's mean period {mean_period_h:.2} h"
    );

    // The internal tide heaves the sheared profile at M2's period.
    let heave = component(60.0, 90.0, |p| p.internal_tide_heave_m = 0.0);
    let at_m2 = amplitude_at(&heave, M2);
    assert!(at_m2 > 0.02, "internal tide amplitude {at_m2:.4} m/s at 90 m");
    for period_h in [K1, O1, inertial_h] {
        let other = amplitude_at(&heave, period_h);
        assert!(at_m2 > 3.0 * other, "internal tide {at_m2:.4} vs {period_h} h {other:.4}");
    }
}

#[test]
fn site_parameters_out_of_range_are_named() {
    let site = SiteProfile::SubsurfaceCore.parameters();
    assert!(site.validate().is_ok());
    assert!(SiteProfile::SurfaceJet.parameters().validate().is_ok());
    type Spoil = fn(&mut SiteParameters);
    let cases: [(Spoil, &str); 5] = [
        (|p| p.half_width_above_m = 0.0, "half_width_above_m"),
        (|p| p.lateral_swing = -0.1, "lateral_swing"),
        (|p| p.deep_fraction = 1.5, "deep_fraction"),
        (|p| p.latitude_deg = 0.0, "latitude_deg"),
        (|p| p.cap_m_s = p.floor_m_s, "cap_m_s"),
    ];
    for (spoil, name) in cases {
        let mut bad = site;
        spoil(&mut bad);
        let err = generate_with(&SynthSettings::default(), &bad).unwrap_err();
        assert!(matches!(err, SynthError::SiteParameter { name: n, .. } if n == name), "{err}");
        assert!(err.to_string().contains(name));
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
