use super::*;
use crate::scenario::Scenario;

/// A field on `levels` with `steps` hourly speeds `speed(k, z)`.
fn field(levels: &[f64], steps: usize, speed: impl Fn(usize, f64) -> f64) -> CurrentField {
    let times: Vec<f64> = (0..steps).map(|k| k as f64).collect();
    let labels = times.iter().map(|t| t.to_string()).collect();
    let speeds =
        (0..steps).flat_map(|k| levels.iter().map(move |&z| (k, z))).map(|(k, z)| speed(k, z));
    CurrentField::new(labels, times, levels.to_vec(), speeds.collect()).unwrap()
}

/// A 26 m mooring: levels 1 to 26 m, 1 m/s with an M2 tide.
fn mooring() -> CurrentField {
    let levels: Vec<f64> = (1..=26).map(f64::from).collect();
    field(&levels, 720, |k, z| {
        (1.0 + 0.4 * (2.0 * std::f64::consts::PI * k as f64 / 12.42).sin()).abs()
            * (z / 26.0).powf(1.0 / 7.0)
    })
}

fn sized(
    f: &CurrentField,
    seabed: Option<f64>,
    band: Option<(f64, f64)>,
) -> Result<Sizing, SizingError> {
    let data = SiteData {
        field: f,
        seabed: seabed.map(|h| (h, SeabedSource::Flag)),
        band,
        reference_rated_speed_m_s: 1.9,
    };
    size(&data, &Constants::default())
}

fn value(s: &Sizing, name: &str) -> f64 {
    s.values.iter().find(|v| v.name == name).map(|v| v.value).unwrap()
}

#[test]
fn a_shallow_mooring_gets_a_rotor_that_fits_with_its_clearance() {
    let s = sized(&mooring(), None, None).unwrap();
    let c = &s.constants;
    assert_eq!(s.seabed_source, SeabedSource::DeepestLevel);
    assert_eq!(c.seabed_depth_m, 26.0);
    // Levels 12 and 13 m: a 20 m rotor with 2 m of clearance flies from 12 to 14 m.
    assert_eq!(value(&s, "rotor_bound_m"), 20.0);
    assert_eq!(c.base_rotor_diameter_m, 20.0);
    assert_eq!((c.min_depth_m, c.max_depth_m), (12.0, 14.0));
    assert_eq!(s.rotor_bounds_m, (2.0, 20.0));
    assert_eq!(c.nominal_depth_m, 13.0);
    assert_eq!(c.base_cable_length_m, 14.0);
    assert_eq!(s.cable_bounds_m.0, 13.0);
}

#[test]
fn the_written_scenario_reads_back_as_the_sized_constants() {
    let s = sized(&mooring(), None, None).unwrap();
    let text = scenario_toml(&s, "mooring\n.csv").unwrap();
    assert!(text.starts_with("# Sized by octcd site to mooring\\n.csv"), "{text}");
    let scenario = Scenario::from_toml("sized.toml", &text).unwrap();
    assert_eq!(scenario.constants, s.constants);
    let bounds = scenario.design_box();
    assert_eq!(bounds.lower[DesignVar::RotorDiameter], s.rotor_bounds_m.0);
    assert_eq!(bounds.upper[DesignVar::CableLength], s.cable_bounds_m.1);
}

#[test]
fn every_design_weighs_what_the_seed_model_says() {
    let s = sized(&mooring(), None, None).unwrap();
    let seed = Constants::default();
    for factor in [0.3, 1.0, 1.7] {
        let design = Design::from_fn(|var| factor * var.base(&s.constants));
        let (a, b) = (s.constants.mass(&design).total_kg, seed.mass(&design).total_kg);
        assert!((a - b).abs() < 1e-6 * b, "{a} vs {b}");
    }
}

#[test]
fn a_given_band_bounds_the_rotor_by_its_fit() {
    let s = sized(&mooring(), Some(30.0), Some((5.0, 20.0))).unwrap();
    // 5 m above and 10 m below: the reach is 5 m, a rotor of 2 (5 − 1) = 8 m.
    assert_eq!(value(&s, "rotor_bound_m"), 8.0);
    assert_eq!((s.constants.min_depth_m, s.constants.max_depth_m), (5.0, 20.0));
    let e = sized(&mooring(), None, Some((20.0, 30.0))).unwrap_err();
    assert!(matches!(e, SizingError::BandOutsideData { .. }), "{e}");
}

#[test]
fn water_too_shallow_or_too_slow_or_a_seabed_above_the_data_are_refused() {
    let shallow = field(&[0.5, 1.0, 1.5, 2.0], 48, |_, _| 1.0);
    let e = sized(&shallow, None, None).unwrap_err().to_string();
    assert!(e.starts_with("no rotor of at least 1 m fits these data"), "{e}");
    assert!(e.contains("levels 0.5–2 m over a seabed at 2 m"), "{e}");
    let slow = field(&[1.0, 10.0, 20.0, 30.0], 48, |_, _| 0.01);
    let e = sized(&slow, None, None).unwrap_err();
    assert!(matches!(e, SizingError::TooSlow { .. }), "{e}");
    let e = sized(&mooring(), Some(20.0), None).unwrap_err();
    assert!(matches!(e, SizingError::SeabedAboveData { .. }), "{e}");
}

#[test]
fn the_rated_speed_is_the_nearest_rank_p95_at_a_depth() {
    let f = field(&[0.0, 10.0], 100, |k, z| if z == 0.0 { k as f64 / 100.0 } else { 0.0 });
    // At 5 m, half the surface's: 0.005 k; the 95th of 100 values is k = 94.
    assert!((rated_speed_m_s(&f, 5.0).unwrap() - 0.47).abs() < 1e-12);
    assert_eq!(rated_speed_m_s(&f, 0.0), Some(0.94));
    assert_eq!(rated_speed_m_s(&f, 10.0), Some(0.0));
    assert_eq!(rated_speed_m_s(&f, 11.0), None);
}

/// A single-depth record (a current meter at 12 m in 40 m of water) was refused: it is sized
/// held at its level, the rotor bound the largest rotor whose fit holds that depth, the cable
/// reaching it, and the scenario holds the turbine there with the seabed and no band.
#[test]
fn a_single_depth_record_is_sized_held_at_its_level() {
    let meter = field(&[12.0], 240, |k, _| 1.2 + 0.3 * (k as f64 / 6.0).sin());
    let s = sized(&meter, Some(40.0), None).unwrap();
    let c = &s.constants;
    assert_eq!(s.hold_depth_m, Some(12.0));
    // d/2 + max(1 m, 0.1 d) <= 12 m above it (28 m below): d = 12 / 0.6 = 20 m.
    assert_eq!(value(&s, "rotor_bound_m"), 20.0);
    assert_eq!(s.rotor_bounds_m, (2.0, 20.0));
    assert_eq!((c.min_depth_m, c.max_depth_m, c.seabed_depth_m), (0.0, 40.0, 40.0));
    assert_eq!((c.nominal_depth_m, c.base_cable_length_m), (12.0, 28.0));
    assert_eq!(s.cable_bounds_m.0, 28.0);
    let mut speeds = meter.speed_m_s.clone();
    speeds.sort_by(f64::total_cmp);
    assert_eq!(c.nominal_speed_m_s, speeds[119], "the median by nearest rank");
    let text = scenario_toml(&s, "meter.csv").unwrap();
    let read = Scenario::from_toml("meter.toml", &text).unwrap();
    assert_eq!(read.constants, *c);
    assert_eq!(read.planner.kind, crate::scenario::PlannerName::Hold);
    assert_eq!(read.planner.hold_depth_m, Some(12.0));
    assert!(!text.contains("band"), "{text}");
    // No water below the level (the seabed at it), or a band given: refused.
    assert!(matches!(sized(&meter, None, None), Err(SizingError::NoRotorFits { .. })));
    assert!(matches!(
        sized(&meter, Some(40.0), Some((5.0, 20.0))),
        Err(SizingError::BandOnOneLevel { level_m: 12.0 })
    ));
}
