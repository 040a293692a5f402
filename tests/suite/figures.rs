//! The figure functions write a PNG (the SVG's own rendering, text included) and an SVG with
//! the titles, axis titles and legend names, leave no temporary file, draw what they say they
//! draw (cropped depths, relative changes, differences, gaps) and answer bad input (empty,
//! constant, non-finite, mismatched lengths) with an error or a drawing, never a panic.

use std::path::Path;

use octcd::field::CurrentField;
use octcd::figures::{
    self, BoundStep, CertifyBest, CertifySearch, ConvergenceRun, FigureError, GAP_FLOOR_PERCENT,
    HourlyCase, LeafRect, PowerTrace, Series,
};
use octcd::model::{Constants, Design, DesignVar};
use resvg::tiny_skia::Pixmap;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// The SVG's `width` and `height` attributes.
fn svg_size(svg: &str) -> (u32, u32) {
    let attr = |name: &str| -> u32 {
        let at = svg.find(&format!(" {name}=\"")).expect("size attribute") + name.len() + 3;
        svg[at..].split('"').next().unwrap().parse().unwrap()
    };
    (attr("width"), attr("height"))
}

/// Both files exist; the PNG decodes, has the SVG's size and dark (text) pixels in the title
/// strip; the SVG is whole and has each of `texts` as a whole text element.
fn assert_figure(dir: &Path, stem: &str, texts: &[&str]) -> String {
    let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("PNG written");
    assert_eq!(png[..8], PNG_SIGNATURE, "{stem}.png has the PNG signature");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{stem}.svg is whole");
    let image = Pixmap::decode_png(&png).expect("the PNG decodes");
    assert_eq!((image.width(), image.height()), svg_size(&svg), "{stem}: PNG and SVG sizes");
    // The title is centred in the top 45 rows: its glyphs are dark pixels on white.
    let dark = image.pixels()[..image.width() as usize * 45]
        .iter()
        .filter(|p| p.red() < 100 && p.green() < 100 && p.blue() < 100)
        .count();
    assert!(dark > 300, "{stem}.png: the title was not rendered ({dark} dark pixels)");
    for text in texts {
        assert!(has_text(&svg, text), "{stem}.svg lacks the text {text:?}");
    }
    assert_no_temporaries(dir);
    svg
}

/// Whether `svg` has a text element whose whole content is `text` (as plotters escapes it).
fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{}\n</text>", text.replace('\'', "&apos;")))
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

const BASE_KW_PER_KG: f64 = 4.27e-4;

fn sensitivity_series() -> Vec<Series> {
    let pct = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
    vec![
        Series::new("rotor diameter d", pct.clone(), vec![3.8e-4, 4.0e-4, 4.27e-4, 4.5e-4, 4.7e-4]),
        Series::new(
            "generator rating Pg",
            pct.clone(),
            vec![4.272e-4, 4.271e-4, 4.27e-4, 4.269e-4, 4.268e-4],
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
fn sensitivity_draws_a_tornado_on_one_axis_sorted_by_size() {
    let dir = tempfile::tempdir().unwrap();
    figures::sensitivity(dir.path(), "the base design", BASE_KW_PER_KG, &sensitivity_series())
        .unwrap();
    let svg = assert_figure(
        dir.path(),
        "sensitivity",
        &[
            "Sensitivity of the power-to-weight ratio around the base design",
            "change of P/m_t from the base design (%)",
            "rotor diameter d (±10%)",
            "generator rating Pg (±10%)",
            "tank volume nu (±10%)",
            "variable at -10% (upper bar)",
            "variable at +10% (lower bar)",
            "Centre: the base design, P/m_t = 4.2700×10⁻⁴ kW/kg. Each variable is changed alone, \
             the others held; the value at each bar's end is the change of P/m_t.",
            // 3.8/4.27 - 1 = -11.0%, 4.7/4.27 - 1 = +10.1%: relative to the centre.
            "-11.0%",
            "+10.1%",
            // The small ones keep their values at the bar ends.
            "+0.0468%",
            "-0.0468%",
            "+0.703%",
            "-0.703%",
        ],
    );
    // Sorted by size: rows are drawn from the bottom up, so the largest change (the rotor's)
    // is the last row title drawn, on top.
    let at = |t: &str| svg.find(&format!(">\n{t}\n</text>")).unwrap();
    assert!(at("generator rating Pg (±10%)") < at("tank volume nu (±10%)"));
    assert!(at("tank volume nu (±10%)") < at("rotor diameter d (±10%)"));
}

#[test]
fn sensitivity_names_its_centre() {
    let dir = tempfile::tempdir().unwrap();
    figures::sensitivity(dir.path(), "the given design", BASE_KW_PER_KG, &sensitivity_series())
        .unwrap();
    assert_figure(
        dir.path(),
        "sensitivity",
        &[
            "Sensitivity of the power-to-weight ratio around the given design",
            "change of P/m_t from the given design (%)",
        ],
    );
}

#[test]
fn sensitivity_needs_a_usable_centre_value() {
    let dir = tempfile::tempdir().unwrap();
    for base in [0.0, f64::NAN, f64::INFINITY] {
        let r = figures::sensitivity(dir.path(), "the base design", base, &sensitivity_series());
        assert!(matches!(r, Err(FigureError::Invalid { .. })), "base {base}: {r:?}");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

/// A breakdown with a rating of 1000 kW.
fn trace<'a>(
    label: &'a str,
    time_h: &'a [f64],
    generated_kw: &'a [f64],
    hold_pump_kw: &'a [f64],
    change_pump_kw: &'a [f64],
) -> PowerTrace<'a> {
    PowerTrace {
        label,
        generator_rating_kw: 1000.0,
        time_h,
        generated_kw,
        hold_pump_kw,
        change_pump_kw,
    }
}

fn hourly_case(label: &str, p: Vec<f64>, speed: Vec<f64>) -> HourlyCase {
    HourlyCase { label: label.into(), power_to_weight_kw_per_kg: p, speed_m_s: speed }
}

#[test]
fn hourly_draws_the_first_case_then_the_differences() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(48);
    let p1 = wavy(48, 4e-4, 2e-4, 5.0);
    let p2: Vec<f64> = p1.iter().map(|p| p + 2e-5).collect();
    let p3: Vec<f64> = p2.iter().map(|p| p - 1e-5).collect();
    let speed = wavy(48, 1.2, 0.3, 5.0);
    let cases = vec![
        hourly_case("Case 1", p1.clone(), speed.clone()),
        hourly_case("Case 2", p2, speed.clone()),
        hourly_case("Case 3", p3, speed.clone()),
    ];
    figures::power_to_weight_hourly(dir.path(), &t, &cases).unwrap();
    let svg = assert_figure(
        dir.path(),
        "power_to_weight_hourly",
        &[
            "time since start of data (h)",
            "P/m_t (10⁻⁴ kW/kg)",
            "difference (10⁻⁴ kW/kg)",
            "speed at the turbine (m/s)",
            "P/m_t per hour",
            "current speed at the turbine's depth",
            "difference of P/m_t per hour",
            "Case 1",
            "Case 2 − Case 1",
            "Case 3 − Case 2",
        ],
    );
    let mean1 = p1.iter().sum::<f64>() / 48.0;
    let percent = 100.0 * 2e-5 / mean1;
    let mean =
        format!(">\nmean +0.2000×10⁻⁴ kW/kg ({percent:+.2}%); same water in all 48 steps\n<");
    assert!(svg.contains(&mean), "mean of II − I");
    assert!(svg.contains("mean -0.1000×10⁻⁴ kW/kg ("), "mean of III − II");
    // Same water for all three: no step is shaded, and the labels say so.
    assert!(!svg.contains("steps in other water"));

    // Case 3 flies elsewhere for one hour: its panel shades it and says by how much.
    let mut other = speed.clone();
    other[10] += 0.0005;
    let cases = vec![
        hourly_case("Case 1", p1.clone(), speed.clone()),
        hourly_case("Case 3", p1.clone(), other),
    ];
    figures::power_to_weight_hourly(dir.path(), &t, &cases).unwrap();
    let svg = assert_figure(
        dir.path(),
        "power_to_weight_hourly",
        &["steps in other water (the speeds at the turbine differ)"],
    );
    assert!(svg.contains("; other water in 1 of 48 steps, by at most 0.00050 m/s\n</text>"));
}

#[test]
fn hourly_with_one_case_and_no_speed_draws_one_panel() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(24);
    let cases = [hourly_case("Case I", wavy(24, 4e-4, 1e-4, 3.0), vec![])];
    figures::power_to_weight_hourly(dir.path(), &t, &cases).unwrap();
    let svg =
        assert_figure(dir.path(), "power_to_weight_hourly", &["Case I", "P/m_t (10⁻⁴ kW/kg)"]);
    assert!(!svg.contains("right axis"), "no speed, no speed legend");
}

#[test]
fn depth_path_crops_to_the_band_and_draws_one_panel_per_distinct_path() {
    let dir = tempfile::tempdir().unwrap();
    let field = small_field(48, 30); // bins from 10 to 300 m
    let first = wavy(48, 100.0, 40.0, 4.0);
    let mut second = first.clone();
    second[3] += 10.0;
    second[20] += 10.0;
    let paths = vec![
        Series::new("Case I", hours(48), first.clone()),
        Series::new("Case II", hours(48), first),
        Series::new("Case III", hours(48), second),
    ];
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &paths).unwrap();
    // The colour bar spans the speeds of the bins shown: those overlapping 40–160 m.
    let shown: Vec<f64> = (0..48)
        .flat_map(|k| {
            let field = &field;
            (3..16).map(move |b| field.speed_m_s[k * 30 + b]) // 40 m to 160 m
        })
        .collect();
    let lo = shown.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = shown.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let svg = assert_figure(
        dir.path(),
        "depth_path",
        &[
            "Planned depth paths over the current speed",
            "time since start of data (h)",
            "depth (m)",
            "current speed (m/s)",
            "planned depth path",
            "path of the panel above, under this one",
            "steps where the two differ",
            "differs",
            "operating band 50–150 m",
            "Cases I and II",
            "Case III",
            &format!("{lo:.2} m/s"),
            &format!("{hi:.2} m/s"),
        ],
    );
    // Cases I and II fly the same path: one panel; Case III parts from it in two steps.
    assert!(!has_text(&svg, "Case I") && !has_text(&svg, "Case II"), "identical panels merged");
    assert!(svg.contains("; 2 of 48 steps at another depth than Cases I and II\n</text>"));
    // Cropped: no depth tick far outside the band, though the field reaches 300 m.
    assert!(!has_text(&svg, "250") && !has_text(&svg, "300"), "the depth axis is cropped");
    assert!(has_text(&svg, "100"));
    // One heatmap per panel, each an embedded PNG.
    assert_eq!(svg.matches("<image ").count(), 2);
    assert!(svg.contains("data:image/png;base64,iVBORw0KGgo"), "raster embedded");
    assert!(!svg.contains("#010203"), "every raster stand-in was replaced");
    assert!(svg.len() < 1_500_000, "the SVG stays small ({} bytes)", svg.len());
}

#[test]
fn depth_path_draws_the_embedded_default_field() {
    let dir = tempfile::tempdir().unwrap();
    let field = CurrentField::embedded_default();
    let path = Series::new("Case II", field.times_h.clone(), vec![100.0; field.steps()]);
    figures::depth_path(dir.path(), &field, (50.0, 150.0), &[path]).unwrap();
    let svg = assert_figure(dir.path(), "depth_path", &["depth (m)", "Case II"]);
    assert_eq!(svg.matches("<image ").count(), 1);
    assert!(!svg.contains("under this one"), "one path: nothing to compare with");
    assert!(!has_text(&svg, "differs") && !svg.contains("at another depth"));
}

fn run(label: &str, solves: Vec<usize>, wall_s: Vec<f64>, best: Vec<f64>) -> ConvergenceRun {
    ConvergenceRun {
        label: label.into(),
        inner_solves: solves,
        wall_s,
        best_power_to_weight_kw_per_kg: best,
    }
}

fn convergence_runs() -> Vec<ConvergenceRun> {
    vec![
        run("GA", vec![40, 400, 3000], vec![0.01, 0.1, 0.9], vec![4.0e-4, 5.0e-4, 5.15e-4]),
        run("PSO", vec![40, 2000], vec![0.02, 0.6], vec![4.1e-4, 5.14e-4]),
        run(
            "Nelder-Mead + polish (soft)",
            vec![1, 20, 200],
            vec![0.001, 0.02, 0.2],
            vec![4.27e-4, 4.9e-4, 5.149e-4],
        ),
        run(
            "L-BFGS + polish (soft)",
            vec![1, 5, 30],
            vec![0.001, 0.01, 0.1],
            vec![4.27e-4, 4.95e-4, 5.148e-4],
        ),
        run(
            "L-BFGS + polish (qp)",
            vec![1, 5, 30],
            vec![0.1, 1.0, 12.0],
            vec![4.27e-4, 4.95e-4, 5.149999e-4],
        ),
    ]
}

#[test]
fn convergence_draws_gaps_against_solves_and_wall_time() {
    let dir = tempfile::tempdir().unwrap();
    figures::convergence(dir.path(), &convergence_runs()).unwrap();
    let floor = format!("{GAP_FLOOR_PERCENT}");
    assert_eq!(floor, "0.0001");
    assert_figure(
        dir.path(),
        "convergence",
        &[
            "Convergence of the outer optimizers",
            "against inner solves",
            "against wall time",
            "inner solves (planner runs and surrogate solves, log scale)",
            "wall time (s, log scale)",
            "gap to the best exact P/m_t (%, log scale)",
            "GA",
            "PSO",
            "Nelder-Mead + polish (soft)",
            "L-BFGS + polish (soft)",
            "L-BFGS + polish (qp)",
            // The GA's gap ends at exactly 0: on the row "exact", which the note says.
            "Gap = (best − P/m_t) / best, best = 5.1500×10⁻⁴ kW/kg, the best exact P/m_t any \
             run found; gaps below 0.0001% (the tables' resolution) are drawn at 0.0001%, a gap \
             of 0 on the row \u{201c}exact\u{201d}.",
            "exact",
            // L-BFGS (qp) ends 0.00002% below the best: at the floor, hollow, explained.
            "hollow end: gap below 0.0001%, drawn at it",
        ],
    );
}

#[test]
fn convergence_with_every_gap_zero_still_draws() {
    let dir = tempfile::tempdir().unwrap();
    let same = vec![
        run("GA", vec![10], vec![0.5], vec![4e-4]),
        run("PSO", vec![20], vec![0.7], vec![4e-4]),
    ];
    figures::convergence(dir.path(), &same).unwrap();
    assert_figure(dir.path(), "convergence", &["GA", "PSO"]);
}

#[test]
fn convergence_of_a_zero_best_is_invalid() {
    let dir = tempfile::tempdir().unwrap();
    let r = figures::convergence(
        dir.path(),
        &[run("GA", vec![1, 2], vec![0.1, 0.2], vec![-1e-4, 0.0])],
    );
    assert!(matches!(r, Err(FigureError::Invalid { .. })), "{r:?}");
}

#[test]
fn power_breakdown_writes_three_panels() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(72);
    let generated = wavy(72, 200.0, 80.0, 6.0);
    let hold: Vec<f64> = wavy(72, 5.0, 5.0, 3.0).into_iter().map(|v| v.max(0.0)).collect();
    let change: Vec<f64> = (0..72).map(|k| if k % 9 == 0 { 0.4 } else { 0.0 }).collect();
    let trace = PowerTrace {
        label: "Case III",
        generator_rating_kw: 260.0,
        time_h: &t,
        generated_kw: &generated,
        hold_pump_kw: &hold,
        change_pump_kw: &change,
    };
    figures::power_breakdown(dir.path(), &trace).unwrap();
    assert_figure(
        dir.path(),
        "power_breakdown",
        &[
            "Case III: generated power and pumping power over time",
            "rated power Pg = 260.0 kW",
            "time since start of data (h)",
            "generated (kW)",
            "hold pumping (kW)",
            "change pumping (kW)",
            "pumping to change depth P_CD (mean 0.0444 kW)",
        ],
    );
}

/// Issue 30: the study's power breakdown showed Case IV only; every case gets its bars.
#[test]
fn the_power_breakdown_of_a_study_shows_every_case_not_only_the_last() {
    let dir = tempfile::tempdir().unwrap();
    let t = hours(72);
    let names = ["Case I", "Case II", "Case III", "Case IV"];
    let generated: Vec<Vec<f64>> =
        (0..4).map(|k| wavy(72, 200.0 + 20.0 * k as f64, 80.0, 6.0)).collect();
    let hold: Vec<Vec<f64>> = (0..4).map(|k| vec![0.05 * (k + 1) as f64; 72]).collect();
    let change: Vec<f64> = (0..72).map(|k| if k % 9 == 0 { 0.4 } else { 0.0 }).collect();
    let traces: Vec<PowerTrace<'_>> = (0..4)
        .map(|k| PowerTrace {
            label: names[k],
            generator_rating_kw: 700.0 - 50.0 * k as f64,
            time_h: &t,
            generated_kw: &generated[k],
            hold_pump_kw: &hold[k],
            change_pump_kw: &change,
        })
        .collect();
    figures::power_breakdown_cases(dir.path(), &traces).unwrap();
    let svg = assert_figure(
        dir.path(),
        "power_breakdown",
        &[
            "Mean generated power and pumping power of each case",
            "generated (kW)",
            "hold pumping (kW)",
            "change pumping (kW)",
            "Case I",
            "Case II",
            "Case III",
            "Case IV",
            "0.0500 kW",
            "0.200 kW",
            "0.0444 kW",
            "Pg 700.0 kW (0% of steps)",
            "Pg 550.0 kW (0% of steps)",
        ],
    );
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for g in &generated {
        let label = format!("{} kW", three_digits(mean(g)));
        assert!(has_text(&svg, &label), "a bar of {label:?} for each case");
    }
    // Every case's pumping share is in the note.
    for name in names {
        assert!(svg.contains(&format!("{name} 0.")), "the note lacks {name}'s share");
    }
    let too_many = vec![traces[0]; figures::MAX_CASES + 1];
    let r = figures::power_breakdown_cases(dir.path(), &too_many);
    assert!(matches!(r, Err(FigureError::Invalid { .. })), "{r:?}");
    assert!(matches!(
        figures::power_breakdown_cases(dir.path(), &[]),
        Err(FigureError::Empty { .. })
    ));
}

/// Three significant digits, as the figures write a mean of a few hundred kW.
fn three_digits(v: f64) -> String {
    format!("{:.0}", v)
}

fn certify_history() -> Vec<BoundStep> {
    let step = |boxes, upper, best| BoundStep {
        boxes,
        upper_bound_kw_per_kg: upper,
        best_power_to_weight_kw_per_kg: best,
    };
    vec![
        step(1, 6.3e-4, 1.8e-4),
        step(3, 6.1e-4, 3.4e-4),
        step(17, 5.9e-4, 3.7e-4),
        step(200, 5.3e-4, 5.0e-4),
        step(2000, 5.15e-4, 5.145e-4),
    ]
}

/// A leaf over (d, nu) with Pg over its whole box and the cable at base.
fn leaf(d: (f64, f64), nu: (f64, f64), open: bool) -> LeafRect {
    let base = Constants::default().base_design();
    let corner = |d: f64, pg: f64, nu: f64| {
        base.with(DesignVar::RotorDiameter, d)
            .with(DesignVar::GeneratorRating, pg)
            .with(DesignVar::TankVolume, nu)
    };
    LeafRect {
        lower: corner(d.0, 70.0, nu.0),
        upper: corner(d.1, 770.0, nu.1),
        upper_bound_kw_per_kg: 5.2e-4,
        open,
    }
}

fn certify_leaves() -> Vec<LeafRect> {
    vec![
        leaf((2.0, 12.0), (3.1, 34.3), false),
        leaf((12.0, 17.0), (3.1, 34.3), false),
        leaf((17.0, 22.0), (3.1, 18.0), false),
        leaf((17.0, 22.0), (18.0, 34.3), true),
        leaf((17.0, 22.0), (18.0, 34.3), true), // another Pg slice of the same rectangle
    ]
}

fn best_design() -> CertifyBest {
    let base = Constants::default().base_design();
    CertifyBest {
        design: base
            .with(DesignVar::RotorDiameter, 22.0)
            .with(DesignVar::GeneratorRating, 495.3)
            .with(DesignVar::TankVolume, 18.2),
        power_to_weight_kw_per_kg: 5.145e-4,
    }
}

/// The paper's three variables, free.
fn paper_vars() -> Vec<DesignVar> {
    DesignVar::ALL.into_iter().filter(|v| !v.optional()).collect()
}

fn search(history: Vec<BoundStep>, leaves: Vec<LeafRect>) -> CertifySearch {
    CertifySearch {
        vars: paper_vars(),
        history,
        leaves,
        best: Some(best_design()),
        tolerance: 1e-3,
    }
}

#[test]
fn certify_draws_the_gap_to_the_tolerance_and_the_leaves_with_zooms() {
    let dir = tempfile::tempdir().unwrap();
    figures::certify(dir.path(), &search(certify_history(), certify_leaves())).unwrap();
    let svg = assert_figure(
        dir.path(),
        "certify",
        &[
            "Branch and bound: the gap to the tolerance and the final boxes",
            "relative gap (bound − incumbent) / incumbent",
            "tolerance 0.100%",
            "dropped leaf boxes (3)",
            "open leaf boxes (2)",
            "best design",
            "gap",
            "final gap 0.0972%",
            "leaf boxes",
            "all, projected on (d, nu)",
            "boxes bounded (log scale)",
            "(bound − incumbent) / incumbent (%, log scale)",
            "rotor diameter d (m)",
            "tank volume nu (m³)",
            "generator rating Pg (kW)",
            "near the best design, on (d, Pg)",
            "near the best design, on (d, nu)",
            "near the best design, on (Pg, nu)",
            "After 2000 boxes: no design beats 5.1500×10⁻⁴ kW/kg; the best found is \
             5.1450×10⁻⁴ kW/kg.",
            "Best design: d = 22.000 m, Pg = 495.3 kW, nu = 18.200 m³ (P/m_t = 5.1450×10⁻⁴ \
             kW/kg).",
        ],
    );
    // One zoom per pair of the three variables; the cable, held, is drawn nowhere.
    assert_eq!(svg.matches(">\nzoom\n</text>").count(), 3);
    assert!(!svg.contains("cable length"), "a held variable has no axis");
}

/// Bug: the certificate figure drew d, Pg and nu whatever the search left free, and so
/// silently dropped the cable (issue 28). Every free variable of the table has its axes, each
/// pair of them its zoom, and the best design's note names them all.
#[test]
fn certify_draws_every_free_variable_of_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let all = DesignVar::ALL.to_vec();
    let base = Constants::default().base_design();
    // Boxes that halve every variable's box once (two along each), the best at the base.
    let leaves: Vec<LeafRect> = (0..2usize.pow(DesignVar::COUNT as u32))
        .map(|corner| {
            let half = |var: DesignVar, hi: bool| {
                let (lo, up) = (0.1 * base[var], 1.1 * base[var]);
                let mid = 0.5 * (lo + up);
                if hi { (mid, up) } else { (lo, mid) }
            };
            let bit = |var: DesignVar| corner >> var.index() & 1 == 1;
            LeafRect {
                lower: Design::from_fn(|v| half(v, bit(v)).0),
                upper: Design::from_fn(|v| half(v, bit(v)).1),
                upper_bound_kw_per_kg: 5.0e-4 + 1e-6 * corner as f64,
                open: corner == 0,
            }
        })
        .collect();
    let best = CertifyBest { design: base, power_to_weight_kw_per_kg: 4.9e-4 };
    let whole = CertifySearch {
        vars: all.clone(),
        leaves,
        best: Some(best),
        ..search(certify_history(), vec![])
    };
    figures::certify(dir.path(), &whole).unwrap();
    let titles: Vec<String> = all.iter().map(|v| v.label_with_unit()).collect();
    let titles: Vec<&str> = titles.iter().map(String::as_str).collect();
    let svg = assert_figure(dir.path(), "certify", &titles);
    let pairs = DesignVar::COUNT * (DesignVar::COUNT - 1) / 2;
    assert_eq!(svg.matches(">\nzoom\n</text>").count(), pairs);
    for (i, x) in all.iter().enumerate() {
        for y in &all[i + 1..] {
            let detail = format!("near the best design, on ({}, {})", x.symbol(), y.symbol());
            assert!(has_text(&svg, &detail), "no zoom on {detail}");
        }
        let value = format!("{} = {} {}", x.symbol(), x.format(base[*x]), x.unit());
        assert!(svg.contains(&value), "the best design's note lacks {value}");
    }
    let first_last =
        format!("all, projected on ({}, {})", all[0].symbol(), all[all.len() - 1].symbol());
    assert!(has_text(&svg, &first_last), "{first_last}");

    // One free variable: the boxes at their bounds, against the variable.
    let nu = DesignVar::TankVolume;
    let alone = CertifySearch { vars: vec![nu], ..whole.clone() };
    figures::certify(dir.path(), &alone).unwrap();
    let svg = assert_figure(
        dir.path(),
        "certify",
        &[
            "tank volume nu (m³)",
            "bound on P/m_t (10⁻⁴ kW/kg)",
            "all, on nu at their bound",
            "near the best design, on nu",
        ],
    );
    assert_eq!(svg.matches(">\nzoom\n</text>").count(), 1);
    assert!(!svg.contains("rotor diameter d (m)"));
    // Two: one plane.
    let two = CertifySearch { vars: vec![nu, DesignVar::CableLength], ..whole.clone() };
    figures::certify(dir.path(), &two).unwrap();
    let svg = assert_figure(dir.path(), "certify", &["near the best design, on (nu, L)"]);
    assert_eq!(svg.matches(">\nzoom\n</text>").count(), 1);
    // Drawn under another name, for a second certificate in the same folder.
    figures::certify_as(dir.path(), "certify_case_iv", &whole).unwrap();
    assert_figure(dir.path(), "certify_case_iv", &titles);
    // No free variable is not a certificate.
    let none = CertifySearch { vars: vec![], ..whole };
    assert!(matches!(figures::certify(dir.path(), &none), Err(FigureError::Invalid { .. })));
}

#[test]
fn certify_skips_an_infinite_root_bound_and_sorts_the_history() {
    let dir = tempfile::tempdir().unwrap();
    let mut history = certify_history();
    history[0].upper_bound_kw_per_kg = f64::INFINITY;
    history.reverse();
    let no_leaves = CertifySearch { best: None, ..search(history, vec![]) };
    figures::certify(dir.path(), &no_leaves).unwrap();
    let svg = assert_figure(dir.path(), "certify", &["final gap 0.0972%", "no leaves"]);
    assert!(!svg.contains("open leaf boxes"), "no zero count in the legend");
    assert!(!svg.contains("dropped leaf boxes"), "no zero count in the legend");
    // Leaves alone, one of zero height (a search over d only), draw too.
    let flat =
        vec![leaf((20.0, 22.0), (31.2, 31.2), true), leaf((f64::NAN, 1.0), (1.0, 2.0), false)];
    figures::certify(dir.path(), &search(vec![], flat)).unwrap();
    let svg = assert_figure(dir.path(), "certify", &["no finite history", "open leaf boxes (1)"]);
    assert!(!svg.contains("dropped leaf boxes"), "the NaN leaf is left out, so none is dropped");
}

#[test]
fn certify_needs_a_positive_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    for tolerance in [0.0, -1e-3, f64::NAN] {
        let bad = CertifySearch { tolerance, ..search(certify_history(), certify_leaves()) };
        let r = figures::certify(dir.path(), &bad);
        assert!(matches!(r, Err(FigureError::Invalid { .. })), "tolerance {tolerance}: {r:?}");
    }
}

#[test]
fn empty_input_is_an_error_for_every_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let empty = Series::new("nothing", vec![], vec![]);
    let is_empty = |r: Result<(), FigureError>| matches!(r, Err(FigureError::Empty { .. }));
    let base = "the base design";
    assert!(is_empty(figures::sensitivity(d, base, BASE_KW_PER_KG, &[])));
    assert!(is_empty(figures::sensitivity(d, base, BASE_KW_PER_KG, std::slice::from_ref(&empty))));
    assert!(is_empty(figures::power_to_weight_hourly(d, &[], &[])));
    assert!(is_empty(figures::power_to_weight_hourly(d, &[], &[hourly_case("I", vec![], vec![])])));
    let all_nan = hourly_case("I", vec![f64::NAN; 3], vec![1.0; 3]);
    assert!(is_empty(figures::power_to_weight_hourly(d, &hours(3), &[all_nan])));
    assert!(is_empty(figures::convergence(d, &[])));
    assert!(is_empty(figures::convergence(d, &[run("GA", vec![], vec![], vec![])])));
    // Values, but no point a log axis can place (no solves, no time).
    assert!(is_empty(figures::convergence(d, &[run("GA", vec![0], vec![0.0], vec![4e-4])])));
    assert!(is_empty(figures::power_breakdown(d, &trace("Case I", &[], &[], &[], &[]))));
    let no_steps = small_field(0, 5);
    assert!(is_empty(figures::depth_path(d, &no_steps, (50.0, 150.0), &[])));
    let no_bins = small_field(5, 0);
    assert!(is_empty(figures::depth_path(d, &no_bins, (50.0, 150.0), &[])));
    assert!(is_empty(figures::certify(d, &search(vec![], vec![]))));
    let nan_step = BoundStep {
        boxes: 1,
        upper_bound_kw_per_kg: f64::NAN,
        best_power_to_weight_kw_per_kg: 4e-4,
    };
    let zero_boxes = BoundStep { boxes: 0, ..certify_history()[1] };
    assert!(is_empty(figures::certify(d, &search(vec![nan_step, zero_boxes], vec![]))));
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "a failed figure writes nothing");
}

#[test]
fn constant_series_still_draw() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let flat_y = Series::new("flat", vec![-10.0, 0.0, 10.0], vec![4e-4; 3]);
    let one_x = Series::new("one x", vec![0.0, 0.0, 0.0], vec![3e-4, 4e-4, 5e-4]);
    let single = Series::new("single point", vec![0.0], vec![4e-4]);
    figures::sensitivity(d, "the base design", 4e-4, std::slice::from_ref(&flat_y)).unwrap();
    figures::sensitivity(d, "the base design", 4e-4, &[one_x]).unwrap();
    figures::sensitivity(d, "the base design", 4e-4, &[single]).unwrap();
    let t = hours(24);
    let flat = hourly_case("Case I", vec![4e-4; 24], vec![1.0; 24]);
    figures::power_to_weight_hourly(d, &t, &[flat.clone(), flat]).unwrap();
    figures::convergence(d, &[run("GA", vec![10], vec![1.0], vec![4e-4])]).unwrap();
    figures::power_breakdown(d, &trace("Case I", &t, &[100.0; 24], &[0.0; 24], &[0.0; 24]))
        .unwrap();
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
    let one_step =
        [BoundStep { boxes: 1, upper_bound_kw_per_kg: 5e-4, best_power_to_weight_kw_per_kg: 5e-4 }];
    let point = vec![leaf((22.0, 22.0), (18.0, 18.0), false)];
    figures::certify(d, &search(one_step.to_vec(), point)).unwrap();
    assert_figure(d, "depth_path", &["depth (m)"]);
    assert_figure(d, "certify", &["final gap 0%"]);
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
    figures::sensitivity(d, "the base design", 4.2e-4, &[holes]).unwrap();
    let solves = run(
        "GA",
        vec![1, 5, 10, 100],
        vec![0.1, f64::NAN, 0.3, f64::INFINITY],
        vec![4e-4, 4.1e-4, f64::NAN, 5e-4],
    );
    figures::convergence(d, &[solves]).unwrap();
    let t = hours(24);
    let mut generated = wavy(24, 200.0, 50.0, 4.0);
    generated[5] = f64::NAN;
    figures::power_breakdown(d, &trace("", &t, &generated, &[f64::NAN; 24], &[0.1; 24])).unwrap();
    let mut p = wavy(24, 4e-4, 1e-4, 4.0);
    p[3] = f64::NEG_INFINITY;
    let mut speed = wavy(24, 1.0, 0.2, 4.0);
    speed[7] = f64::NAN;
    let cases =
        [hourly_case("Case I", p.clone(), speed.clone()), hourly_case("Case II", p, vec![])];
    figures::power_to_weight_hourly(d, &t, &cases).unwrap();
    let mut field = small_field(24, 10);
    field.speed_m_s[7] = f64::NAN;
    let mut depth = wavy(24, 100.0, 30.0, 4.0);
    depth[10] = f64::NAN;
    let paths =
        [Series::new("Case I", t.clone(), depth.clone()), Series::new("Case III", t, depth)];
    figures::depth_path(d, &field, (f64::NAN, 150.0), &paths).unwrap();
    assert_no_temporaries(d);

    let all_nan = Series::new("nan", vec![f64::NAN; 3], vec![f64::NAN; 3]);
    assert!(matches!(
        figures::sensitivity(d, "the base design", 4e-4, &[all_nan]),
        Err(FigureError::Empty { .. })
    ));
}

#[test]
fn mismatched_lengths_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mismatch =
        |r: Result<(), FigureError>| matches!(r, Err(FigureError::LengthMismatch { .. }));
    let bad = Series::new("bad", vec![0.0, 1.0], vec![1.0]);
    assert!(mismatch(figures::sensitivity(d, "the base design", 4e-4, &[bad])));
    let t = hours(4);
    let r = figures::power_breakdown(d, &trace("Case I", &t, &[1.0; 4], &[1.0; 3], &[1.0; 4]));
    assert!(
        matches!(r, Err(FigureError::LengthMismatch { ref what, expected: 4, got: 3, .. }) if what == "hold_pump_kw")
    );
    let short = hourly_case("Case II", vec![4e-4; 3], vec![]);
    let r = figures::power_to_weight_hourly(d, &t, &[short]);
    assert!(
        matches!(r, Err(FigureError::LengthMismatch { ref what, expected: 4, got: 3, .. }) if what.contains("Case II"))
    );
    let short_speed = hourly_case("Case I", vec![4e-4; 4], vec![1.0; 5]);
    assert!(mismatch(figures::power_to_weight_hourly(d, &t, &[short_speed])));
    let r = figures::convergence(d, &[run("PSO", vec![1, 2], vec![0.1], vec![4e-4, 5e-4])]);
    assert!(
        matches!(r, Err(FigureError::LengthMismatch { ref what, .. }) if what.contains("wall_s") && what.contains("PSO"))
    );
    assert!(mismatch(figures::convergence(
        d,
        &[run("GA", vec![1], vec![0.1, 0.2], vec![4e-4, 5e-4])]
    )));
    let mut field = small_field(4, 3);
    field.speed_m_s.pop();
    assert!(mismatch(figures::depth_path(d, &field, (50.0, 150.0), &[])));
    let path = Series::new("Case I", hours(4), vec![60.0; 3]);
    assert!(mismatch(figures::depth_path(d, &small_field(4, 3), (50.0, 150.0), &[path])));
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0, "a failed figure writes nothing");
}

#[test]
fn values_too_far_apart_are_a_range_error() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Changes of P/m_t of -1e308% and +1e308%: finite, but not their span.
    let wide = Series::new("wide", vec![-10.0, 10.0], vec![-4e302, 4e302]);
    let r = figures::sensitivity(d, "the base design", 4e-4, &[wide]);
    assert!(matches!(r, Err(FigureError::Range { .. })), "{r:?}");
    let wide = [leaf((-1e308, 1e308), (1.0, 2.0), false)];
    let r = figures::certify(d, &search(vec![], wide.to_vec()));
    assert!(matches!(r, Err(FigureError::Range { .. })), "{r:?}");
    assert_eq!(std::fs::read_dir(d).unwrap().count(), 0);
}

#[test]
fn figures_overwrite_and_create_the_folder() {
    let dir = tempfile::tempdir().unwrap();
    let nested = dir.path().join("results").join("figures");
    figures::sensitivity(&nested, "the base design", BASE_KW_PER_KG, &sensitivity_series())
        .unwrap();
    figures::sensitivity(&nested, "the base design", BASE_KW_PER_KG, &sensitivity_series()[..1])
        .unwrap();
    let svg = assert_figure(&nested, "sensitivity", &["rotor diameter d (±10%)"]);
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
