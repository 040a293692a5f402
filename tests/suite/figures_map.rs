//! The sweep's map figure: both files written and whole (the SVG parses, the PNG decodes at the
//! SVG's size), its text inside the canvas and apart, the legend's counts, north up and true to
//! the ground's aspect, a diverging scale centred on 0 only for values of both signs, the other
//! shards' sites counted apart from the skipped, and every bad input an error, while a map of
//! all land or of one row still draws.
//!
//! `cargo test --test figures_map -- --ignored` writes the maps of the review cases (an 11 × 11
//! jet with shore and land, its diverging gain, a 50 × 50 grid) to `<temp dir>/octcd-map` to be
//! looked at.

use std::path::{Path, PathBuf};

use octcd::figures::{self, FigureError, MapLayer};
use resvg::tiny_skia::Pixmap;
use resvg::usvg;

const SKIP_LABELS: [&str; 4] = ["land", "too shallow for the band", "too many gaps", "not run"];

/// A sweep's grid: centres, values and skip reasons, row-major `[lat][lon]`.
#[derive(Debug, Clone)]
struct Grid {
    lats_deg: Vec<f64>,
    lons_deg: Vec<f64>,
    values: Vec<f64>,
    skipped: Vec<Option<usize>>,
    marked: Vec<(usize, usize)>,
}

impl Grid {
    fn layer<'a>(&'a self, stem: &'a str, quantity: &'a str, signed: bool) -> MapLayer<'a> {
        MapLayer {
            stem,
            title: "P/m_t of each site's optimal design",
            quantity,
            lats_deg: &self.lats_deg,
            lons_deg: &self.lons_deg,
            values: &self.values,
            skipped: &self.skipped,
            skip_labels: &SKIP_LABELS,
            other_shards: None,
            marked: &self.marked,
            signed,
        }
    }

    fn cols(&self) -> usize {
        self.lons_deg.len()
    }
}

/// `n` centres `step` apart around `centre`.
fn centres(centre: f64, step: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| centre + step * (i as f64 - (n as f64 - 1.0) / 2.0)).collect()
}

/// An `n × n` grid at `step_deg` around 26.09°N 79.80°W with the Florida Current's shape: P/m_t
/// (W/kg) high in a north-south band east of the middle, 0.3 away from it; the western
/// `shallow` columns too shallow for the band, the western `land` of them land; the five best
/// cells marked.
fn jet(n: usize, step_deg: f64, shallow: usize, land: usize) -> Grid {
    let lats_deg = centres(26.09, step_deg, n);
    let lons_deg = centres(-79.80, step_deg, n);
    let axis = -79.80 + 0.1 * step_deg * n as f64;
    let width = 0.25 * step_deg * n as f64;
    let mut values = Vec::with_capacity(n * n);
    let mut skipped = Vec::with_capacity(n * n);
    for (r, lat) in lats_deg.iter().enumerate() {
        for (c, lon) in lons_deg.iter().enumerate() {
            let core = (-((lon - axis) / width).powi(2)).exp();
            let north = 1.0 + 0.1 * (lat - 26.09) / (step_deg * n as f64);
            let skip = if c < land {
                Some(0)
            } else if c < shallow {
                Some(1)
            } else {
                None
            };
            skipped.push(skip);
            values.push(if skip.is_some() {
                f64::NAN
            } else {
                0.3 + 0.3 * core * north + 0.002 * ((r * 7 + c * 3) % 5) as f64
            });
        }
    }
    let mut order: Vec<usize> = (0..n * n).filter(|&i| skipped[i].is_none()).collect();
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let marked = order.iter().take(5).map(|&i| (i / n, i % n)).collect();
    Grid { lats_deg, lons_deg, values, skipped, marked }
}

/// The review case: 11 × 11 at 0.04°, the western 3 columns too shallow, 2 of them land.
fn review_case() -> Grid {
    jet(11, 0.04, 3, 2)
}

/// The gain of a second design over the review case's, W/kg: negative west of the jet.
fn gain(grid: &Grid) -> Grid {
    let mut gain = grid.clone();
    for (i, v) in gain.values.iter_mut().enumerate() {
        let c = (i % grid.cols()) as f64;
        *v = (*v - 0.3) * 0.2 * (c - 4.0);
    }
    gain.marked.truncate(3);
    gain
}

fn read_svg(dir: &Path, stem: &str) -> String {
    std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written")
}

/// Whether `svg` has a text element whose whole content is `text` (as plotters escapes it).
fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!(">\n{}\n</text>", text.replace('\'', "&apos;")))
}

/// The SVG parsed (as XML, then as SVG) with the embedded font, so its text has boxes.
fn parse(svg: &str) -> usvg::Tree {
    let mut fontdb = usvg::fontdb::Database::new();
    fontdb.load_font_data(dejavu::sans::regular().to_vec());
    fontdb.set_sans_serif_family("DejaVu Sans");
    let options = usvg::Options { fontdb: std::sync::Arc::new(fontdb), ..Default::default() };
    usvg::Tree::from_str(svg, &options).expect("the SVG parses")
}

/// A text element's content and its box on the canvas (x0, y0, x1, y1).
type TextBox = (String, (f32, f32, f32, f32));

/// Every text element's content and box.
fn text_boxes(tree: &usvg::Tree) -> Vec<TextBox> {
    fn walk(group: &usvg::Group, out: &mut Vec<TextBox>) {
        for node in group.children() {
            match node {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Text(t) => {
                    let text: String = t.chunks().iter().map(|c| c.text()).collect();
                    let b = t.abs_bounding_box();
                    out.push((text, (b.left(), b.top(), b.right(), b.bottom())));
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(tree.root(), &mut out);
    out
}

/// Both files are there and whole: the SVG parses, the PNG decodes at the SVG's size, no
/// temporary is left; the text is inside the canvas and no two texts overlap. Returns the SVG.
fn assert_readable_map(dir: &Path, stem: &str) -> String {
    let svg = read_svg(dir, stem);
    let tree = parse(&svg);
    let png = std::fs::read(dir.join(format!("{stem}.png"))).expect("PNG written");
    let image = Pixmap::decode_png(&png).expect("the PNG decodes");
    let size = tree.size();
    assert_eq!((image.width() as f32, image.height() as f32), (size.width(), size.height()));
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "temporary file {name} left behind");
    }
    let boxes = text_boxes(&tree);
    assert!(boxes.len() > 10, "{stem}: {} texts", boxes.len());
    for (text, (x0, y0, x1, y1)) in &boxes {
        assert!(
            *x0 >= 0.0 && *y0 >= 0.0 && *x1 <= size.width() && *y1 <= size.height(),
            "{stem}: {text:?} at ({x0}, {y0})-({x1}, {y1}) leaves the {size:?} canvas"
        );
    }
    for (i, (a, p)) in boxes.iter().enumerate() {
        for (b, q) in &boxes[i + 1..] {
            // One pixel of slack: neighbouring rows of a legend may touch.
            let apart =
                p.2 <= q.0 + 1.0 || q.2 <= p.0 + 1.0 || p.3 <= q.1 + 1.0 || q.3 <= p.1 + 1.0;
            assert!(apart, "{stem}: {a:?} {p:?} overlaps {b:?} {q:?}");
        }
    }
    svg
}

/// The `(x, y, width, height)` of every `<rect>` filled with `fill` (as plotters writes it).
fn rects(svg: &str, fill: &str) -> Vec<(f64, f64, f64, f64)> {
    svg.split("<rect")
        .skip(1)
        .filter(|r| r.split("/>").next().unwrap().contains(&format!("fill=\"{fill}\"")))
        .map(|r| {
            let attr = |name: &str| -> f64 {
                let at = r.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
                r[at..].split('"').next().unwrap().parse().unwrap()
            };
            (attr("x"), attr("y"), attr("width"), attr("height"))
        })
        .collect()
}

/// The land colour, as the SVG writes it.
const LAND: &str = "#BAA070";

#[test]
fn the_review_case_draws_its_legend_counts_marks_and_hemispheres() {
    let dir = tempfile::tempdir().unwrap();
    let grid = review_case();
    figures::map(dir.path(), &grid.layer("map_power_to_weight", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "map_power_to_weight");
    for text in [
        "P/m_t of each site's optimal design",
        "P/m_t (W/kg)",
        "longitude",
        "latitude",
        "land (22)",
        "too shallow for the band (11)",
        "11 × 11 cells (latitude × longitude) of 0.04° × 0.04°: 88 with a value, 0 without, 33 \
         skipped.",
        "26.10°N",
        "79.8°W",
    ] {
        assert!(has_text(&svg, text), "the map lacks {text:?}");
    }
    // Reasons no cell has, and "no value" when every computed cell has one, are left out.
    assert!(!svg.contains("too many gaps") && !svg.contains("not run"));
    assert!(!svg.contains("no value"));
    // The five marks, numbered, each listed with its place and value.
    for n in 1..=5 {
        assert_eq!(svg.matches(&format!(">\n{n}\n</text>")).count(), 2, "mark {n}: map, list");
    }
    let (r, c) = grid.marked[0];
    let best = grid.values[r * 11 + c];
    let listed = format!("{:.2}°N {:.2}°W: {best:.3}", grid.lats_deg[r], grid.lons_deg[c].abs());
    assert!(has_text(&svg, &listed), "the best site is listed as {listed:?}");
    // Runs of land along a row are one rectangle: 11 rows, and the legend's swatch.
    assert_eq!(rects(&svg, LAND).len(), 12);
}

#[test]
fn the_plot_is_true_to_the_ground_and_north_up() {
    // 10 × 10 cells of 0.1° at 60°N: a degree of longitude is half a degree of latitude.
    let n = 10;
    let grid = Grid {
        lats_deg: centres(60.0, 0.1, n),
        lons_deg: centres(5.0, 0.1, n),
        values: vec![f64::NAN; n * n],
        skipped: vec![Some(0); n * n],
        marked: vec![],
    };
    let dir = tempfile::tempdir().unwrap();
    figures::map(dir.path(), &grid.layer("ground", "x (m)", false)).unwrap();
    let svg = read_svg(dir.path(), "ground");
    let cells: Vec<_> = rects(&svg, LAND).into_iter().filter(|r| r.2 > 100.0).collect();
    assert_eq!(cells.len(), n, "one rectangle per row of land");
    let x0 = cells.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    let x1 = cells.iter().map(|r| r.0 + r.2).fold(0.0, f64::max);
    let y0 = cells.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let y1 = cells.iter().map(|r| r.1 + r.3).fold(0.0, f64::max);
    let aspect = (x1 - x0) / (y1 - y0);
    let ground = 60f64.to_radians().cos();
    assert!((aspect / ground - 1.0).abs() < 0.02, "aspect {aspect}, ground {ground}");
    // Rows touch: each row's top is the next one's bottom (no gaps between cells).
    let mut tops: Vec<(f64, f64)> = cells.iter().map(|r| (r.1, r.1 + r.3)).collect();
    tops.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(tops.windows(2).all(|w| w[0].1 == w[1].0), "rows touch: {tops:?}");
    assert!(has_text(&svg, "land (100)"));
    assert!(has_text(&svg, "no cell has a value"));
}

#[test]
fn descending_latitudes_draw_the_same_map() {
    let grid = review_case();
    let mut flipped = grid.clone();
    flipped.lats_deg.reverse();
    let rows: Vec<_> = grid.values.chunks(11).rev().flatten().copied().collect();
    flipped.values = rows;
    flipped.skipped = grid.skipped.chunks(11).rev().flatten().copied().collect();
    flipped.marked = grid.marked.iter().map(|&(r, c)| (10 - r, c)).collect();
    let dir = tempfile::tempdir().unwrap();
    figures::map(dir.path(), &grid.layer("up", "P/m_t (W/kg)", false)).unwrap();
    let up = read_svg(dir.path(), "up");
    figures::map(dir.path(), &flipped.layer("down", "P/m_t (W/kg)", false)).unwrap();
    let down = read_svg(dir.path(), "down");
    // The same cells in the same places; only the drawing order of the rows differs.
    let sorted = |svg: &str| {
        let mut v: Vec<String> = svg.split("<rect").map(str::to_string).collect();
        v.sort();
        v
    };
    assert_eq!(sorted(&up), sorted(&down));
}

#[test]
fn a_diverging_gain_is_centred_on_zero() {
    let dir = tempfile::tempdir().unwrap();
    let gain = gain(&review_case());
    figures::map(dir.path(), &gain.layer("map_gain", "gain of P/m_t (W/kg)", true)).unwrap();
    let svg = assert_readable_map(dir.path(), "map_gain");
    let magnitude =
        gain.values.iter().filter(|v| v.is_finite()).fold(0.0, |m: f64, v| m.max(v.abs()));
    assert!(magnitude > 0.05);
    // The column at c = 4 has a gain of 0: RdBu's white; the scale runs from -m to +m.
    let column_4 = rects(&svg, "#F7F7F7");
    assert!(!column_4.is_empty(), "the zero gain is white");
    for tick in ["-0.1", "0.0", "0.1"] {
        assert!(has_text(&svg, tick), "the bar has the tick {tick}: symmetric about 0");
    }
    assert!(has_text(&svg, "gain of P/m_t (W/kg)"));
}

/// Issue 30: the planning-gain map, every value ≥ 0, was drawn on a −100..100 diverging scale.
#[test]
fn a_signed_map_whose_values_are_all_at_least_zero_is_sequential_from_zero() {
    let dir = tempfile::tempdir().unwrap();
    let mut gain = review_case();
    for v in &mut gain.values {
        *v = 100.0 * (*v - 0.3);
    }
    let least = gain.values.iter().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
    assert!(least >= 0.0, "every gain is at least 0, the least {least}");
    figures::map(dir.path(), &gain.layer("map_planning_gain", "planning gain (%)", true)).unwrap();
    let svg = assert_readable_map(dir.path(), "map_planning_gain");
    assert!(has_text(&svg, "0"), "the bar starts at 0");
    assert!(!svg.contains(">\n-"), "no negative tick on a scale of gains ≥ 0");
    // None of RdBu's colours: the scale is viridis, not a diverging one.
    for rdbu in ["#F7F7F7", "#053061", "#67001F", "#D1E5F0", "#FDDBC7"] {
        assert!(rects(&svg, rdbu).is_empty(), "a cell or the bar is {rdbu}");
    }
}

/// Issue 30: a shard's map counted the other shards' sites as "skipped".
#[test]
fn a_shards_map_counts_the_other_shards_sites_apart_from_the_skipped() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    // The eastern three columns are another shard's: "not run" (reason 3) stands for them.
    for (i, (skip, v)) in grid.skipped.iter_mut().zip(&mut grid.values).enumerate() {
        if i % 11 >= 8 {
            (*skip, *v) = (Some(3), f64::NAN);
        }
    }
    grid.marked.retain(|&(_, c)| c < 8);
    let layer = MapLayer { other_shards: Some(3), ..grid.layer("shard", "P/m_t (W/kg)", false) };
    figures::map(dir.path(), &layer).unwrap();
    let svg = assert_readable_map(dir.path(), "shard");
    let notes = "11 × 11 cells (latitude × longitude) of 0.04° × 0.04°: 55 with a value, 0 \
                 without, 33 skipped, 33 not in this shard.";
    assert!(has_text(&svg, notes), "the notes say {notes:?}");
    // Each still in the legend with its own count and colour.
    assert!(has_text(&svg, "land (22)") && has_text(&svg, "too shallow for the band (11)"));
    assert!(has_text(&svg, "not run (33)"));
    // Without other shards the notes have no such count.
    figures::map(dir.path(), &grid.layer("whole", "P/m_t (W/kg)", false)).unwrap();
    let svg = read_svg(dir.path(), "whole");
    assert!(svg.contains("66 skipped.") && !svg.contains("not in this shard"));
    // A reason for the other shards past the labels is bad input.
    let past = MapLayer { other_shards: Some(4), ..grid.layer("past", "P/m_t (W/kg)", false) };
    assert!(matches!(figures::map(dir.path(), &past), Err(FigureError::Invalid { .. })));
}

#[test]
fn small_and_large_magnitudes_put_the_decade_in_the_unit() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    for v in &mut grid.values {
        *v *= 1e-3;
    }
    figures::map(dir.path(), &grid.layer("kw", "P/m_t (kW/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "kw");
    assert!(has_text(&svg, "P/m_t (10⁻⁴ kW/kg)"), "the decade is in the unit");
    let (r, c) = grid.marked[0];
    let best = format!("{:.2}×10⁻⁴", grid.values[r * 11 + c] * 1e4);
    assert!(svg.contains(&format!("°W: {best}\n</text>")), "the best site's value is {best}");
    for v in &mut grid.values {
        *v *= 1e9;
    }
    figures::map(dir.path(), &grid.layer("aep", "AEP (kWh)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "aep");
    assert!(has_text(&svg, "AEP (10⁵ kWh)"));
}

#[test]
fn cells_without_a_value_are_hatched_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    for i in [50, 51, 62] {
        grid.values[i] = f64::NAN;
    }
    grid.values[63] = f64::INFINITY;
    grid.skipped[120] = Some(3);
    figures::map(dir.path(), &grid.layer("holes", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "holes");
    assert!(has_text(&svg, "no value (4)"));
    assert!(has_text(&svg, "not run (1)"));
    assert!(svg.contains("stroke=\"#969696\""), "the hatch is drawn");
}

#[test]
fn a_map_of_all_land_still_draws_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    grid.skipped = vec![Some(0); 121];
    grid.values = vec![f64::NAN; 121];
    grid.marked.clear();
    figures::map(dir.path(), &grid.layer("land", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "land");
    assert!(has_text(&svg, "land (121)"));
    assert!(has_text(&svg, "no cell has a value"));
    assert!(has_text(
        &svg,
        "11 × 11 cells (latitude × longitude) of 0.04° × 0.04°: 0 with a \
                           value, 0 without, 121 skipped."
    ));
}

#[test]
fn one_row_one_column_and_one_cell_draw() {
    let dir = tempfile::tempdir().unwrap();
    let grid = review_case();
    let row = Grid {
        lats_deg: vec![26.09],
        lons_deg: grid.lons_deg.clone(),
        values: grid.values[55..66].to_vec(),
        skipped: grid.skipped[55..66].to_vec(),
        marked: vec![(0, 6)],
    };
    figures::map(dir.path(), &row.layer("row", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "row");
    assert!(has_text(&svg, "land (2)"));
    // The row is as high as the columns are wide; too wide for the canvas, so not to scale.
    assert!(has_text(
        &svg,
        "1 × 11 cells (latitude × longitude) of 0.04° × 0.04°: 8 with a value, 0 without, 3 \
         skipped."
    ));
    assert!(has_text(&svg, "Not to scale: the map is held at 4:1; on the ground it is 9.88:1."));
    let column = Grid {
        lats_deg: grid.lats_deg.clone(),
        lons_deg: vec![-79.76],
        values: (0..11).map(|r| grid.values[r * 11 + 6]).collect(),
        skipped: vec![None; 11],
        marked: vec![],
    };
    figures::map(dir.path(), &column.layer("column", "P/m_t (W/kg)", false)).unwrap();
    assert_readable_map(dir.path(), "column");
    let cell = Grid {
        lats_deg: vec![26.09],
        lons_deg: vec![-79.8],
        values: vec![0.5],
        skipped: vec![None],
        marked: vec![(0, 0)],
    };
    figures::map(dir.path(), &cell.layer("cell", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "cell");
    assert!(has_text(
        &svg,
        "1 × 1 cells (latitude × longitude): 1 with a value, 0 without, 0 skipped."
    ));
}

#[test]
fn constant_values_draw_on_a_padded_scale() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    for v in grid.values.iter_mut().filter(|v| v.is_finite()) {
        *v = 0.42;
    }
    figures::map(dir.path(), &grid.layer("flat", "P/m_t (W/kg)", false)).unwrap();
    let svg = assert_readable_map(dir.path(), "flat");
    assert!(has_text(&svg, "0.42") || has_text(&svg, "0.420"), "a tick at the value");
    let mut zero = review_case();
    for v in zero.values.iter_mut().filter(|v| v.is_finite()) {
        *v = 0.0;
    }
    figures::map(dir.path(), &zero.layer("zero", "gain (W/kg)", true)).unwrap();
    assert_readable_map(dir.path(), "zero");
}

#[test]
fn a_50_by_50_sweep_draws_readably_and_stays_small() {
    let dir = tempfile::tempdir().unwrap();
    let grid = jet(50, 0.04, 12, 8);
    figures::map(dir.path(), &grid.layer("big", "P/m_t (W/kg)", false)).unwrap();
    let svg = read_svg(dir.path(), "big");
    assert!(has_text(&svg, "land (400)") && has_text(&svg, "too shallow for the band (200)"));
    assert!(svg.len() < 1_000_000, "{} bytes", svg.len());
}

#[test]
fn outliers_are_clipped_and_said_so() {
    let dir = tempfile::tempdir().unwrap();
    let mut grid = review_case();
    let (first, second) = {
        let mut valued = (0..grid.values.len()).filter(|&i| grid.skipped[i].is_none());
        (valued.next().unwrap(), valued.next().unwrap())
    };
    grid.values[first] = -1e308;
    grid.values[second] = 1e308;
    figures::map(dir.path(), &grid.layer("outliers", "P/m_t (W/kg)", true)).unwrap();
    let svg = read_svg(dir.path(), "outliers");
    assert!(svg.contains("beyond are drawn in the end colours"), "the map says it clipped");
}

#[test]
fn bad_input_is_an_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let grid = review_case();
    let check = |layer: MapLayer<'_>, want: fn(&FigureError) -> bool| {
        let r = figures::map(dir.path(), &layer);
        assert!(r.as_ref().is_err_and(want), "{r:?}");
    };
    let quantity = "P/m_t (W/kg)";
    let base = grid.layer("bad", quantity, false);
    let length = |e: &FigureError| matches!(e, FigureError::LengthMismatch { .. });
    let invalid = |e: &FigureError| matches!(e, FigureError::Invalid { .. });
    let empty = |e: &FigureError| matches!(e, FigureError::Empty { .. });
    check(MapLayer { values: &grid.values[1..], ..base }, length);
    check(MapLayer { skipped: &grid.skipped[..120], ..base }, length);
    check(MapLayer { lats_deg: &[], values: &[], skipped: &[], marked: &[], ..base }, empty);
    check(MapLayer { lons_deg: &[], values: &[], skipped: &[], marked: &[], ..base }, empty);
    let mut lats = grid.lats_deg.clone();
    lats[4] = f64::NAN;
    check(MapLayer { lats_deg: &lats, ..base }, invalid);
    lats[4] = lats[3];
    check(MapLayer { lats_deg: &lats, ..base }, invalid);
    let mut lons = grid.lons_deg.clone();
    lons.swap(2, 3);
    check(MapLayer { lons_deg: &lons, ..base }, invalid);
    lons = grid.lons_deg.clone();
    lons[10] = f64::INFINITY;
    check(MapLayer { lons_deg: &lons, ..base }, invalid);
    let polar: Vec<f64> = (0..11).map(|i| 85.0 + i as f64).collect();
    check(MapLayer { lats_deg: &polar, ..base }, invalid);
    let mut skipped = grid.skipped.clone();
    skipped[7] = Some(SKIP_LABELS.len());
    check(MapLayer { skipped: &skipped, ..base }, invalid);
    check(MapLayer { marked: &[(11, 0)], ..base }, invalid);
    check(MapLayer { marked: &[(0, 11)], ..base }, invalid);
    for stem in ["", "../escape", "a/b", ".hidden"] {
        check(MapLayer { stem, ..base }, invalid);
    }
    // A span that is not finite: two values alone, no percentile to clip them at.
    let pair_lats = [26.0];
    let pair_lons = [-79.9, -79.8];
    let pair = MapLayer {
        lats_deg: &pair_lats,
        lons_deg: &pair_lons,
        values: &[-1e308, 1e308],
        skipped: &[None, None],
        marked: &[],
        ..base
    };
    check(pair, |e| matches!(e, FigureError::Range { .. }));
    let many_values = vec![0.5; 360_000];
    let many_skipped = vec![None; 360_000];
    let too_many = MapLayer {
        lats_deg: &centres(0.0, 0.01, 600),
        lons_deg: &centres(0.0, 0.01, 600),
        values: &many_values,
        skipped: &many_skipped,
        ..base
    };
    check(too_many, invalid);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "no file written");
}

/// Where the review maps are written for a look.
fn look_dir() -> PathBuf {
    std::env::temp_dir().join("octcd-map")
}

#[test]
#[ignore = "writes the review maps to <temp dir>/octcd-map to be looked at"]
fn write_the_review_maps_for_a_look() {
    let dir = look_dir();
    let grid = review_case();
    figures::map(&dir, &grid.layer("map_power_to_weight", "P/m_t (W/kg)", false)).unwrap();
    figures::map(&dir, &gain(&grid).layer("map_gain", "gain of P/m_t (W/kg)", true)).unwrap();
    let big = jet(50, 0.04, 12, 8);
    figures::map(&dir, &big.layer("map_50x50", "P/m_t (W/kg)", false)).unwrap();
    let mut small = review_case();
    for v in &mut small.values {
        *v *= 1e-3;
    }
    small.values[60] = f64::NAN;
    small.skipped[0] = Some(3);
    figures::map(&dir, &small.layer("map_kw_per_kg", "P/m_t (kW/kg)", false)).unwrap();
    let row = Grid {
        lats_deg: vec![26.09],
        lons_deg: grid.lons_deg.clone(),
        values: grid.values[55..66].to_vec(),
        skipped: grid.skipped[55..66].to_vec(),
        marked: vec![(0, 6)],
    };
    figures::map(&dir, &row.layer("map_row", "P/m_t (W/kg)", false)).unwrap();
    let land = Grid { skipped: vec![Some(0); 121], values: vec![f64::NAN; 121], ..grid.clone() };
    figures::map(&dir, &land.layer("map_all_land", "P/m_t (W/kg)", false)).unwrap();
    for stem in
        ["map_power_to_weight", "map_gain", "map_50x50", "map_kw_per_kg", "map_row", "map_all_land"]
    {
        assert_readable_map(&dir, stem);
        println!("{}", dir.join(format!("{stem}.png")).display());
    }
}
