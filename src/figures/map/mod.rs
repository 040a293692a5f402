//! The map of a regional sweep: one quantity of every water column on its (lat, lon) grid, as
//! filled cells north up and true to the ground's aspect, with a colour bar, the skipped cells
//! in their own colours and counts, and numbered marks on chosen cells.
//!
//! `mod.rs` checks the layer and says what the map holds (its notes, legend and marks); the
//! colour scales are in `scale.rs`, the grid's cells and degrees in `axes.rs`, the pixel
//! layout in `layout.rs`, the drawing in `draw.rs`.

use std::ops::Range;
use std::path::Path;

use super::FigureError;
use super::data::{check_len, check_range};
use super::font::ensure_plotters_font;
use super::render::render_as;
use super::style::{format_sig, tick_label};

mod axes;
mod draw;
mod layout;
mod scale;

use axes::{
    check_axis, coordinate_decimals, degrees, edges, single_width, uniform_spacing, wrapped_lon,
};
use draw::Drawn;
use scale::{Fill, Scale, skip_colour};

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
    /// The reason (an index of `skip_labels`), if any, of the cells another shard of the sweep
    /// computes: they are drawn in their colour and listed in the legend like the skipped
    /// ones, but the notes count them apart ("…, 3 skipped, 8 not in this shard"), since
    /// nothing skipped them.
    pub other_shards: Option<usize>,
    /// Cells to mark (e.g. the five best sites), as (lat index, lon index), drawn as numbered
    /// markers 1, 2, ... in that order.
    pub marked: &'a [(usize, usize)],
    /// Colour scale: `false` viridis over the finite values' extent; `true` for a quantity
    /// whose sign is its meaning (a gain), whose scale follows the values' sign: diverging,
    /// centred on and symmetric about 0, only when both signs occur; viridis from 0 otherwise
    /// (up from 0 when no value is negative, down to 0 when none is positive).
    pub signed: bool,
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
/// `signed`, as their sign says: with values of both signs ColorBrewer's RdBu from blue for
/// the most negative through white at 0 to red, symmetric about 0, and with values of one
/// sign viridis from 0 to the farthest value); one with a non-finite value is hatched grey on
/// white ("no value", in the legend with its count when there is any). A skipped cell takes
/// its reason's colour, whatever its value: the first reason a land brown (put land first),
/// the others greys and a darker brown, each in the legend with its count ("land (412)";
/// reasons no cell has are left out). The colour bar names `quantity`; for values below 0.01
/// or from 10⁴ in magnitude its ticks are mantissas and the power of ten is put in the unit
/// (`P/m_t (10⁻⁴ kW/kg)`, as the other figures). With no finite value to colour there is no
/// bar, and the map still draws. The notes count the cells with a value, without one and
/// skipped, and the `other_shards` cells apart from the skipped ("8 not in this shard"). The
/// `marked` cells are white numbered circles; the legend lists the first ten with their
/// position and value.
///
/// Errors: no cell ([`FigureError::Empty`]); `values` or `skipped` not `lats × lons` long
/// ([`FigureError::LengthMismatch`]); a stem that is not a plain file name, centres that are
/// not finite and strictly ascending or descending, a latitude beyond ±90°, a skip reason or
/// `other_shards` past `skip_labels`, a mark outside the grid, more than 250 000 cells
/// ([`FigureError::Invalid`]); values whose span is not finite ([`FigureError::Range`]).
pub fn map(dir: &Path, layer: &MapLayer<'_>) -> Result<(), FigureError> {
    let map = Map::new(layer)?;
    ensure_plotters_font()?;
    let layout = map.layout()?;
    render_as(dir, layer.stem, &Drawn { map: &map, layout })
}

/// The figure name in errors (the stem is the caller's and is not `'static`).
const FIG: &str = "map";

/// The widest (and, inverted, the tallest) plot drawn true to the ground.
const MAX_ASPECT: f64 = 4.0;
/// How many marks the legend lists with their position and value.
const LISTED_MARKS: usize = 10;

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
    /// Cells per skip reason (the other shards' included).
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
        if let Some(k) = layer.other_shards.filter(|&k| k >= layer.skip_labels.len()) {
            return Err(FigureError::Invalid {
                figure: FIG,
                message: format!(
                    "the other shards' reason is {k}, but there are {} skip labels",
                    layer.skip_labels.len()
                ),
            });
        }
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
        let scale = Scale::of(computed.map(|(_, v)| *v), layer.signed)?;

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
        // The other shards' cells were not skipped: another run computes them.
        let elsewhere = self.layer.other_shards.map_or(0, |k| self.skip_counts[k]);
        let skipped = self.skip_counts.iter().sum::<usize>() - elsewhere;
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
        let elsewhere = match elsewhere {
            0 => String::new(),
            n => format!(", {n} not in this shard"),
        };
        let mut lines = vec![format!(
            "{rows} × {cols} cells (latitude × longitude){spacing}: {} with a value, {} without, \
             {skipped} skipped{elsewhere}.",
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
