//! The figure functions write a real PNG and an SVG with the axis titles, leave no temporary
//! file, and answer bad input (empty, constant, NaN, mismatched lengths) without panicking.

use std::path::Path;

use octcd::currents::CurrentField;
use octcd::figures::{self, FigureError, Series};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// Both files exist, the PNG is a PNG of some substance, the SVG has `texts` as text.
fn assert_figure(dir: &Path, stem: &str, texts: &[&str]) {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("PNG written");
    assert_eq!(png[..8], PNG_SIGNATURE, "{stem}.png has the PNG signature");
    assert!(png.len() > 10_000, "{stem}.png is only {} bytes", png.len());
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{stem}.svg is whole");
    for text in texts {
        assert!(svg.contains(&format!("{text}\n</text>")), "{stem}.svg lacks the text {text:?}");
    }
    assert_no_temporaries(dir);
}

fn assert_no_temporaries(dir: &Path) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "temporary file {name} left behind");
    }
}

fn hours(n: usize) -> Vec<f64> {
    (0..n).map(|k| k as f64).collect()
}

fn sensitivity_series() -> Vec<Series> {
    let pct = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
    vec![
        Series::new("rotor diameter d", pct.clone(), vec![3.8e-4, 4.0e-4, 4.27e-4, 4.5e-4, 4.7e-4]),
        Series::new(
            "generator rating Pg",
            pct.clone(),
            vec![4.3e-4, 4.29e-4, 4.27e-4, 4.2e-4, 4.1e-4],
        ),
        Series::new("tank volume nu", pct, vec![4.3e-4, 4.28e-4, 4.27e-4, 4.25e-4, 4.24e-4]),
    ]
}

/// A small field: `steps` hourly steps, `bins` bins 10 m apart from 10 m, faster near the top.
fn small_field(steps: usize, bins: usize) -> CurrentField {
    let bin_depths_m: Vec<f64> = (0..bins).map(|b| 10.0 + 10.0 * b as f64).collect();
    let mut speed_m_s = Vec::with_capacity(steps * bins);
    for k in 0..steps {
        for &z in &bin_depths_m {
            speed_m_s.push(1.6 * (-z / 150.0).exp() * (1.0 + 0.2 * (k as f64 / 6.0).sin()));
        }
    }
    CurrentField {
        time_labels: (0..steps).map(|k| k.to_string()).collect(),
        times_h: hours(steps),
        dt_h: 1.0,
        bin_depths_m,
        speed_m_s,
    }
}

fn wavy(n: usize, mean: f64, amplitude: f64, period: f64) -> Vec<f64> {
    (0..n).map(|k| mean + amplitude * (k as f64 / period).sin()).collect()
}

#[test]
fn sensitivity_writes_png_and_svg_with_axis_titles() {
    let dir = tempfile::tempdir().unwrap();
    figures::sensitivity(dir.path(), &sensitivity_series()).unwrap();
    assert_figure(
        dir.path(),
        "sensitivity",
        &[
            "change of the design variable from the base design (%)",
            "power-to-weight ratio P/m_t (W/kg)",
            "rotor diameter d",
        ],
    );
}

#[test]
fn power_to_weight_hourly_writes_both_axes() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(48);
    let cases: Vec<Series> = (0..3)
        .map(|i| {
            Series::new(
                format!("Case {}", i + 1),
                t.clone(),
                wavy(48, 4e-4 + 2e-5 * i as f64, 2e-4, 5.0),
            )
        })
        .collect();
    let speed: Vec<Series> = (0..3)
        .map(|i| Series::new(format!("speed {}", i + 1), t.clone(), wavy(48, 1.2, 0.3, 5.0)))
        .collect();
    figures::power_to_weight_hourly(dir.path(), &t, &cases, &speed).unwrap();
    assert_figure(
        dir.path(),
        "power_to_weight_hourly",
        &[
            "time since start of data (h)",
            "hourly power-to-weight ratio P/m_t (W/kg)",
            "current speed at the turbine&apos;s depth (m/s)",
            "speed 1 (right axis)",
        ],
    );
}

#[test]
fn depth_path_embeds_the_heatmap_and_draws_paths() {
    let dir = tempfile::tempdir().unwrap();
    let field = small_field(48, 30);
    let paths = vec![
        Series::new("Case I", hours(48), wavy(48, 100.0, 40.0, 4.0)),
        Series::new("Case III", hours(48), wavy(48, 80.0, 20.0, 7.0)),
    ];
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &paths).unwrap();
    assert_figure(
        dir.path(),
        "depth_path",
        &[
            "time since start of data (h)",
            "depth (m)",
            "current speed (m/s)",
            "Case III",
            "operating band 50–150 m",
        ],
    );
    let svg = std::fs::read_to_string(dir.path().join("depth_path.svg")).unwrap();
    assert!(
        svg.contains("<image ") && svg.contains("data:image/png;base64,iVBORw0KGgo"),
        "raster embedded"
    );
    assert!(!svg.contains("#010203"), "the raster stand-in was replaced");
    assert!(svg.len() < 1_000_000, "the SVG stays small ({} bytes)", svg.len());
}

#[test]
fn depth_path_draws_the_embedded_default_field() {
    let dir = tempfile::tempdir().unwrap();
    let field = CurrentField::embedded_default();
    let path = Series::new("Case II", field.times_h.clone(), vec![100.0; field.steps()]);
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &[path]).unwrap();
    assert_figure(dir.path(), "depth_path", &["depth (m)"]);
}

#[test]
fn convergence_writes_a_log_axis_figure() {
    let dir = tempfile::tempdir().unwrap();
    let series = vec![
        Series::new("GA", vec![1.0, 50.0, 400.0, 3000.0], vec![4.0e-4, 4.6e-4, 5.0e-4, 5.05e-4]),
        Series::new("PSO", vec![1.0, 30.0, 2000.0], vec![4.1e-4, 4.8e-4, 5.04e-4]),
        Series::new("Nelder-Mead", vec![1.0, 20.0, 200.0], vec![4.27e-4, 4.9e-4, 5.0e-4]),
        Series::new("L-BFGS", vec![1.0, 5.0, 30.0], vec![4.27e-4, 4.95e-4, 5.05e-4]),
    ];
    figures::convergence(dir.path(), &series).unwrap();
    assert_figure(
        dir.path(),
        "convergence",
        &[
            "inner solves (exact planner runs and QP solves, log scale)",
            "best exact power-to-weight ratio P/m_t (W/kg)",
            "L-BFGS",
        ],
    );
}

#[test]
fn power_breakdown_writes_three_panels() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(72);
    let generated = wavy(72, 200.0, 80.0, 6.0);
    let hold: Vec<f64> = wavy(72, 5.0, 5.0, 3.0).into_iter().map(|v| v.max(0.0)).collect();
    let change: Vec<f64> = (0..72).map(|k| if k % 9 == 0 { 0.4 } else { 0.0 }).collect();
    figures::power_breakdown(dir.path(), &t, &generated, &hold, &change).unwrap();
    assert_figure(
        dir.path(),
        "power_breakdown",
        &[
            "time since start of data (h)",
            "generated (kW)",
            "hold pumping (kW)",
            "change pumping (kW)",
        ],
    );
}

#[test]
fn empty_input_is_an_error_for_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let empty = Series::new("nothing", vec![], vec![]);
    let is_empty = |r: Result<(), FigureError>| matches!(r, Err(FigureError::Empty { .. }));
    assert!(is_empty(figures::sensitivity(d, &[])));
    assert!(is_empty(figures::sensitivity(d, std::slice::from_ref(&empty))));
    assert!(is_empty(figures::power_to_weight_hourly(d, &[], &[], &[])));
    assert!(is_empty(figures::power_to_weight_hourly(d, &[], std::slice::from_ref(&empty), &[])));
    assert!(is_empty(figures::convergence(d, &[])));
    assert!(is_empty(figures::convergence(d, std::slice::from_ref(&empty))));
    assert!(is_empty(figures::power_breakdown(d, &[], &[], &[], &[])));
    let no_steps = small_field(0, 5);
    assert!(is_empty(figures::depth_path(d, &no_steps, (50.0, 150.0), &[])));
    let no_bins = small_field(5, 0);
    assert!(is_empty(figures::depth_path(d, &no_bins, (50.0, 150.0), &[])));
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "a failed figure writes nothing");
}

#[test]
fn constant_series_still_draw() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let flat_y = Series::new("flat", vec![-10.0, 0.0, 10.0], vec![4e-4; 3]);
    let one_x = Series::new("one x", vec![0.0, 0.0, 0.0], vec![3e-4, 4e-4, 5e-4]);
    let single = Series::new("single point", vec![0.0], vec![0.0]);
    figures::sensitivity(d, std::slice::from_ref(&flat_y)).unwrap();
    figures::sensitivity(d, &[one_x]).unwrap();
    figures::sensitivity(d, &[single]).unwrap();
    let t = hours(24);
    let flat_case = Series::new("Case I", t.clone(), vec![4e-4; 24]);
    let flat_speed = Series::new("speed", t.clone(), vec![1.0; 24]);
    figures::power_to_weight_hourly(d, &t, &[flat_case], &[flat_speed]).unwrap();
    figures::convergence(d, &[Series::new("GA", vec![10.0], vec![4e-4])]).unwrap();
    figures::convergence(d, &[flat_y]).unwrap(); // x <= 0 skipped, the rest is flat
    figures::power_breakdown(d, &t, &[100.0; 24], &[0.0; 24], &[0.0; 24]).unwrap();
    let mut still = small_field(12, 6);
    still.speed_m_s.iter_mut().for_each(|v| *v = 1.0);
    figures::depth_path(
        d,
        &still,
        (50.0, 150.0),
        &[Series::new("hold", hours(12), vec![60.0; 12])],
    )
    .unwrap();
    let one_cell = small_field(1, 1);
    figures::depth_path(d, &one_cell, (50.0, 150.0), &[]).unwrap();
    assert_figure(d, "depth_path", &["depth (m)"]);
}

#[test]
fn non_finite_values_are_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let holes = Series::new(
        "holes",
        vec![-10.0, -5.0, 0.0, f64::NAN, 10.0],
        vec![4e-4, f64::NAN, 4.2e-4, 4.3e-4, f64::INFINITY],
    );
    figures::sensitivity(d, &[holes]).unwrap();
    let solves =
        Series::new("GA", vec![1.0, f64::NAN, 10.0, 100.0], vec![4e-4, 4.1e-4, f64::NAN, 5e-4]);
    figures::convergence(d, &[solves]).unwrap();
    let t = hours(24);
    let mut generated = wavy(24, 200.0, 50.0, 4.0);
    generated[5] = f64::NAN;
    figures::power_breakdown(d, &t, &generated, &[f64::NAN; 24], &[0.1; 24]).unwrap();
    let mut case = wavy(24, 4e-4, 1e-4, 4.0);
    case[3] = f64::NEG_INFINITY;
    figures::power_to_weight_hourly(d, &t, &[Series::new("Case I", t.clone(), case)], &[]).unwrap();
    let mut field = small_field(24, 10);
    field.speed_m_s[7] = f64::NAN;
    let mut depth = wavy(24, 100.0, 30.0, 4.0);
    depth[10] = f64::NAN;
    figures::depth_path(d, &field, (f64::NAN, 150.0), &[Series::new("Case III", t, depth)])
        .unwrap();
    assert_no_temporaries(d);

    let all_nan = Series::new("nan", vec![f64::NAN; 3], vec![f64::NAN; 3]);
    assert!(matches!(figures::sensitivity(d, &[all_nan]), Err(FigureError::Empty { .. })));
}

#[test]
fn mismatched_lengths_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bad = Series::new("bad", vec![0.0, 1.0], vec![1.0]);
    assert!(matches!(figures::sensitivity(d, &[bad]), Err(FigureError::LengthMismatch { .. })));
    let t = hours(4);
    let r = figures::power_breakdown(d, &t, &[1.0; 4], &[1.0; 3], &[1.0; 4]);
    assert!(
        matches!(r, Err(FigureError::LengthMismatch { ref what, expected: 4, got: 3, .. }) if what == "hold_pump_kw")
    );
    let mut field = small_field(4, 3);
    field.speed_m_s.pop();
    assert!(matches!(
        figures::depth_path(d, &field, (50.0, 150.0), &[]),
        Err(FigureError::LengthMismatch { .. })
    ));
}

#[test]
fn figures_overwrite_and_create_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let nested = dir.path().join("results").join("figures");
    figures::sensitivity(&nested, &sensitivity_series()).unwrap();
    figures::sensitivity(&nested, &sensitivity_series()[..1]).unwrap();
    assert_figure(&nested, "sensitivity", &["rotor diameter d"]);
    let svg = std::fs::read_to_string(nested.join("sensitivity.svg")).unwrap();
    assert!(!svg.contains("tank volume nu"), "the second call replaced the first figure");
}

#[test]
fn a_field_with_unsorted_depths_is_invalid() {
    let dir = tempfile::tempdir().unwrap();
    let mut field = small_field(4, 3);
    field.bin_depths_m.swap(0, 2);
    let r = figures::depth_path(dir.path(), &field, (50.0, 150.0), &[]);
    assert!(matches!(r, Err(FigureError::Invalid { .. })), "{r:?}");
}
