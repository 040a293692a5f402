//! The map of a regional sweep: one quantity of every water column on its (lat, lon) grid, as
//! filled cells north up and true to the ground's aspect, with a colour bar, the skipped cells
//! in their own colours and counts, and numbered marks on chosen cells.

use std::ops::Range;
use std::path::Path;

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FigureError;
use super::data::{Extent, check_len, check_range};
use super::font::{FONT, ensure_plotters_font};
use super::heatmap::{cell_edges, viridis};
use super::render::{Area, DrawResult, write_pair};
use super::style::{
    AXIS, Decade, LEGEND_PX, NOTE_PX, TEXT, TEXT_LIGHT, TICK_PX, format_sig, house_mesh, notes,
    text_style, tick_formatter, tick_label, titled,
};

/// One quantity of a sweep on its (lat, lon) grid (docs: one cell per water column).
#[derive(Debug, Clone, Copy)]
pub struct MapLayer<'a> {
    /// File stem, e.g. `map_power_to_weight`.
    pub stem: &'a str,
    /// Title, e.g. `P/m_t of each site's optimal design`.
    pub title: &'a str,
    /// The quantity and unit for the colour bar, e.g. `P/m_t (W/kg)`.
    pub quantity: &'a str,
    /// Cell centres, degrees north; ascending or descending, equally spaced or not (>= 1).
    pub lats_deg: &'a [f64],
    /// Cell centres, degrees east (may be negative, e.g. -79.8); >= 1.
    pub lons_deg: &'a [f64],
    /// Row-major `[lat][lon]` values; NaN where there is none (skipped cells, or a cell whose
    /// quantity does not apply).
    pub values: &'a [f64],
    /// Row-major `[lat][lon]`: `Some(k)` when the cell was skipped for reason `skip_labels[k]`
    /// (its own colour and a legend entry with the count of such cells), `None` when computed.
    pub skipped: &'a [Option<usize>],
    /// The skip reasons' legend labels, e.g. `["land", "too shallow for the band", "too many gaps", "not run"]`.
    pub skip_labels: &'a [&'a str],
    /// Cells to mark (e.g. the five best sites), as (lat index, lon index), drawn as numbered
    /// markers 1, 2, ... in that order.
    pub marked: &'a [(usize, usize)],
    /// Colour scale: `false` viridis over the finite values' extent; `true` a diverging scale
    /// centred on 0 (for a gain that can be negative), symmetric about 0.
    pub diverging: bool,
}

/// The most cells a map draws: each is an SVG rectangle (runs of equal colour along a row are
/// merged), and beyond this the cells are narrower than the plot's pixels.
const MAP_MAX_CELLS: usize = 250_000;

/// Draws `layer` as a map and writes `<stem>.png` and `<stem>.svg` in `dir` (created if
/// missing), both only after both are complete.
///
/// Each cell is a filled rectangle whose edges lie halfway between its centre and its
/// neighbours' (the outer edges half a spacing out; a single row or column takes the other
/// axis' spacing, a single cell 0.1°), longitude across, latitude up (north up), and the plot's
/// width to height is the ground's: a degree of longitude is drawn cos(φ) of a degree of
/// latitude at the map's middle latitude φ, unless that ratio is beyond 4:1 either way, where
/// the plot is held at 4:1 and a note says so. The ticks are in degrees with their hemisphere
/// (`26.1°N`, `79.8°W`; longitudes past 180°E are named west).
///
/// Colours: a computed cell (`skipped[i] == None`) with a finite value is coloured on the
/// scale (viridis over the computed cells' finite values, padded when they are all equal; or,
/// with `diverging`, ColorBrewer's RdBu from blue for the most negative through white at 0 to
/// red, symmetric about 0); one with a non-finite value is hatched grey on white ("no value",
/// in the legend with its count when there is any). A skipped cell takes its reason's colour,
/// whatever its value: the first reason a land brown (put land first), the others greys and a
/// darker brown, each in the legend with its count ("land (412)"; reasons no cell has are
/// left out). The colour bar names `quantity`; for values below 0.01 or from 10⁴ in magnitude
/// its ticks are mantissas and the power of ten is put in the unit (`P/m_t (10⁻⁴ kW/kg)`, as
/// the other figures). With no finite value to colour there is no bar, and the map still
/// draws. The `marked` cells are white numbered circles; the legend lists the first ten with
/// their position and value.
///
/// Errors: no cell ([`FigureError::Empty`]); `values` or `skipped` not `lats × lons` long
/// ([`FigureError::LengthMismatch`]); a stem that is not a plain file name, centres that are
/// not finite and strictly ascending or descending, a latitude beyond ±90°, a skip reason
/// past `skip_labels`, a mark outside the grid, more than 250 000 cells
/// ([`FigureError::Invalid`]); values whose span is not finite ([`FigureError::Range`]).
pub fn map(dir: &Path, layer: &MapLayer<'_>) -> Result<(), FigureError> {
    let map = Map::new(layer)?;
    ensure_plotters_font()?;
    let layout = map.layout()?;
    write_figure(dir, layer.stem, &map, &layout)
}

/// The figure name in errors (the stem is the caller's and is not `'static`).
const FIG: &str = "map";

/// The plot's largest size, pixels; the ground's aspect decides which side is full.
const PLOT_MAX_PX: (u32, u32) = (860, 720);
/// The widest (and, inverted, the tallest) plot drawn true to the ground.
const MAX_ASPECT: f64 = 4.0;
/// The size of a single cell's side, degrees, when neither axis has a spacing.
const SINGLE_CELL_DEG: f64 = 0.1;
/// The figure's narrowest width, pixels, so a long title fits over a narrow map.
const MIN_FIGURE_W: u32 = 1000;
/// Space for the title strip and its margin above the body, pixels.
const TITLE_H: u32 = 60;
/// Left of the plot: the latitude labels and axis title, pixels.
const Y_AREA: u32 = 124;
/// Below the plot: the longitude labels and axis title, pixels.
const X_AREA: u32 = 66;
/// Between the plot and the colour bar, pixels.
const GAP_W: u32 = 48;
/// Outer margins, pixels.
const MARGIN: u32 = 18;
/// The colour bar's width and shortest height, pixels.
const BAR_W: u32 = 26;
const BAR_MIN_H: u32 = 220;
/// Between the colour bar and the legend below it, pixels.
const BAR_GAP_H: u32 = 36;
/// One legend row, pixels.
const ROW_H: u32 = 28;
/// The legend swatch's size, pixels.
const SWATCH: (u32, u32) = (30, 18);
/// How many marks the legend lists with their position and value.
const LISTED_MARKS: usize = 10;
/// The colour bar's gradient steps.
const BAR_STEPS: usize = 128;
/// Tick labels asked of the colour bar.
const BAR_LABELS: usize = 6;

/// The skip reasons' colours, by reason index (cycled): a land brown first, then greys and a
/// darker brown, all apart from viridis and RdBu and from the light "no value" hatch.
const SKIP_COLOURS: [RGBColor; 6] = [
    RGBColor(186, 160, 112),
    RGBColor(128, 128, 128),
    RGBColor(92, 74, 56),
    RGBColor(176, 176, 176),
    RGBColor(64, 64, 64),
    RGBColor(150, 130, 110),
];
/// The "no value" hatch: grey lines on white.
const NO_VALUE_FILL: RGBColor = RGBColor(255, 255, 255);
const NO_VALUE_HATCH: RGBColor = RGBColor(150, 150, 150);
/// The hatch lines' spacing along x, pixels.
const HATCH_PX: i32 = 7;

/// ColorBrewer's RdBu, 11 classes, from blue (most negative) to red (Brewer, colorbrewer2.org).
const RDBU: [(u8, u8, u8); 11] = [
    (0x05, 0x30, 0x61),
    (0x21, 0x66, 0xac),
    (0x43, 0x93, 0xc3),
    (0x92, 0xc5, 0xde),
    (0xd1, 0xe5, 0xf0),
    (0xf7, 0xf7, 0xf7),
    (0xfd, 0xdb, 0xc7),
    (0xf4, 0xa5, 0x82),
    (0xd6, 0x60, 0x4d),
    (0xb2, 0x18, 0x2b),
    (0x67, 0x00, 0x1f),
];

/// The table's colour at `t` in [0, 1] (clamped), linear between samples.
fn sample(table: &[(u8, u8, u8); 11], t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.5 };
    let s = t * (table.len() - 1) as f64;
    let i = (s.floor() as usize).min(table.len() - 2);
    let f = s - i as f64;
    let (a, b) = (table[i], table[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn skip_colour(reason: usize) -> RGBColor {
    SKIP_COLOURS[reason % SKIP_COLOURS.len()]
}

/// How one cell is filled.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fill {
    Colour(RGBColor),
    /// Computed, but without a finite value: hatched.
    NoValue,
}

/// The colour scale of the finite values.
#[derive(Debug, Clone, PartialEq)]
struct Scale {
    /// The values at the bar's two ends, in the layer's unit.
    range: Range<f64>,
    diverging: bool,
    /// The power of ten the bar's ticks are in.
    decade: Decade,
    /// Values beyond the range, drawn in its end colours ([`Scale::of`]'s outliers).
    clipped: usize,
}

/// The scale spans the values' 2nd to 98th percentiles when their full extent is more than
/// this many times wider: a few outliers (a gain over a near-zero power, say) would otherwise
/// wash every other cell into one colour.
const OUTLIER_SPAN: f64 = 4.0;
/// The percentiles of that clipped scale.
const CLIP_PERCENTILES: (f64, f64) = (0.02, 0.98);

impl Scale {
    /// The scale of `values` (finite ones; `None` without any): their extent, or their 2nd to
    /// 98th percentiles when outliers make the extent [`OUTLIER_SPAN`] times wider.
    fn of(
        values: impl Iterator<Item = f64>,
        diverging: bool,
    ) -> Result<Option<Scale>, FigureError> {
        let mut sorted: Vec<f64> = values.filter(|v| v.is_finite()).collect();
        sorted.sort_by(f64::total_cmp);
        let quantile = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
        let (mut extent, mut clipped) = (Extent::of(sorted.iter().copied()), 0);
        if sorted.len() >= 2 {
            let (lo, hi) = (quantile(CLIP_PERCENTILES.0), quantile(CLIP_PERCENTILES.1));
            let (first, last) = (sorted[0], sorted[sorted.len() - 1]);
            if hi > lo && last - first > OUTLIER_SPAN * (hi - lo) {
                extent = Extent::of([lo, hi]);
                clipped = sorted.iter().filter(|&&v| v < lo || v > hi).count();
            }
        }
        let Some(magnitude) = extent.magnitude() else { return Ok(None) };
        let range = if diverging {
            let m = if magnitude > 0.0 { magnitude } else { 1.0 };
            -m..m
        } else {
            extent.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?
        };
        check_range(FIG, "value", &range)?;
        let top = range.start.abs().max(range.end.abs());
        let decade =
            if (1e-2..1e4).contains(&top) { Decade { exponent: 0 } } else { Decade::of(Some(top)) };
        Ok(Some(Scale { range, diverging, decade, clipped }))
    }

    fn colour(&self, v: f64) -> RGBColor {
        let t = (v - self.range.start) / (self.range.end - self.range.start);
        if self.diverging { sample(&RDBU, t) } else { viridis(t) }
    }

    /// The bar's range in its tick unit (the mantissas of the decade).
    fn ticks_range(&self) -> Range<f64> {
        let f = self.decade.factor();
        self.range.start * f..self.range.end * f
    }

    /// The colour bar's title: `quantity` with the decade put in its unit's parentheses.
    fn title(&self, quantity: &str) -> String {
        if self.decade.exponent == 0 {
            return quantity.to_string();
        }
        match (quantity.strip_suffix(')'), quantity.rfind('(')) {
            (Some(head), Some(open)) if open < head.len() => {
                format!("{}({})", &head[..open], self.decade.unit(&head[open + 1..]))
            }
            _ => format!("{quantity} (×{})", self.decade.unit("").trim_end()),
        }
    }
}

/// `v` degrees with its hemisphere, `decimals` decimals: `26.09°N`, `79.80°W`, `0°`.
fn degrees(v: f64, decimals: usize, positive: char, negative: char) -> String {
    hemisphere(&format!("{:.decimals$}", v.abs()), v, positive, negative)
}

/// A longitude in (-180, 180]: 280°E is 80°W.
fn wrapped_lon(lon_deg: f64) -> f64 {
    if lon_deg > -180.0 && lon_deg <= 180.0 {
        return lon_deg; // as given, without the rounding of a round trip
    }
    let w = lon_deg.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// The fewest decimals (at most 4) that write every centre exactly: 26.09 needs 2.
fn coordinate_decimals(centres: &[f64]) -> usize {
    let exact = |d: usize| {
        centres.iter().all(|c| {
            let shown: f64 = format!("{c:.d$}").parse().unwrap_or(f64::NAN);
            (shown - c).abs() <= 1e-7
        })
    };
    (0..=4).find(|&d| exact(d)).unwrap_or(4)
}

/// The spacings between consecutive centres, absolute, degrees.
fn spacings(centres: &[f64]) -> Vec<f64> {
    centres.windows(2).map(|w| (w[1] - w[0]).abs()).collect()
}

/// The spacing if every step is the same (to 1e-6 of it), for the note.
fn uniform_spacing(centres: &[f64]) -> Option<f64> {
    let s = spacings(centres);
    let first = *s.first()?;
    s.iter().all(|d| (d - first).abs() <= 1e-6 * first).then_some(first)
}

/// The cells' edges along one axis, in the centres' order: halfway between centres, the outer
/// ones half a spacing out; a single centre is `single_deg` wide.
fn edges(centres: &[f64], single_deg: f64) -> Vec<f64> {
    if centres.len() == 1 {
        let c = centres[0];
        vec![c - single_deg / 2.0, c + single_deg / 2.0]
    } else {
        cell_edges(centres)
    }
}

/// The width of a lone row or column: the other axis' smallest spacing, else a fixed size.
fn single_width(other: &[f64]) -> f64 {
    spacings(other)
        .into_iter()
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))))
        .unwrap_or(SINGLE_CELL_DEG)
}

/// A grid axis is finite and strictly ascending or strictly descending.
fn check_axis(name: &str, centres: &[f64]) -> Result<(), FigureError> {
    let finite = centres.iter().all(|c| c.is_finite());
    let up = centres.windows(2).all(|w| w[1] > w[0]);
    let down = centres.windows(2).all(|w| w[1] < w[0]);
    if finite && (up || down) {
        Ok(())
    } else {
        Err(FigureError::Invalid {
            figure: FIG,
            message: format!("the {name} must be finite and strictly ascending or descending"),
        })
    }
}

/// A stem names a file in `dir`, nothing more: letters, digits, `_`, `-`, `.`, not leading `.`.
fn check_stem(stem: &str) -> Result<(), FigureError> {
    let plain = stem.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
    if !stem.is_empty() && plain && !stem.starts_with('.') {
        Ok(())
    } else {
        Err(FigureError::Invalid {
            figure: FIG,
            message: format!(
                "the stem {stem:?} must be a plain file name (letters, digits, '_', '-', '.')"
            ),
        })
    }
}

/// The layer checked and prepared for drawing.
struct Map<'a> {
    layer: &'a MapLayer<'a>,
    /// Each row's (lat) and column's (lon) edges, `n + 1` of them, in the centres' order.
    lat_edges: Vec<f64>,
    lon_edges: Vec<f64>,
    /// The plotted extent, ascending.
    lat_range: Range<f64>,
    lon_range: Range<f64>,
    /// Ground width over height of the map (before clamping to [`MAX_ASPECT`]).
    ground_aspect: f64,
    scale: Option<Scale>,
    /// Cells per skip reason.
    skip_counts: Vec<usize>,
    /// Computed cells without a finite value.
    no_value: usize,
    /// Computed cells with a finite value.
    valued: usize,
    /// Decimals of the coordinates in the marks' list.
    lat_decimals: usize,
    lon_decimals: usize,
}

impl<'a> Map<'a> {
    fn new(layer: &'a MapLayer<'a>) -> Result<Map<'a>, FigureError> {
        check_stem(layer.stem)?;
        let (rows, cols) = (layer.lats_deg.len(), layer.lons_deg.len());
        if rows == 0 || cols == 0 {
            return Err(FigureError::Empty { figure: FIG });
        }
        let cells = rows.checked_mul(cols).filter(|&n| n <= MAP_MAX_CELLS).ok_or_else(|| {
            FigureError::Invalid {
                figure: FIG,
                message: format!(
                    "{rows} × {cols} cells are more than the {MAP_MAX_CELLS} a map draws"
                ),
            }
        })?;
        check_axis("latitudes", layer.lats_deg)?;
        check_axis("longitudes", layer.lons_deg)?;
        if layer.lats_deg.iter().any(|l| l.abs() > 90.0) {
            return Err(FigureError::Invalid {
                figure: FIG,
                message: "a latitude is beyond ±90°".into(),
            });
        }
        let stem = layer.stem;
        check_len(FIG, || format!("the values of `{stem}`"), cells, layer.values.len())?;
        check_len(FIG, || format!("the skip reasons of `{stem}`"), cells, layer.skipped.len())?;
        let mut skip_counts = vec![0; layer.skip_labels.len()];
        let (mut no_value, mut valued) = (0, 0);
        for (i, (skip, v)) in layer.skipped.iter().zip(layer.values).enumerate() {
            match skip {
                Some(k) => match skip_counts.get_mut(*k) {
                    Some(count) => *count += 1,
                    None => {
                        return Err(FigureError::Invalid {
                            figure: FIG,
                            message: format!(
                                "cell ({}, {}) is skipped for reason {k}, but there are {} \
                                 skip labels",
                                i / cols,
                                i % cols,
                                layer.skip_labels.len()
                            ),
                        });
                    }
                },
                None if v.is_finite() => valued += 1,
                None => no_value += 1,
            }
        }
        if let Some(&(r, c)) = layer.marked.iter().find(|&&(r, c)| r >= rows || c >= cols) {
            return Err(FigureError::Invalid {
                figure: FIG,
                message: format!("the mark ({r}, {c}) is outside the {rows} × {cols} grid"),
            });
        }
        let computed = layer.skipped.iter().zip(layer.values).filter(|(s, _)| s.is_none());
        let scale = Scale::of(computed.map(|(_, v)| *v), layer.diverging)?;

        let mut lat_edges = edges(layer.lats_deg, single_width(layer.lons_deg));
        for e in &mut lat_edges {
            *e = e.clamp(-90.0, 90.0);
        }
        let lon_edges = edges(layer.lons_deg, single_width(layer.lats_deg));
        let span = |e: &[f64]| {
            let (a, b) = (e[0], e[e.len() - 1]);
            a.min(b)..a.max(b)
        };
        let (lat_range, lon_range) = (span(&lat_edges), span(&lon_edges));
        check_range(FIG, "latitude", &lat_range)?;
        check_range(FIG, "longitude", &lon_range)?;
        let mid_lat = (lat_range.start + lat_range.end) / 2.0;
        let ground_aspect = (lon_range.end - lon_range.start) * mid_lat.to_radians().cos()
            / (lat_range.end - lat_range.start);
        Ok(Map {
            layer,
            lat_edges,
            lon_edges,
            lat_range,
            lon_range,
            ground_aspect,
            scale,
            skip_counts,
            no_value,
            valued,
            lat_decimals: coordinate_decimals(layer.lats_deg),
            lon_decimals: coordinate_decimals(
                &layer.lons_deg.iter().map(|l| wrapped_lon(*l)).collect::<Vec<_>>(),
            ),
        })
    }

    fn rows(&self) -> usize {
        self.layer.lats_deg.len()
    }

    fn cols(&self) -> usize {
        self.layer.lons_deg.len()
    }

    fn fill(&self, row: usize, col: usize) -> Fill {
        let i = row * self.cols() + col;
        match (self.layer.skipped[i], &self.scale) {
            (Some(k), _) => Fill::Colour(skip_colour(k)),
            (None, Some(scale)) if self.layer.values[i].is_finite() => {
                Fill::Colour(scale.colour(self.layer.values[i]))
            }
            (None, _) => Fill::NoValue,
        }
    }

    /// The plot's width over height: the ground's, held within [`MAX_ASPECT`].
    fn aspect(&self) -> f64 {
        self.ground_aspect.clamp(1.0 / MAX_ASPECT, MAX_ASPECT)
    }

    fn lat_text(&self, lat: f64) -> String {
        degrees(lat, self.lat_decimals, 'N', 'S')
    }

    fn lon_text(&self, lon: f64) -> String {
        degrees(wrapped_lon(lon), self.lon_decimals, 'E', 'W')
    }

    fn notes(&self) -> Vec<String> {
        let (rows, cols) = (self.rows(), self.cols());
        let skipped: usize = self.skip_counts.iter().sum();
        // A lone row or column is as wide as the other axis' spacing (see `single_width`).
        let step = |own: &[f64], other: &[f64]| match own.len() {
            1 if other.len() > 1 => Some(single_width(other)),
            _ => uniform_spacing(own),
        };
        let spacing = match (
            step(self.layer.lats_deg, self.layer.lons_deg),
            step(self.layer.lons_deg, self.layer.lats_deg),
        ) {
            (Some(a), Some(b)) => format!(" of {}° × {}°", tick_label(&a), tick_label(&b)),
            _ if rows * cols == 1 => String::new(),
            _ => ", unevenly spaced".to_string(),
        };
        let mut lines = vec![format!(
            "{rows} × {cols} cells (latitude × longitude){spacing}: {} with a value, {} without, \
             {skipped} skipped.",
            self.valued, self.no_value
        )];
        if let Some(scale) = self.scale.as_ref().filter(|s| s.clipped > 0) {
            lines.push(format!(
                "Colours span the values' 2nd to 98th percentiles: {} beyond are drawn in the \
                 end colours.",
                scale.clipped
            ));
        }
        if self.aspect() != self.ground_aspect {
            lines.push(format!(
                "Not to scale: the map is held at {MAX_ASPECT}:1; on the ground it is {}:1.",
                format_sig(self.ground_aspect.max(1.0 / self.ground_aspect), 3)
            ));
        }
        lines
    }

    /// The legend below the colour bar: the skip reasons and "no value" with their counts.
    fn legend(&self) -> Vec<(String, Fill)> {
        let mut entries: Vec<(String, Fill)> = self
            .skip_counts
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(k, n)| {
                (format!("{} ({n})", self.layer.skip_labels[k]), Fill::Colour(skip_colour(k)))
            })
            .collect();
        if self.no_value > 0 {
            entries.push((format!("no value ({})", self.no_value), Fill::NoValue));
        }
        entries
    }

    /// The marks' list rows: "26.09°N 79.76°W: 0.581".
    fn mark_rows(&self) -> Vec<String> {
        let cols = self.cols();
        let mut rows: Vec<String> = self
            .layer
            .marked
            .iter()
            .take(LISTED_MARKS)
            .map(|&(r, c)| {
                let i = r * cols + c;
                let what = match self.layer.skipped[i] {
                    Some(k) => self.layer.skip_labels[k].to_string(),
                    None if self.layer.values[i].is_finite() => {
                        self.value_text(self.layer.values[i])
                    }
                    None => "no value".to_string(),
                };
                format!(
                    "{} {}: {what}",
                    self.lat_text(self.layer.lats_deg[r]),
                    self.lon_text(self.layer.lons_deg[c])
                )
            })
            .collect();
        let more = self.layer.marked.len().saturating_sub(LISTED_MARKS);
        if more > 0 {
            rows.push(format!("and {more} more marked"));
        }
        rows
    }

    /// The colour bar's tick labels (in its tick unit), as plotters will place them.
    fn bar_tick_labels(&self) -> Vec<String> {
        let Some(scale) = &self.scale else { return Vec::new() };
        let range = scale.ticks_range();
        let format = tick_formatter(&range, BAR_LABELS);
        RangedCoordf64::from(range).key_points(BAR_LABELS).iter().map(format).collect()
    }

    /// Sizes and positions, from the aspect and the measured legend text.
    fn layout(&self) -> Result<Layout, FigureError> {
        let measure = |text: &str, px: u32| -> Result<u32, FigureError> {
            (FONT, px)
                .into_font()
                .box_size(text)
                .map(|(w, _)| w)
                .map_err(|e| FigureError::Draw { figure: FIG, message: e.to_string() })
        };
        let aspect = self.aspect();
        let (max_w, max_h) = (f64::from(PLOT_MAX_PX.0), f64::from(PLOT_MAX_PX.1));
        let plot =
            if aspect >= max_w / max_h { (max_w, max_w / aspect) } else { (max_h * aspect, max_h) };
        let plot = (plot.0.round().max(1.0) as u32, plot.1.round().max(1.0) as u32);

        let mut tick_w = 0;
        for label in self.bar_tick_labels() {
            tick_w = tick_w.max(measure(&label, TICK_PX)?);
        }
        let bar_title = self.bar_title();
        let bar_col_w = 14 + BAR_W + 8 + tick_w + 14 + super::style::AXIS_TITLE_PX + 16;
        let mut legend_w = 0;
        for (label, _) in self.legend() {
            legend_w = legend_w.max(SWATCH.0 + 10 + measure(&label, LEGEND_PX)?);
        }
        let mark_rows = self.mark_rows();
        for row in &mark_rows {
            legend_w = legend_w.max(SWATCH.0 + 10 + measure(row, LEGEND_PX)?);
        }
        // Without a value the bar's place says so, in a note naming the quantity.
        let no_bar_w = 14 + measure(&format!("{}:", self.layer.quantity), NOTE_PX)?;
        let right_w = bar_col_w.max(legend_w).max(no_bar_w) + 8;
        let legend_rows = self.legend().len() as u32;
        let mark_rows = mark_rows.len() as u32;
        let below_h = if legend_rows + mark_rows > 0 {
            BAR_GAP_H + ROW_H * (legend_rows + mark_rows)
        } else {
            0
        };
        let bar_title_w = measure(&bar_title, super::style::AXIS_TITLE_PX)?;
        let bar_min = BAR_MIN_H.max(bar_title_w + 40);
        let bar_h = plot.1.saturating_sub(below_h).max(bar_min);
        let body_h = (plot.1 + X_AREA).max(bar_h + below_h + 12);
        let content_w = Y_AREA + plot.0 + GAP_W + right_w;
        let title_w = measure(self.layer.title, super::style::TITLE_PX)? + 2 * MARGIN;
        let mut note_w = 0;
        for line in self.notes() {
            note_w = note_w.max(measure(&line, NOTE_PX)? + 2 * MARGIN);
        }
        let width = (content_w + 2 * MARGIN).max(MIN_FIGURE_W).max(title_w).max(note_w);
        let notes_h = (NOTE_PX + 8) * self.notes().len() as u32 + 4;
        let height = TITLE_H + notes_h + body_h + MARGIN;
        Ok(Layout { size: (width, height), plot, left: (width - content_w) / 2, bar_col_w, bar_h })
    }

    /// A value in the colour bar's decade: `0.581`, `6.19×10⁻⁴`.
    fn value_text(&self, v: f64) -> String {
        match &self.scale {
            Some(scale) if scale.decade.exponent != 0 => format!(
                "{}×{}",
                format_sig(v * scale.decade.factor(), 3),
                scale.decade.unit("").trim_end()
            ),
            _ => format_sig(v, 3),
        }
    }

    fn bar_title(&self) -> String {
        match &self.scale {
            Some(scale) => scale.title(self.layer.quantity),
            None => self.layer.quantity.to_string(),
        }
    }
}

/// The figure's pixel layout (see [`Map::layout`]).
#[derive(Debug, Clone, Copy)]
struct Layout {
    size: (u32, u32),
    /// The plot's cells area, pixels.
    plot: (u32, u32),
    /// The content's left edge (the latitude labels' area), pixels.
    left: u32,
    /// The colour bar's width with its ticks and title, pixels.
    bar_col_w: u32,
    /// The colour bar's strip height, pixels.
    bar_h: u32,
}

/// Draws the map once as SVG, then renders and writes both files as `render::render` does
/// (a map's stem is the caller's, not a figure's constant).
fn write_figure(dir: &Path, stem: &str, map: &Map<'_>, layout: &Layout) -> Result<(), FigureError> {
    let draw_error =
        |e: &dyn std::fmt::Display| FigureError::Draw { figure: FIG, message: e.to_string() };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, layout.size).into_drawing_area();
        map.draw(&root, layout).map_err(|e| draw_error(&e))?;
        root.present().map_err(|e| draw_error(&e))?;
    }
    write_pair(dir, FIG, stem, &svg, layout.size)
}

impl Map<'_> {
    fn draw(&self, root: &Area<'_>, layout: &Layout) -> DrawResult<()> {
        let body = titled(root, self.layer.title)?;
        let body = notes(&body, &self.notes())?;
        let top = body.get_base_pixel().1 + 8;
        let left = layout.left as i32;
        let (plot_w, plot_h) = layout.plot;
        let chart_area = root.clone().shrink((left, top), (Y_AREA + plot_w, plot_h + X_AREA));
        let mut chart = ChartBuilder::on(&chart_area)
            .x_label_area_size(X_AREA)
            .y_label_area_size(Y_AREA)
            .build_cartesian_2d(self.lon_range.clone(), self.lat_range.clone())?;
        let x_labels = (plot_w / 120).clamp(2, 10) as usize;
        let y_labels = (plot_h / 70).clamp(2, 10) as usize;
        let (fx, fy) =
            (tick_formatter(&self.lon_range, x_labels), tick_formatter(&self.lat_range, y_labels));
        let lon_label = |v: &f64| {
            let w = wrapped_lon(*v);
            let shown = fx(&w.abs());
            hemisphere(&shown, w, 'E', 'W')
        };
        let lat_label = |v: &f64| hemisphere(&fy(&v.abs()), *v, 'N', 'S');
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .x_labels(x_labels)
            .y_labels(y_labels)
            .x_desc("longitude")
            .y_desc("latitude")
            .x_label_formatter(&lon_label)
            .y_label_formatter(&lat_label)
            .draw()?;

        self.draw_cells(root, &chart)?;
        let plot = chart.plotting_area();
        let (px, py) = plot.get_base_pixel();
        let (pw, ph) = plot.dim_in_pixel();
        root.draw(&Rectangle::new(
            [(px, py), (px + pw as i32 - 1, py + ph as i32 - 1)],
            AXIS.stroke_width(1),
        ))?;
        for (n, &(r, c)) in self.layer.marked.iter().enumerate() {
            let at = chart.backend_coord(&(self.layer.lons_deg[c], self.layer.lats_deg[r]));
            numbered_circle(root, at, n + 1)?;
        }

        let right = left + (Y_AREA + plot_w + GAP_W) as i32;
        self.draw_bar(root, (right, top), layout)?;
        // Without a bar, the legend takes the place under the bar's note.
        let legend_top = match self.scale {
            Some(_) => top + (layout.bar_h + BAR_GAP_H) as i32,
            None => top + BAR_GAP_H as i32 + 2 * ROW_H as i32,
        };
        self.draw_legend(root, (right, legend_top))?;
        Ok(())
    }

    /// The cells, as one rectangle per run of equal fill along a row, then the hatch of the
    /// cells without a value.
    fn draw_cells(
        &self,
        root: &Area<'_>,
        chart: &ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ) -> DrawResult<()> {
        let px = |lon: f64, lat: f64| chart.backend_coord(&(lon, lat));
        for row in 0..self.rows() {
            let (lat_a, lat_b) = (self.lat_edges[row], self.lat_edges[row + 1]);
            let mut col = 0;
            while col < self.cols() {
                let fill = self.fill(row, col);
                let mut end = col + 1;
                while end < self.cols() && self.fill(row, end) == fill {
                    end += 1;
                }
                let (a, b) = (px(self.lon_edges[col], lat_a), px(self.lon_edges[end], lat_b));
                let (x0, x1, y0, y1) = (a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1));
                match fill {
                    Fill::Colour(c) => {
                        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], c.filled()))?;
                    }
                    Fill::NoValue => {
                        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], NO_VALUE_FILL.filled()))?;
                        hatch(root, (x0, y0), (x1, y1))?;
                    }
                }
                col = end;
            }
        }
        Ok(())
    }

    /// The colour bar at `(x, y)` (figure pixels), [`Layout::bar_h`] high, or a note that
    /// nothing has a value.
    fn draw_bar(&self, root: &Area<'_>, (x, y): (i32, i32), layout: &Layout) -> DrawResult<()> {
        let Some(scale) = &self.scale else {
            let style =
                (FONT, NOTE_PX).into_font().color(&TEXT_LIGHT).pos(Pos::new(HPos::Left, VPos::Top));
            root.draw(&Text::new(
                format!("{}:", self.layer.quantity),
                (x + 14, y + 4),
                style.clone(),
            ))?;
            root.draw(&Text::new("no cell has a value".to_string(), (x + 14, y + 26), style))?;
            return Ok(());
        };
        let strip = root.clone().shrink((x, y), (layout.bar_col_w, layout.bar_h));
        let range = scale.ticks_range();
        let label_w = layout.bar_col_w.saturating_sub(14 + BAR_W);
        let mut bar = ChartBuilder::on(&strip)
            .margin_left(14)
            .margin_top(10)
            .margin_bottom(10)
            .right_y_label_area_size(label_w)
            .build_cartesian_2d(0.0..1.0, range.clone())?;
        let (lo, hi) = (range.start, range.end);
        let factor = scale.decade.factor();
        bar.draw_series((0..BAR_STEPS).map(|i| {
            let a = lo + (hi - lo) * i as f64 / BAR_STEPS as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / BAR_STEPS as f64;
            Rectangle::new([(0.0, a), (1.0, b)], scale.colour((a + b) / 2.0 / factor).filled())
        }))?;
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            AXIS.stroke_width(1),
        )))?;
        let format = tick_formatter(&range, BAR_LABELS);
        let mut mesh = bar.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .disable_x_axis()
            .x_labels(0)
            .y_labels(BAR_LABELS)
            .y_desc(self.bar_title())
            .y_label_formatter(&format)
            .draw()?;
        Ok(())
    }

    /// The legend column at `(x, y)`: skip reasons, "no value", then the marks' list.
    fn draw_legend(&self, root: &Area<'_>, (x, y): (i32, i32)) -> DrawResult<()> {
        let style = text_style(LEGEND_PX).pos(Pos::new(HPos::Left, VPos::Center));
        let (sw, sh) = (SWATCH.0 as i32, SWATCH.1 as i32);
        let mut row_y = y + ROW_H as i32 / 2;
        let x = x + 14;
        for (label, fill) in self.legend() {
            let corners = [(x, row_y - sh / 2), (x + sw, row_y + sh / 2)];
            match fill {
                Fill::Colour(c) => root.draw(&Rectangle::new(corners, c.filled()))?,
                Fill::NoValue => {
                    root.draw(&Rectangle::new(corners, NO_VALUE_FILL.filled()))?;
                    hatch(root, corners[0], corners[1])?;
                }
            }
            root.draw(&Rectangle::new(corners, AXIS.stroke_width(1)))?;
            root.draw(&Text::new(label, (x + sw + 10, row_y), style.clone()))?;
            row_y += ROW_H as i32;
        }
        for (n, row) in self.mark_rows().into_iter().enumerate() {
            if n < LISTED_MARKS.min(self.layer.marked.len()) {
                numbered_circle(root, (x + sw / 2, row_y), n + 1)?;
            }
            root.draw(&Text::new(row, (x + sw + 10, row_y), style.clone()))?;
            row_y += ROW_H as i32;
        }
        Ok(())
    }
}

/// `shown` (a magnitude) with the hemisphere of `v`'s sign; none at 0.
fn hemisphere(shown: &str, v: f64, positive: char, negative: char) -> String {
    let zero = shown.chars().all(|c| c == '0' || c == '.');
    match () {
        _ if zero => format!("{shown}°"),
        _ if v > 0.0 => format!("{shown}°{positive}"),
        _ => format!("{shown}°{negative}"),
    }
}

/// Diagonal hatch lines (rising to the right) inside the pixel rectangle `a`–`b`, on a grid
/// common to all cells so that neighbouring cells' lines meet.
fn hatch(root: &Area<'_>, a: (i32, i32), b: (i32, i32)) -> DrawResult<()> {
    for line in hatch_lines(a, b) {
        root.draw(&PathElement::new(line.to_vec(), NO_VALUE_HATCH.stroke_width(1)))?;
    }
    Ok(())
}

/// The hatch's lines `x + y = s`, `s` a multiple of [`HATCH_PX`], clipped to the rectangle.
fn hatch_lines(a: (i32, i32), b: (i32, i32)) -> Vec<[(i32, i32); 2]> {
    let (x0, x1, y0, y1) = (a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1));
    let mut lines = Vec::new();
    let mut s = (x0 + y0).div_euclid(HATCH_PX) * HATCH_PX + HATCH_PX;
    while s < x1 + y1 {
        let (xa, xb) = ((s - y1).max(x0), (s - y0).min(x1));
        if xb > xa {
            lines.push([(xa, s - xa), (xb, s - xb)]);
        }
        s += HATCH_PX;
    }
    lines
}

/// A white circle with a black rim and the number `n`, at `at` (figure pixels): readable over
/// any colour.
fn numbered_circle(root: &Area<'_>, at: (i32, i32), n: usize) -> DrawResult<()> {
    let label = n.to_string();
    let radius = if label.len() < 2 { 10 } else { 13 };
    root.draw(&Circle::new(at, radius, WHITE.filled()))?;
    root.draw(&Circle::new(at, radius, BLACK.stroke_width(2)))?;
    let style = (FONT, 15).into_font().color(&TEXT).pos(Pos::new(HPos::Center, VPos::Center));
    root.draw(&Text::new(label, at, style))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degrees_name_their_hemisphere() {
        assert_eq!(degrees(26.09, 2, 'N', 'S'), "26.09°N");
        assert_eq!(degrees(-79.8, 1, 'E', 'W'), "79.8°W");
        assert_eq!(degrees(0.0, 1, 'E', 'W'), "0.0°");
        assert_eq!(degrees(-0.001, 1, 'N', 'S'), "0.0°");
        assert_eq!(wrapped_lon(280.2), 280.2 - 360.0);
        assert_eq!(wrapped_lon(-79.8), -79.8);
        assert_eq!(wrapped_lon(180.0), 180.0);
        assert_eq!(wrapped_lon(-180.0), 180.0);
        assert_eq!(wrapped_lon(-540.5), 179.5);
        assert_eq!(hemisphere("79.8", -79.8, 'E', 'W'), "79.8°W");
    }

    #[test]
    fn edges_lie_halfway_and_half_a_spacing_out() {
        assert_eq!(edges(&[1.0, 2.0, 4.0], 0.1), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(edges(&[4.0, 2.0], 0.1), vec![5.0, 3.0, 1.0]);
        assert_eq!(edges(&[26.0], 0.04), vec![25.98, 26.02]);
        assert_eq!(single_width(&[1.0, 1.5, 1.75]), 0.25);
        assert_eq!(single_width(&[3.0]), SINGLE_CELL_DEG);
    }

    #[test]
    fn coordinates_keep_the_decimals_they_need() {
        assert_eq!(coordinate_decimals(&[25.89, 25.93, 26.1]), 2);
        assert_eq!(coordinate_decimals(&[-80.0, -79.5]), 1);
        assert_eq!(coordinate_decimals(&[1.0 / 3.0]), 4);
        assert_eq!(uniform_spacing(&[26.0, 26.04, 26.08]), Some(26.04 - 26.0));
        assert_eq!(uniform_spacing(&[26.0, 26.04, 26.1]), None);
    }

    #[test]
    fn a_few_outliers_do_not_wash_out_the_scale() {
        let mut values: Vec<f64> = (0..100).map(f64::from).collect();
        let plain = Scale::of(values.iter().copied(), false).unwrap().unwrap();
        assert_eq!((plain.range.clone(), plain.clipped), (0.0..99.0, 0));
        values.push(5000.0);
        let clipped = Scale::of(values.iter().copied(), false).unwrap().unwrap();
        assert_eq!((clipped.range.clone(), clipped.clipped), (2.0..98.0, 4));
        let diverging = Scale::of(values.iter().copied(), true).unwrap().unwrap();
        assert_eq!(diverging.range, -98.0..98.0);
        // Three values: no percentile to clip at.
        let few = Scale::of([0.0, 1.0, 1000.0].into_iter(), false).unwrap().unwrap();
        assert_eq!((few.range.clone(), few.clipped), (0.0..1000.0, 0));
    }

    #[test]
    fn the_scale_puts_small_and_large_decades_in_the_unit() {
        let small = Scale::of([4e-4, 5.5e-4].into_iter(), false).unwrap().unwrap();
        assert_eq!(small.decade.exponent, -4);
        assert_eq!(small.title("P/m_t (kW/kg)"), "P/m_t (10⁻⁴ kW/kg)");
        assert_eq!(small.title("gain"), "gain (×10⁻⁴)");
        let large = Scale::of([1.5e5, 2e5].into_iter(), false).unwrap().unwrap();
        assert_eq!(large.title("AEP (kWh)"), "AEP (10⁵ kWh)");
        let plain = Scale::of([0.3, 0.6, f64::NAN].into_iter(), false).unwrap().unwrap();
        assert_eq!(
            (plain.range.clone(), plain.title("P/m_t (W/kg)").as_str()),
            (0.3..0.6, "P/m_t (W/kg)")
        );
        let diverging = Scale::of([-0.2, 0.5].into_iter(), true).unwrap().unwrap();
        assert_eq!(diverging.range, -0.5..0.5);
        assert_eq!(diverging.colour(0.0), RGBColor(0xf7, 0xf7, 0xf7));
        assert_eq!(diverging.colour(-0.5), RGBColor(0x05, 0x30, 0x61));
        let constant = Scale::of([2.0, 2.0].into_iter(), false).unwrap().unwrap();
        assert!(constant.range.start < 2.0 && constant.range.end > 2.0);
        assert_eq!(Scale::of([f64::NAN].into_iter(), true), Ok(None));
        assert!(matches!(
            Scale::of([-1e308, 1e308].into_iter(), false),
            Err(FigureError::Range { .. })
        ));
    }

    #[test]
    fn hatch_lines_stay_inside_their_cell_and_meet_the_neighbours() {
        let lines = hatch_lines((3, 4), (23, 14));
        assert!(lines.len() >= 3, "{lines:?}");
        for [(xa, ya), (xb, yb)] in &lines {
            for (x, y) in [(xa, ya), (xb, yb)] {
                assert!((3..=23).contains(x) && (4..=14).contains(y), "({x}, {y})");
            }
            assert_eq!((xa + ya) % HATCH_PX, 0, "on the common grid");
            assert_eq!(xa + ya, xb + yb, "a diagonal");
        }
        // The next cell to the right continues each line that leaves this one's right edge.
        let right = hatch_lines((23, 4), (43, 14));
        for [_, end] in lines.iter().filter(|[_, (x, _)]| *x == 23) {
            assert!(right.iter().any(|[start, _]| start == end), "{end:?} continues");
        }
        assert!(hatch_lines((5, 5), (5, 9)).is_empty(), "no line in a zero-width cell");
    }
}
