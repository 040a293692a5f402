//! The resource, depth-path, hourly and breakdown figures on records like the study's: the SVG
//! names the embedded font, identical paths share a panel, a one-step difference is marked on a
//! long record, a long path is drawn as an envelope, titles follow the time step, the breakdown
//! names its case and its rating.

use std::path::Path;

use octcd::field::CurrentField;
use octcd::figures::{self, FigureError, HourlyCase, PowerTrace, Series};

fn read_svg(dir: &Path, stem: &str) -> String {
    std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written")
}

/// Whether `svg` has a text element whose whole content is `text`.
fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{}\n</text>", text.replace('\'', "&apos;")))
}

/// `steps` steps of `step_h` hours, bins 5 m apart from 5 m to 200 m, a tide that slows
/// with depth.
fn field(steps: usize, step_h: f64) -> CurrentField {
    let bin_depths_m: Vec<f64> = (1..=40).map(|b| 5.0 * b as f64).collect();
    let times_h: Vec<f64> = (0..steps).map(|k| k as f64 * step_h).collect();
    let mut speed_m_s = Vec::with_capacity(steps * bin_depths_m.len());
    for &t in &times_h {
        for &z in &bin_depths_m {
            let tide = (std::f64::consts::TAU * t / 12.42).sin().abs();
            speed_m_s.push((1.8 * (-z / 120.0).exp()) * (0.3 + 0.7 * tide));
        }
    }
    CurrentField {
        time_labels: times_h.iter().map(|t| t.to_string()).collect(),
        times_h,
        dt_h: step_h,
        bin_depths_m,
        speed_m_s,
    }
}

/// A path following the tide between 50 and 150 m in 10 m levels.
fn tidal_path(field: &CurrentField) -> Vec<f64> {
    field
        .times_h
        .iter()
        .map(|t| 50.0 + 10.0 * (5.0 + 5.0 * (std::f64::consts::TAU * t / 12.42).cos()).round())
        .collect()
}

#[test]
fn svg_text_names_dejavu_sans_with_a_fallback() {
    let dir = tempfile::tempdir().unwrap();
    figures::resource(dir.path(), &field(48, 1.0), (50.0, 150.0)).unwrap();
    let svg = read_svg(dir.path(), "resource");
    assert!(svg.contains("font-family=\"DejaVu Sans, sans-serif\""), "the font is named");
    assert!(!svg.contains("font-family=\"sans-serif\""), "no text falls back to the generic");
}

#[test]
fn resource_draws_the_percentiles_per_depth_and_the_band() {
    let dir = tempfile::tempdir().unwrap();
    figures::resource(dir.path(), &field(8640, 0.25), (50.0, 150.0)).unwrap();
    let svg = read_svg(dir.path(), "resource");
    for text in [
        "Current speed by depth over the record",
        "current speed (m/s)",
        "depth (m)",
        "5–95% of the time",
        "25–75%",
        "median",
        "mean profile",
        "operating band 50–150 m",
        "Each depth bin's speeds over the 8640 steps of the record (90 days, a step per 15 min).",
    ] {
        assert!(has_text(&svg, text), "resource.svg lacks {text:?}");
    }
    assert!(dir.path().join("resource.png").exists());
    // No band: no band in the legend; a bin without data still draws the others.
    let mut holes = field(30, 1.0);
    for k in 0..30 {
        holes.speed_m_s[k * 40 + 7] = f64::NAN;
    }
    figures::resource(dir.path(), &holes, (f64::NAN, 150.0)).unwrap();
    let svg = read_svg(dir.path(), "resource");
    assert!(!svg.contains("operating band"));
    assert!(has_text(
        &svg,
        "Each depth bin's speeds over the 30 steps of the record (30 h, a step per hour)."
    ));
}

#[test]
fn resource_rejects_a_field_it_cannot_draw() {
    let dir = tempfile::tempdir().unwrap();
    let mut empty = field(4, 1.0);
    empty.speed_m_s.iter_mut().for_each(|v| *v = f64::NAN);
    let r = figures::resource(dir.path(), &empty, (50.0, 150.0));
    assert!(matches!(r, Err(FigureError::Empty { .. })), "{r:?}");
    let mut short = field(4, 1.0);
    short.speed_m_s.pop();
    let r = figures::resource(dir.path(), &short, (50.0, 150.0));
    assert!(matches!(r, Err(FigureError::LengthMismatch { .. })), "{r:?}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// The `(x, width)` of every `<rect>` filled with `fill` (as plotters writes it).
fn rects(svg: &str, fill: &str) -> Vec<(f64, f64)> {
    svg.split("<rect")
        .skip(1)
        .filter(|r| r.split("/>").next().unwrap().contains(&format!("fill=\"{fill}\"")))
        .map(|r| {
            let attr = |name: &str| -> f64 {
                let at = r.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                r[at..].split('"').next().unwrap().parse().unwrap()
            };
            (attr("x"), attr("width"))
        })
        .collect()
}

#[test]
fn a_one_step_difference_is_marked_on_a_90_day_record() {
    let dir = tempfile::tempdir().unwrap();
    let field = field(8640, 0.25);
    let base = tidal_path(&field);
    let mut other = base.clone();
    other[4000] += 10.0; // one level, one step
    let paths = [
        Series::new("Case I", field.times_h.clone(), base.clone()),
        Series::new("Case II", field.times_h.clone(), base),
        Series::new("Case III", field.times_h.clone(), other),
    ];
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &paths).unwrap();
    let svg = read_svg(dir.path(), "depth_path");
    assert!(has_text(&svg, "Cases I and II") && has_text(&svg, "Case III"));
    assert!(svg.contains("; 1 of 8640 steps at another depth than Cases I and II\n</text>"));
    assert_eq!(svg.matches("<image ").count(), 2, "two panels");
    // The legend's swatch first, then the marks.
    let marks = &rects(&svg, "#FF3C3C")[1..];
    assert_eq!(marks.len(), 1, "one mark: {marks:?}");
    assert!(marks[0].1 >= 2.0, "the mark is at least 2 px wide: {marks:?}");
    // Steps narrower than a pixel: the paths are envelopes, not thick zigzag lines.
    let halos = svg.matches("stroke-width=\"6\"").count();
    assert_eq!(halos, 2, "the legend's two halo swatches, no stepped path on a halo");
    assert!(svg.contains("<polygon"), "the envelope is drawn");
    assert!(svg.len() < 1_500_000, "the SVG stays small ({} bytes)", svg.len());
}

#[test]
fn one_design_draws_without_comparison() {
    let dir = tempfile::tempdir().unwrap();
    let field = field(72, 1.0);
    let path = Series::new("plan", field.times_h.clone(), tidal_path(&field));
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &[path]).unwrap();
    let svg = read_svg(dir.path(), "depth_path");
    assert!(has_text(&svg, "Planned depth path over the current speed"));
    assert!(has_text(&svg, "plan"));
    assert!(!svg.contains("differ") && !svg.contains("panel above"));
    let halos = svg.matches("stroke-width=\"6\"").count();
    assert!(halos > 1, "72 steps on 900 px: the legend's swatch and a stepped line on a halo");

    let t = field.times_h.clone();
    let generated: Vec<f64> =
        t.iter().map(|h| (300.0 * (h / 4.0).sin().abs()).min(250.0)).collect();
    let zeros = vec![0.0; t.len()];
    let mut trace = PowerTrace {
        label: "plan",
        generator_rating_kw: 250.0,
        time_h: &t,
        generated_kw: &generated,
        hold_pump_kw: &zeros,
        change_pump_kw: &zeros,
    };
    figures::power_breakdown(dir.path(), &trace).unwrap();
    let svg = read_svg(dir.path(), "power_breakdown");
    assert!(has_text(&svg, "plan: generated power and pumping power over time"));
    assert!(has_text(&svg, "rated power Pg = 250.0 kW"));
    trace.generator_rating_kw = f64::NAN;
    figures::power_breakdown(dir.path(), &trace).unwrap();
    assert!(!read_svg(dir.path(), "power_breakdown").contains("rated power Pg"));
}

#[test]
fn the_hourly_figure_names_a_15_minute_step() {
    let dir = tempfile::tempdir().unwrap();
    let t: Vec<f64> = (0..96).map(|k| k as f64 * 0.25).collect();
    let p: Vec<f64> = t.iter().map(|h| 4e-4 + 1e-4 * (h / 2.0).sin()).collect();
    let speed: Vec<f64> = t.iter().map(|h| 1.2 + 0.3 * (h / 2.0).sin()).collect();
    let case = |label: &str| HourlyCase {
        label: label.into(),
        power_to_weight_kw_per_kg: p.clone(),
        speed_m_s: speed.clone(),
    };
    figures::power_to_weight_hourly(dir.path(), &t, &[case("Case I"), case("Case II")]).unwrap();
    let svg = read_svg(dir.path(), "power_to_weight_hourly");
    assert!(has_text(
        &svg,
        "Power-to-weight ratio per 15 min: the first case, then what each case changes"
    ));
    assert!(has_text(&svg, "P/m_t per 15 min"));
    assert!(!svg.contains("Hourly") && !svg.contains("hourly"));
    // One axis per panel: P/m_t, the speed, the difference.
    assert_eq!(svg.matches(">\nspeed at the turbine (m/s)\n</text>").count(), 1);
    assert!(!svg.contains("right axis"));
}
