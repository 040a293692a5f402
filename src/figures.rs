//! The study's figures (issue 5): plain data in, `<stem>.png` and `<stem>.svg` out.
//!
//! Every function here takes plain numbers (plus a [`CurrentField`] for the heatmap), draws the
//! figure twice, once into an in-memory RGB bitmap and once into an in-memory SVG string, and
//! only then writes both files through [`write_atomically`], so a failed drawing leaves no file
//! and an interrupted run leaves no half-written one.
//!
//! Text uses the DejaVu Sans font embedded in the binary (the `dejavu` crate), registered with
//! plotters' `ab_glyph` font table as `"sans-serif"` on first use: no system fonts are needed.
//!
//! Input rules shared by all figures:
//!
//! - non-finite values (NaN, ±inf) are skipped; a line is broken where they were;
//! - a figure with no finite point at all is [`FigureError::Empty`];
//! - a constant series (all x or all y equal) is drawn on a padded axis range;
//! - `x` and `y` of a [`Series`] of different lengths are [`FigureError::LengthMismatch`].
//!
//! Power-to-weight ratios are passed in kW/kg (as MODEL §7 defines P/m_t) and drawn in W/kg,
//! which keeps the tick labels short (the paper's 4.27e-4 kW/kg is 0.427 W/kg).
//!
//! ```no_run
//! use octcd::figures::{self, Series};
//! let dir = std::path::Path::new("results");
//! let rotor = Series {
//!     label: "rotor diameter d".into(),
//!     x: vec![-10.0, 0.0, 10.0],
//!     y: vec![3.9e-4, 4.27e-4, 4.6e-4],
//! };
//! figures::sensitivity(dir, &[rotor]).unwrap(); // writes sensitivity.png and sensitivity.svg
//! ```

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::currents::CurrentField;
use crate::output::write_atomically;

/// One named line of a figure: `y[i]` against `x[i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// The name shown in the legend.
    pub label: String,
    /// Abscissae, in the unit the figure function documents.
    pub x: Vec<f64>,
    /// Ordinates, in the unit the figure function documents.
    pub y: Vec<f64>,
}

impl Series {
    /// A series from a label and two equally long vectors.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series { label: label.into(), x, y }
    }
}

/// Why a figure was not written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FigureError {
    /// There was no finite point to draw.
    #[error("figure `{figure}`: no finite data to plot")]
    Empty {
        /// The figure's file stem.
        figure: &'static str,
    },
    /// Two inputs that must be equally long are not.
    #[error("figure `{figure}`: {what} has {got} values, expected {expected}")]
    LengthMismatch {
        /// The figure's file stem.
        figure: &'static str,
        /// Which input (for a series: its label).
        what: String,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// The values are finite but their range is not (for instance -1e308 and 1e308).
    #[error("figure `{figure}`: the {axis} values span a range too large to plot")]
    Range {
        /// The figure's file stem.
        figure: &'static str,
        /// Which axis.
        axis: &'static str,
    },
    /// An input breaks a rule the figure states (for instance unsorted depths).
    #[error("figure `{figure}`: {message}")]
    Invalid {
        /// The figure's file stem.
        figure: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The embedded font could not be loaded by plotters.
    #[error("the embedded DejaVu Sans font could not be registered with plotters")]
    Font,
    /// plotters reported an error while drawing or encoding.
    #[error("figure `{figure}`: drawing failed: {message}")]
    Draw {
        /// The figure's file stem.
        figure: &'static str,
        /// plotters' message.
        message: String,
    },
    /// A file could not be written.
    #[error("writing {}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

/// Pixel size of the line figures (sensitivity, hourly power-to-weight, convergence).
pub const LINE_FIGURE_SIZE_PX: (u32, u32) = (1200, 700);
/// Pixel size of the depth-time heatmap.
pub const HEATMAP_SIZE_PX: (u32, u32) = (1200, 800);
/// Pixel size of the three-panel power breakdown.
pub const BREAKDOWN_SIZE_PX: (u32, u32) = (1200, 900);

/// Figure 5 of the paper: P/m_t against the change of each design variable.
///
/// `series`: one per design variable (d, Pg, nu), `x` = change from the base design in percent,
/// `y` = P/m_t in kW/kg (drawn in W/kg). Each is drawn as a line with markers at the samples.
/// Writes `sensitivity.png` and `sensitivity.svg` in `dir`.
pub fn sensitivity(dir: &Path, series: &[Series]) -> Result<(), FigureError> {
    const FIG: &str = "sensitivity";
    let lines = clean_all(FIG, series, KW_TO_W)?;
    let x = extent_of(&lines, |p| p.0).padded(0.04).ok_or(FigureError::Empty { figure: FIG })?;
    let y = extent_of(&lines, |p| p.1).padded(0.08).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "x", &x)?;
    check_range(FIG, "y", &y)?;
    render(dir, &Sensitivity { lines, x, y })
}

/// Figure 6 of the paper: hourly P/m_t of each case over the data period, with the current
/// speed at the turbine's depth on a second (right) axis.
///
/// `time_h`: the data period's time stamps in hours (sets the x extent; the series' own `x`
/// values are what is drawn). `cases`: hourly P/m_t per case in kW/kg (drawn in W/kg),
/// `x` = time in hours. `speed`: current speed at the turbine's depth per case in m/s, drawn
/// against the right axis, under the cases, in a light tint of the colour of the case with the
/// same index; its legend entry is the series' label followed by "(right axis)", so label it
/// e.g. "Case I speed". When all values are >= 0 both axes start just below 0, zeros aligned.
/// Writes `power_to_weight_hourly.png` and `.svg` in `dir`.
pub fn power_to_weight_hourly(
    dir: &Path,
    time_h: &[f64],
    cases: &[Series],
    speed: &[Series],
) -> Result<(), FigureError> {
    const FIG: &str = "power_to_weight_hourly";
    let cases = clean_all_allow_empty(FIG, cases, KW_TO_W)?;
    let speeds = clean_all_allow_empty(FIG, speed, 1.0)?;
    let mut x = extent_of(&cases, |p| p.0);
    x.merge(&extent_of(&speeds, |p| p.0));
    if x.is_empty() && extent_of(&cases, |p| p.1).is_empty() {
        return Err(FigureError::Empty { figure: FIG });
    }
    for &t in time_h {
        x.include(t);
    }
    let x = x.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    // Both axes from (just below) zero with the same padding, so their zeros line up.
    let y = extent_of(&cases, |p| p.1).padded_from_zero(0.08);
    let y_speed = extent_of(&speeds, |p| p.1).padded_from_zero(0.08);
    check_range(FIG, "time", &x)?;
    check_range(FIG, "P/m_t", &y)?;
    check_range(FIG, "speed", &y_speed)?;
    render(dir, &Hourly { cases, speeds, x, y, y_speed })
}

/// The current speed as a depth-time heatmap (depth increasing downwards, whole depth range of
/// `field`, with a colour bar in m/s), the operating band `band_m` (top, bottom depth in metres)
/// marked by two dashed lines, and each planned depth path on top (`x` = time in hours,
/// `y` = depth in metres). Writes `depth_path.png` and `depth_path.svg` in `dir`.
///
/// The heatmap is a raster at the plot's pixel resolution: a pixel column that covers several
/// time steps shows their mean speed, so a year of hourly data draws as fast as a month. In the
/// SVG the raster is an embedded PNG `<image>`, the axes, band and paths stay vector.
pub fn depth_path(
    dir: &Path,
    field: &CurrentField,
    band_m: (f64, f64),
    paths: &[Series],
) -> Result<(), FigureError> {
    const FIG: &str = "depth_path";
    let heat = Heat::new(FIG, field)?;
    let mut paths = clean_all_allow_empty(FIG, paths, 1.0)?;
    // A depth is held for a step, then changed: draw steps, whose right angles also keep the
    // thick outlined lines free of miter spikes at sharp reversals.
    for line in &mut paths {
        for segment in &mut line.segments {
            *segment = steps_of(segment);
        }
    }
    let band = if band_m.0.is_finite() && band_m.1.is_finite() {
        Some((band_m.0.min(band_m.1), band_m.0.max(band_m.1)))
    } else {
        None
    };
    let mut x = Extent::of([heat.time_edges[0], *heat.time_edges.last().unwrap_or(&0.0)]);
    x.merge(&extent_of(&paths, |p| p.0));
    let mut z = Extent::of([heat.depth_edges[0], *heat.depth_edges.last().unwrap_or(&0.0)]);
    z.merge(&extent_of(&paths, |p| p.1));
    if let Some((top, bottom)) = band {
        z.include(top);
        z.include(bottom);
    }
    let x = x.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    let z = z.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    check_range(FIG, "depth", &z)?;
    check_range(FIG, "speed", &heat.speed)?;
    render(dir, &DepthPath { heat, band, paths, x, z })
}

/// Best exact P/m_t against the number of inner solves for each outer optimizer (GA, PSO,
/// Nelder-Mead, L-BFGS), as step lines on a logarithmic x axis.
///
/// `series`: `x` = inner solves so far (points with `x <= 0` cannot be shown on a log axis and
/// are skipped), `y` = best exact P/m_t so far in kW/kg (drawn in W/kg). Each line ends with a
/// marker at its last point. Writes `convergence.png` and `convergence.svg` in `dir`.
pub fn convergence(dir: &Path, series: &[Series]) -> Result<(), FigureError> {
    const FIG: &str = "convergence";
    let mut lines = clean_all_allow_empty(FIG, series, KW_TO_W)?;
    for line in &mut lines {
        let mut points: Vec<(f64, f64)> =
            line.segments.drain(..).flatten().filter(|p| p.0 > 0.0).collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !points.is_empty() {
            line.segments.push(points);
        }
    }
    let x = extent_of(&lines, |p| p.0);
    let (Some(lo), Some(hi)) = (x.lo, x.hi) else {
        return Err(FigureError::Empty { figure: FIG });
    };
    let x = if hi / lo < 1.0 + 1e-9 { lo / 2.0..hi * 2.0 } else { lo / 1.25..hi * 1.25 };
    let y = extent_of(&lines, |p| p.1).padded(0.08).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "inner solves", &x)?;
    check_range(FIG, "P/m_t", &y)?;
    render(dir, &Convergence { lines, x, y })
}

/// Generated power against the two pumping terms over time (the paper's Case III), as three
/// stacked panels sharing the time axis, since pumping is 100-1000 times smaller than
/// generation: P_OCT, P_HD (pumping to hold depth) and P_CD (pumping to change depth), all in
/// kW, each at `time_h` (hours). The legend gives each term's mean over the finite values.
/// Writes `power_breakdown.png` and `power_breakdown.svg` in `dir`.
pub fn power_breakdown(
    dir: &Path,
    time_h: &[f64],
    generated_kw: &[f64],
    hold_pump_kw: &[f64],
    change_pump_kw: &[f64],
) -> Result<(), FigureError> {
    const FIG: &str = "power_breakdown";
    let names = ["generated_kw", "hold_pump_kw", "change_pump_kw"];
    let inputs = [generated_kw, hold_pump_kw, change_pump_kw];
    let mut panels = Vec::with_capacity(3);
    for (name, values) in names.iter().zip(inputs) {
        if values.len() != time_h.len() {
            return Err(FigureError::LengthMismatch {
                figure: FIG,
                what: (*name).to_string(),
                expected: time_h.len(),
                got: values.len(),
            });
        }
        let segments = finite_segments(time_h, values, 1.0);
        let finite: Vec<f64> = segments.iter().flatten().map(|p| p.1).collect();
        let mean = (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64);
        panels.push(Line { label: (*name).to_string(), segments, mean });
    }
    let x = extent_of(&panels, |p| p.0).padded(0.0).ok_or(FigureError::Empty { figure: FIG })?;
    check_range(FIG, "time", &x)?;
    let mut ys = Vec::with_capacity(3);
    for panel in &panels {
        let mut e = extent_of(std::slice::from_ref(panel), |p| p.1);
        e.include(0.0);
        let y = e.padded_from_zero(0.1);
        check_range(FIG, "power", &y)?;
        ys.push(y);
    }
    render(dir, &Breakdown { panels, x, ys })
}

// ------------------------------------------------------------------------------------------
// Data preparation

/// kW/kg to W/kg.
const KW_TO_W: f64 = 1000.0;

/// A cleaned line: runs of finite points (a NaN breaks the line), y already scaled.
#[derive(Debug, Clone)]
struct Line {
    label: String,
    segments: Vec<Vec<(f64, f64)>>,
    mean: Option<f64>,
}

impl Line {
    fn points(&self) -> impl Iterator<Item = &(f64, f64)> {
        self.segments.iter().flatten()
    }
}

fn finite_segments(x: &[f64], y: &[f64], y_scale: f64) -> Vec<Vec<(f64, f64)>> {
    let mut segments = Vec::new();
    let mut current = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        let yi = yi * y_scale;
        if xi.is_finite() && yi.is_finite() {
            current.push((xi, yi));
        } else if !current.is_empty() {
            segments.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

fn clean_all_allow_empty(
    figure: &'static str,
    series: &[Series],
    y_scale: f64,
) -> Result<Vec<Line>, FigureError> {
    series
        .iter()
        .map(|s| {
            if s.x.len() != s.y.len() {
                return Err(FigureError::LengthMismatch {
                    figure,
                    what: format!("the y values of series `{}`", s.label),
                    expected: s.x.len(),
                    got: s.y.len(),
                });
            }
            Ok(Line {
                label: s.label.clone(),
                segments: finite_segments(&s.x, &s.y, y_scale),
                mean: None,
            })
        })
        .collect()
}

fn clean_all(
    figure: &'static str,
    series: &[Series],
    y_scale: f64,
) -> Result<Vec<Line>, FigureError> {
    let lines = clean_all_allow_empty(figure, series, y_scale)?;
    if lines.iter().all(|l| l.segments.is_empty()) {
        return Err(FigureError::Empty { figure });
    }
    Ok(lines)
}

/// The smallest and largest of some finite values (none yet: both `None`).
#[derive(Debug, Clone, Copy, Default)]
struct Extent {
    lo: Option<f64>,
    hi: Option<f64>,
}

impl Extent {
    fn of(values: impl IntoIterator<Item = f64>) -> Extent {
        let mut e = Extent::default();
        for v in values {
            e.include(v);
        }
        e
    }

    fn include(&mut self, v: f64) {
        if v.is_finite() {
            self.lo = Some(self.lo.map_or(v, |lo| lo.min(v)));
            self.hi = Some(self.hi.map_or(v, |hi| hi.max(v)));
        }
    }

    fn merge(&mut self, other: &Extent) {
        for v in [other.lo, other.hi].into_iter().flatten() {
            self.include(v);
        }
    }

    fn is_empty(&self) -> bool {
        self.lo.is_none()
    }

    /// The range widened by `frac` of its span on each side; a constant widened so it shows.
    fn padded(&self, frac: f64) -> Option<Range<f64>> {
        let (lo, hi) = (self.lo?, self.hi?);
        let scale = lo.abs().max(hi.abs());
        if hi - lo <= 1e-9 * scale || hi == lo {
            let pad = if scale == 0.0 { 1.0 } else { 0.1 * scale };
            return Some(lo - pad..hi + pad);
        }
        let pad = (hi - lo) * frac;
        Some(lo - pad..hi + pad)
    }

    /// For quantities drawn from zero (power, speed): when all values are >= 0 the range runs
    /// from a little below 0 (so a line at 0 does not hide in the axis) to `frac` above the top.
    fn padded_from_zero(&self, frac: f64) -> Range<f64> {
        match (self.lo, self.hi) {
            (Some(lo), Some(hi)) if lo >= 0.0 => {
                let hi = if hi > 0.0 { hi } else { 1.0 };
                -0.03 * hi..hi * (1.0 + frac)
            }
            (None, _) | (_, None) => -0.03..1.0 + frac,
            _ => self.padded(frac).unwrap_or(0.0..1.0),
        }
    }
}

fn extent_of(lines: &[Line], pick: impl Fn(&(f64, f64)) -> f64) -> Extent {
    Extent::of(lines.iter().flat_map(|l| l.points()).map(pick))
}

fn check_range(
    figure: &'static str,
    axis: &'static str,
    r: &Range<f64>,
) -> Result<(), FigureError> {
    if r.start.is_finite() && r.end.is_finite() && (r.end - r.start).is_finite() && r.end > r.start
    {
        Ok(())
    } else {
        Err(FigureError::Range { figure, axis })
    }
}

// ------------------------------------------------------------------------------------------
// Rendering: both backends, then the files

type DrawResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Which backend a figure is being drawn on: rasters are blitted on a bitmap, but embedded as
/// a PNG `<image>` in the SVG (plotters' SVG backend would write one `<rect>` per pixel).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Canvas {
    Bitmap,
    Svg,
}

/// An RGB raster placed at `pos` (pixels from the top left of the figure).
struct Raster {
    pos: (i32, i32),
    size: (u32, u32),
    rgb: Vec<u8>,
}

/// A fill colour no figure uses: the SVG stand-in for a raster, replaced after drawing.
const RASTER_STAND_IN: RGBColor = RGBColor(1, 2, 3);
const STAND_IN_SVG: &str = "fill=\"#010203\"";

trait Figure {
    const STEM: &'static str;
    const SIZE: (u32, u32);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        canvas: Canvas,
    ) -> DrawResult<Option<Raster>, DB>;
}

fn draw_error<E: std::fmt::Display>(figure: &'static str) -> impl Fn(E) -> FigureError {
    move |e| FigureError::Draw { figure, message: e.to_string() }
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> FigureError + '_ {
    move |e| FigureError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// Registers the embedded font once per process (plotters keeps a global font table).
fn ensure_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
    });
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

fn render<F: Figure>(dir: &Path, figure: &F) -> Result<(), FigureError> {
    let stem = F::STEM;
    ensure_font()?;
    let (w, h) = F::SIZE;

    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        figure.draw(&root, Canvas::Bitmap).map_err(draw_error(stem))?;
        root.present().map_err(draw_error(stem))?;
    }

    let mut svg = String::new();
    let raster = {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let raster = figure.draw(&root, Canvas::Svg).map_err(draw_error(stem))?;
        root.present().map_err(draw_error(stem))?;
        raster
    };

    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    if let Some(raster) = raster {
        let png = encode_png(dir, stem, &raster.rgb, raster.size)?;
        svg = embed_raster(stem, &svg, &raster, &png)?;
    }
    let png = encode_png(dir, stem, &rgb, (w, h))?;

    let png_path = dir.join(format!("{stem}.png"));
    write_atomically(&png_path, &png).map_err(io_error(&png_path))?;
    let svg_path = dir.join(format!("{stem}.svg"));
    write_atomically(&svg_path, svg.as_bytes()).map_err(io_error(&svg_path))?;
    Ok(())
}

/// PNG bytes of an RGB buffer. plotters' encoder (the `image` crate behind `bitmap_encoder`)
/// only writes to a path, chosen by its extension, so this goes through a hidden temporary file
/// in `dir` that is always removed.
fn encode_png(
    dir: &Path,
    stem: &str,
    rgb: &[u8],
    size: (u32, u32),
) -> Result<Vec<u8>, FigureError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp = dir.join(format!(".{stem}.tmp-{}-{n}.png", std::process::id()));
    let written = {
        let mut backend = BitMapBackend::new(&temp, size);
        backend.blit_bitmap((0, 0), size, rgb).and_then(|()| backend.present())
    };
    let result = match written {
        Ok(()) => std::fs::read(&temp).map_err(io_error(&temp)),
        Err(e) => Err(FigureError::Io { path: temp.clone(), message: e.to_string() }),
    };
    let _ = std::fs::remove_file(&temp);
    result
}

/// Replaces the stand-in rectangle drawn for `raster` by an `<image>` holding its PNG.
fn embed_raster(
    stem: &'static str,
    svg: &str,
    raster: &Raster,
    png: &[u8],
) -> Result<String, FigureError> {
    let missing = || FigureError::Draw {
        figure: stem,
        message: "raster stand-in not found in the SVG".into(),
    };
    let at = svg.find(STAND_IN_SVG).ok_or_else(missing)?;
    let start = svg[..at].rfind("<rect").ok_or_else(missing)?;
    let end = at + svg[at..].find("/>").ok_or_else(missing)? + 2;
    let data = base64(png);
    let image = format!(
        "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
         href=\"data:image/png;base64,{data}\" xlink:href=\"data:image/png;base64,{data}\"/>",
        raster.pos.0, raster.pos.1, raster.size.0, raster.size.1
    );
    let mut out = String::with_capacity(svg.len() + image.len() * 2);
    out.push_str(&svg[..start]);
    out.push_str(&image);
    out.push_str(&svg[end..]);
    // `xlink:href` (for SVG 1.1 readers) needs its namespace on the root element.
    Ok(out.replacen(
        "xmlns=\"http://www.w3.org/2000/svg\"",
        "xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\"",
        1,
    ))
}

fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

// ------------------------------------------------------------------------------------------
// Shared style

const FONT: &str = "sans-serif";
const TEXT: RGBColor = RGBColor(30, 30, 30);
const GRID: RGBColor = RGBColor(225, 225, 225);
const GRID_LIGHT: RGBColor = RGBColor(242, 242, 242);
const AXIS: RGBColor = RGBColor(90, 90, 90);
const TITLE_PX: u32 = 28;
const AXIS_TITLE_PX: u32 = 21;
const TICK_PX: u32 = 17;
const LEGEND_PX: u32 = 18;
const X_LABELS: usize = 10;
const Y_LABELS: usize = 8;

/// Okabe-Ito colours (safe for the common colour-vision deficiencies), strongest first.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
];

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn text_style(px: u32) -> TextStyle<'static> {
    (FONT, px).into_font().color(&TEXT)
}

fn lighter(c: RGBColor, t: f64) -> RGBColor {
    let mix = |a: u8| (f64::from(a) + (255.0 - f64::from(a)) * t).round() as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// The figure's title strip; returns the area below it.
fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> DrawResult<DrawingArea<DB, Shift>, DB> {
    root.fill(&WHITE)?;
    let body = root.margin(8, 0, 0, 0);
    body.titled(title, text_style(TITLE_PX))
}

/// Grid, axes and labels in the house style; the caller adds the axis titles and draws.
fn house_mesh<X: Ranged, Y: Ranged, DB: DrawingBackend>(mesh: &mut MeshStyle<'_, '_, X, Y, DB>) {
    mesh.bold_line_style(GRID)
        .light_line_style(GRID_LIGHT)
        .axis_style(AXIS)
        .label_style(text_style(TICK_PX))
        .axis_desc_style(text_style(AXIS_TITLE_PX))
        .x_labels(X_LABELS)
        .y_labels(Y_LABELS)
        .max_light_lines(1);
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
}

const MARKERS: [Marker; 4] = [Marker::Circle, Marker::Triangle, Marker::Square, Marker::Diamond];

/// Legend entries of lines drawn 3 px wide with the palette's colours and markers, in order,
/// skipping lines with nothing to draw.
fn marked_entries(lines: &[Line]) -> Vec<LegendEntry> {
    lines
        .iter()
        .enumerate()
        .filter(|(_, l)| !l.segments.is_empty())
        .map(|(i, l)| LegendEntry {
            label: l.label.clone(),
            swatch: Swatch::Line {
                colour: colour(i),
                width: 3,
                dashed: false,
                marker: Some(MARKERS[i % 4]),
            },
        })
        .collect()
}

/// A marker's outline in pixel offsets from its centre (a circle is a 16-gon), so every
/// marker is the same element type.
fn marker_outline(marker: Marker) -> Vec<(i32, i32)> {
    let r = 7.0_f64;
    let polar = |n: usize, radius: f64, phase: f64| -> Vec<(i32, i32)> {
        (0..n)
            .map(|k| {
                let a = phase + std::f64::consts::TAU * k as f64 / n as f64;
                ((radius * a.cos()).round() as i32, (radius * a.sin()).round() as i32)
            })
            .collect()
    };
    match marker {
        Marker::Circle => polar(16, r - 1.0, 0.0),
        Marker::Triangle => polar(3, r + 1.5, -std::f64::consts::FRAC_PI_2),
        Marker::Square => polar(4, r, std::f64::consts::FRAC_PI_4),
        Marker::Diamond => polar(4, r + 1.0, 0.0),
    }
}

/// A filled marker at `at` (data or pixel coordinates). A macro, since the composed element's
/// type (plotters' `BoxedElement`) cannot be named outside plotters.
macro_rules! marker_element {
    ($at:expr, $marker:expr, $colour:expr) => {
        EmptyElement::at($at) + Polygon::new(marker_outline($marker), $colour.filled())
    };
}

/// How a legend entry's sample is drawn.
#[derive(Debug, Clone, Copy)]
enum Swatch {
    /// A line, optionally dashed, optionally with a marker in the middle.
    Line { colour: RGBColor, width: u32, dashed: bool, marker: Option<Marker> },
    /// A coloured line on a dark halo (paths over the heatmap).
    Halo { colour: RGBColor, width: u32 },
    /// White dashes on a dark halo (the operating band).
    DashedHalo,
}

struct LegendEntry {
    label: String,
    swatch: Swatch,
}

const SWATCH_W: i32 = 44;
const LEGEND_ROW_H: i32 = 28;

/// One row of the legend: (entry index, x offset in pixels) and the row's width.
#[derive(Default)]
struct LegendRow {
    entries: Vec<(usize, i32)>,
    width: i32,
}

/// Lays the entries out left to right in rows no wider than the area (less a margin).
fn legend_layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> DrawResult<Vec<LegendRow>, DB> {
    let max_width = area.dim_in_pixel().0 as i32 - 40;
    let font = text_style(LEGEND_PX);
    let mut rows = vec![LegendRow::default()];
    for (i, entry) in entries.iter().enumerate() {
        let (tw, _) = area.estimate_text_size(&entry.label, &font)?;
        let w = SWATCH_W + 8 + tw as i32;
        let row = rows.last_mut().expect("rows is never empty");
        let x = if row.entries.is_empty() { 0 } else { row.width + 32 };
        if !row.entries.is_empty() && x + w > max_width {
            rows.push(LegendRow { entries: vec![(i, 0)], width: w });
        } else {
            row.entries.push((i, x));
            row.width = x + w;
        }
    }
    rows.retain(|r| !r.entries.is_empty());
    Ok(rows)
}

/// Draws a horizontal legend strip at the top of `area` and returns the area below it, so the
/// legend never covers data.
fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> DrawResult<DrawingArea<DB, Shift>, DB> {
    if entries.is_empty() {
        return Ok(area.clone());
    }
    let rows = legend_layout(area, entries)?;
    let height = rows.len() as i32 * LEGEND_ROW_H + 12;
    let (strip, rest) = area.split_vertically(height);
    let full_w = strip.dim_in_pixel().0 as i32;
    let font = text_style(LEGEND_PX).pos(plotters::style::text_anchor::Pos::new(
        plotters::style::text_anchor::HPos::Left,
        plotters::style::text_anchor::VPos::Center,
    ));
    for (r, row) in rows.iter().enumerate() {
        let x0 = (full_w - row.width) / 2;
        let y = 4 + r as i32 * LEGEND_ROW_H + LEGEND_ROW_H / 2;
        for &(i, dx) in &row.entries {
            let entry = &entries[i];
            let x = x0 + dx;
            draw_swatch(&strip, entry.swatch, (x, y))?;
            strip.draw(&Text::new(entry.label.clone(), (x + SWATCH_W + 8, y), font.clone()))?;
        }
    }
    Ok(rest)
}

fn draw_swatch<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    swatch: Swatch,
    (x, y): (i32, i32),
) -> DrawResult<(), DB> {
    let line = vec![(x, y), (x + SWATCH_W, y)];
    match swatch {
        Swatch::Line { colour, width, dashed, marker } => {
            let style = colour.stroke_width(width);
            if dashed {
                area.draw(&DashedPathElement::new(line, 7, 5, style))?;
            } else {
                area.draw(&PathElement::new(line, style))?;
            }
            if let Some(m) = marker {
                area.draw(&marker_element!((x + SWATCH_W / 2, y), m, colour))?;
            }
        }
        Swatch::Halo { colour, width } => {
            area.draw(&PathElement::new(line.clone(), BLACK.stroke_width(width + 3)))?;
            area.draw(&PathElement::new(line, colour.stroke_width(width)))?;
        }
        Swatch::DashedHalo => {
            area.draw(&PathElement::new(line.clone(), BLACK.mix(0.8).stroke_width(5)))?;
            area.draw(&DashedPathElement::new(line, 8, 6, WHITE.stroke_width(2)))?;
        }
    }
    Ok(())
}

/// Draws each segment of `line` as a solid or dashed polyline on `chart`'s coordinates.
fn draw_line<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    line: &Line,
    style: ShapeStyle,
    dashed: bool,
) -> DrawResult<(), DB>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for segment in &line.segments {
        if dashed {
            chart.draw_series(DashedLineSeries::new(segment.iter().copied(), 7, 5, style))?;
        } else {
            chart.draw_series(LineSeries::new(segment.iter().copied(), style))?;
        }
    }
    Ok(())
}

/// Labels for the ticks plotters puts on `range` when asked for `n_labels`: all with the same
/// number of decimals, as few as those ticks need (0.38 and 0.40, not 0.38 and 0.4).
fn tick_formatter(range: &Range<f64>, n_labels: usize) -> impl Fn(&f64) -> String + use<> {
    let ticks = RangedCoordf64::from(range.clone()).key_points(n_labels);
    let exact = |d: usize| {
        ticks.iter().all(|t| {
            let shown: f64 = format!("{t:.d$}").parse().unwrap_or(f64::NAN);
            (shown - t).abs() <= 1e-9 * (1.0 + t.abs())
        })
    };
    let decimals = (0..=9).find(|&d| exact(d)).unwrap_or(9);
    move |v| {
        let v = if v.abs() < 0.5 * 10f64.powi(-(decimals as i32)) { 0.0 } else { *v };
        format!("{v:.decimals$}")
    }
}

/// A number without floating-point noise (0.30000000000000004 is "0.3").
fn tick_label(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    let s = format!("{:.6}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

// ------------------------------------------------------------------------------------------
// Figure 1: sensitivity

struct Sensitivity {
    lines: Vec<Line>,
    x: Range<f64>,
    y: Range<f64>,
}

impl Figure for Sensitivity {
    const STEM: &'static str = "sensitivity";
    const SIZE: (u32, u32) = LINE_FIGURE_SIZE_PX;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _: Canvas,
    ) -> DrawResult<Option<Raster>, DB> {
        let body =
            titled(root, "Sensitivity of the power-to-weight ratio to each design variable")?;
        let entries = marked_entries(&self.lines);
        let area = legend_strip(&body, &entries)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(30)
            .margin_bottom(10)
            .margin_top(6)
            .x_label_area_size(64)
            .y_label_area_size(96)
            .build_cartesian_2d(self.x.clone(), self.y.clone())?;
        let (fx, fy) = (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.y, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("change of the design variable from the base design (%)")
            .y_desc("power-to-weight ratio P/m_t (W/kg)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        if self.x.start < 0.0 && self.x.end > 0.0 {
            let base = vec![(0.0, self.y.start), (0.0, self.y.end)];
            chart.draw_series(DashedLineSeries::new(base, 6, 6, AXIS.mix(0.6).stroke_width(2)))?;
        }
        for (i, line) in self.lines.iter().enumerate() {
            let c = colour(i);
            draw_line(&mut chart, line, c.stroke_width(3), false)?;
            chart.draw_series(line.points().map(|&p| marker_element!(p, MARKERS[i % 4], c)))?;
        }
        Ok(None)
    }
}

// ------------------------------------------------------------------------------------------
// Figure 2: hourly power-to-weight with speed on a second axis

/// How much lighter (towards white) a speed line is than its case's line.
const SPEED_TINT: f64 = 0.55;

struct Hourly {
    cases: Vec<Line>,
    speeds: Vec<Line>,
    x: Range<f64>,
    y: Range<f64>,
    y_speed: Range<f64>,
}

impl Figure for Hourly {
    const STEM: &'static str = "power_to_weight_hourly";
    const SIZE: (u32, u32) = LINE_FIGURE_SIZE_PX;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _: Canvas,
    ) -> DrawResult<Option<Raster>, DB> {
        let body = titled(root, "Hourly power-to-weight ratio and current speed at the turbine")?;
        let mut entries = Vec::new();
        for (i, l) in self.cases.iter().enumerate().filter(|(_, l)| !l.segments.is_empty()) {
            entries.push(LegendEntry {
                label: l.label.clone(),
                swatch: Swatch::Line { colour: colour(i), width: 2, dashed: false, marker: None },
            });
        }
        for (i, l) in self.speeds.iter().enumerate().filter(|(_, l)| !l.segments.is_empty()) {
            entries.push(LegendEntry {
                label: format!("{} (right axis)", l.label),
                swatch: Swatch::Line {
                    colour: lighter(colour(i), SPEED_TINT),
                    width: 3,
                    dashed: false,
                    marker: None,
                },
            });
        }
        let area = legend_strip(&body, &entries)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(10)
            .margin_bottom(10)
            .margin_top(6)
            .x_label_area_size(64)
            .y_label_area_size(96)
            .right_y_label_area_size(96)
            .build_cartesian_2d(self.x.clone(), self.y.clone())?
            .set_secondary_coord(self.x.clone(), self.y_speed.clone());
        let (fx, fy) = (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.y, Y_LABELS));
        let fs = tick_formatter(&self.y_speed, Y_LABELS);
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("time since start of data (h)")
            .y_desc("hourly power-to-weight ratio P/m_t (W/kg)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .draw()?;
        chart
            .configure_secondary_axes()
            .axis_style(AXIS)
            .label_style(text_style(TICK_PX))
            .axis_desc_style(text_style(AXIS_TITLE_PX))
            .y_labels(Y_LABELS)
            .y_label_formatter(&fs)
            .y_desc("current speed at the turbine's depth (m/s)")
            .draw()?;
        // Speeds first and lighter, so the power-to-weight lines read on top.
        for (i, line) in self.speeds.iter().enumerate() {
            let style = lighter(colour(i), SPEED_TINT).stroke_width(2);
            for segment in &line.segments {
                chart.draw_secondary_series(LineSeries::new(segment.iter().copied(), style))?;
            }
        }
        for (i, line) in self.cases.iter().enumerate() {
            draw_line(&mut chart, line, colour(i).stroke_width(2), false)?;
        }
        Ok(None)
    }
}

// ------------------------------------------------------------------------------------------
// Figure 3: depth-time heatmap with paths

/// The 11 samples of matplotlib's viridis at 0, 0.1, ..., 1 (van der Walt and Smith, 2015).
const VIRIDIS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

/// Viridis at `t` in [0, 1] (clamped), linear between the table's samples.
fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let s = t * (VIRIDIS.len() - 1) as f64;
    let i = (s.floor() as usize).min(VIRIDIS.len() - 2);
    let f = s - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |p: u8, q: u8| (f64::from(p) + (f64::from(q) - f64::from(p)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Colour of a pixel with no data (NaN speed, or outside the field).
const NO_DATA: RGBColor = RGBColor(215, 215, 215);

/// The field prepared for rastering: cell edges in time and depth and the colour scale.
struct Heat {
    steps: usize,
    bins: usize,
    speed_m_s: Vec<f64>,
    /// `steps + 1` edges, halfway between step times (the first and last half a step out).
    time_edges: Vec<f64>,
    /// `bins + 1` edges, halfway between bin depths.
    depth_edges: Vec<f64>,
    speed: Range<f64>,
}

fn cell_edges(centres: &[f64]) -> Vec<f64> {
    let n = centres.len();
    if n == 1 {
        let c = centres[0];
        let half = if c == 0.0 { 0.5 } else { 0.05 * c.abs() };
        return vec![c - half, c + half];
    }
    let mut edges = Vec::with_capacity(n + 1);
    edges.push(centres[0] - (centres[1] - centres[0]) / 2.0);
    for w in centres.windows(2) {
        edges.push((w[0] + w[1]) / 2.0);
    }
    edges.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
    edges
}

impl Heat {
    fn new(figure: &'static str, field: &CurrentField) -> Result<Heat, FigureError> {
        let (steps, bins) = (field.steps(), field.bin_depths_m.len());
        if steps == 0 || bins == 0 {
            return Err(FigureError::Empty { figure });
        }
        if field.speed_m_s.len() != steps * bins {
            return Err(FigureError::LengthMismatch {
                figure,
                what: "the field's speed_m_s".into(),
                expected: steps * bins,
                got: field.speed_m_s.len(),
            });
        }
        let monotone =
            |v: &[f64]| v.iter().all(|x| x.is_finite()) && v.windows(2).all(|w| w[1] > w[0]);
        if !monotone(&field.times_h) || !monotone(&field.bin_depths_m) {
            return Err(FigureError::Invalid {
                figure,
                message: "the field's times and bin depths must be finite and strictly increasing"
                    .into(),
            });
        }
        let mut depth_edges = cell_edges(&field.bin_depths_m);
        if depth_edges[0] < 0.0 && field.bin_depths_m[0] >= 0.0 {
            depth_edges[0] = 0.0; // the first cell does not reach above the surface
        }
        let speed = Extent::of(field.speed_m_s.iter().copied())
            .padded(0.0)
            .ok_or(FigureError::Empty { figure })?;
        Ok(Heat {
            steps,
            bins,
            speed_m_s: field.speed_m_s.clone(),
            time_edges: cell_edges(&field.times_h),
            depth_edges,
            speed,
        })
    }

    fn colour(&self, v: f64) -> RGBColor {
        if v.is_finite() {
            viridis((v - self.speed.start) / (self.speed.end - self.speed.start))
        } else {
            NO_DATA
        }
    }

    /// The cell index whose edges bracket `v`, if any.
    fn locate(edges: &[f64], v: f64) -> Option<usize> {
        if !(v >= edges[0] && v <= edges[edges.len() - 1]) {
            return None;
        }
        Some(edges.partition_point(|&e| e <= v).saturating_sub(1).min(edges.len() - 2))
    }

    /// The heatmap as `w x h` RGB pixels covering `x` (hours) and `z` (metres, top to bottom).
    /// A pixel column covering several steps shows their mean speed per bin.
    fn raster(&self, (w, h): (u32, u32), x: &Range<f64>, z: &Range<f64>) -> Vec<u8> {
        let (w, h) = (w as usize, h as usize);
        let col_t = |c: f64| x.start + c / w as f64 * (x.end - x.start);
        // Per column: the mean speed per bin over the steps whose time falls in the column, or
        // the step whose cell contains the column's centre.
        let mut columns: Vec<Option<Vec<f64>>> = vec![None; w];
        let mut sums = vec![0.0; w * self.bins];
        let mut counts = vec![0u32; w * self.bins];
        for k in 0..self.steps {
            let t = (self.time_edges[k] + self.time_edges[k + 1]) / 2.0;
            let c = ((t - x.start) / (x.end - x.start) * w as f64).floor();
            if !(c >= 0.0 && c < w as f64) {
                continue;
            }
            let c = c as usize;
            for b in 0..self.bins {
                let v = self.speed_m_s[k * self.bins + b];
                if v.is_finite() {
                    sums[c * self.bins + b] += v;
                    counts[c * self.bins + b] += 1;
                }
            }
        }
        for (c, column) in columns.iter_mut().enumerate() {
            let steps_here = (0..self.bins).any(|b| counts[c * self.bins + b] > 0);
            if steps_here {
                *column = Some(
                    (0..self.bins)
                        .map(|b| {
                            let n = counts[c * self.bins + b];
                            if n > 0 { sums[c * self.bins + b] / f64::from(n) } else { f64::NAN }
                        })
                        .collect(),
                );
            } else if let Some(k) = Self::locate(&self.time_edges, col_t(c as f64 + 0.5)) {
                *column = Some(self.speed_m_s[k * self.bins..(k + 1) * self.bins].to_vec());
            }
        }
        let rows: Vec<Option<usize>> = (0..h)
            .map(|r| {
                Self::locate(
                    &self.depth_edges,
                    z.start + (r as f64 + 0.5) / h as f64 * (z.end - z.start),
                )
            })
            .collect();
        let mut rgb = vec![0u8; w * h * 3];
        for (r, bin) in rows.iter().enumerate() {
            for (c, column) in columns.iter().enumerate() {
                let colour = match (bin, column) {
                    (Some(b), Some(col)) => self.colour(col[*b]),
                    _ => NO_DATA,
                };
                let i = (r * w + c) * 3;
                rgb[i..i + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
            }
        }
        rgb
    }
}

struct DepthPath {
    heat: Heat,
    band: Option<(f64, f64)>,
    paths: Vec<Line>,
    x: Range<f64>,
    /// Depth range, top (shallow) to bottom (deep).
    z: Range<f64>,
}

/// Path colours over viridis (each drawn on a black halo), widest first so overlaps show.
const PATH_COLOURS: [RGBColor; 4] =
    [RGBColor(255, 255, 255), RGBColor(240, 40, 40), RGBColor(255, 150, 30), RGBColor(0, 230, 255)];

fn path_width(i: usize, n: usize) -> u32 {
    (2 + 2 * (n.min(4) - 1 - i.min(3))).min(6) as u32
}

impl Figure for DepthPath {
    const STEM: &'static str = "depth_path";
    const SIZE: (u32, u32) = HEATMAP_SIZE_PX;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        canvas: Canvas,
    ) -> DrawResult<Option<Raster>, DB> {
        let body = titled(root, "Current speed over depth and time, with the planned depth paths")?;
        let drawn: Vec<(usize, &Line)> =
            self.paths.iter().filter(|l| !l.segments.is_empty()).enumerate().collect();
        let n = drawn.len();
        let mut entries: Vec<LegendEntry> = drawn
            .iter()
            .map(|&(i, l)| LegendEntry {
                label: l.label.clone(),
                swatch: Swatch::Halo { colour: PATH_COLOURS[i % 4], width: path_width(i, n) },
            })
            .collect();
        if let Some((top, bottom)) = self.band {
            entries.push(LegendEntry {
                label: format!("operating band {}–{} m", tick_label(&top), tick_label(&bottom)),
                swatch: Swatch::DashedHalo,
            });
        }
        let area = legend_strip(&body, &entries)?;
        let (w, _) = area.dim_in_pixel();
        let (main, bar) = area.split_horizontally(w.saturating_sub(150));

        let (margin_top, margin_bottom, x_area) = (6, 10, 64);
        let mut chart = ChartBuilder::on(&main)
            .margin_left(10)
            .margin_right(10)
            .margin_top(margin_top)
            .margin_bottom(margin_bottom)
            .x_label_area_size(x_area)
            .y_label_area_size(96)
            .build_cartesian_2d(self.x.clone(), self.z.end..self.z.start)?;

        let plot = chart.plotting_area().strip_coord_spec();
        let size = plot.dim_in_pixel();
        let pos = plot.get_base_pixel();
        let rgb = self.heat.raster(size, &self.x, &self.z);
        let raster = match canvas {
            Canvas::Bitmap => {
                let element = BitMapElement::with_ref((0, 0), size, &rgb).ok_or_else(|| {
                    DrawingAreaErrorKind::LayoutError // cannot happen: the buffer is sized for `size`
                })?;
                plot.draw(&element)?;
                None
            }
            Canvas::Svg => {
                plot.draw(&Rectangle::new(
                    [(0, 0), (size.0 as i32, size.1 as i32)],
                    RASTER_STAND_IN.filled(),
                ))?;
                Some(Raster { pos, size, rgb })
            }
        };

        let (fx, fz) = (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.z, Y_LABELS));
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_mesh()
            .x_desc("time since start of data (h)")
            .y_desc("depth (m)")
            .x_label_formatter(&fx)
            .y_label_formatter(&fz)
            .draw()?;

        if let Some((top, bottom)) = self.band {
            for depth in [top, bottom] {
                let line = vec![(self.x.start, depth), (self.x.end, depth)];
                chart.draw_series(LineSeries::new(line.clone(), BLACK.mix(0.8).stroke_width(5)))?;
                chart.draw_series(DashedLineSeries::new(line, 8, 6, WHITE.stroke_width(2)))?;
            }
        }
        // All halos first, then the lines widest first: coinciding paths show as nested stripes.
        for &(i, line) in drawn.iter() {
            draw_line(&mut chart, line, BLACK.stroke_width(path_width(i, n) + 3), false)?;
        }
        for &(i, line) in drawn.iter() {
            draw_line(&mut chart, line, PATH_COLOURS[i % 4].stroke_width(path_width(i, n)), false)?;
        }
        // The frame on top of the raster.
        plot.draw(&Rectangle::new(
            [(0, 0), (size.0 as i32 - 1, size.1 as i32 - 1)],
            AXIS.stroke_width(1),
        ))?;

        // The colour bar: a vertical gradient with its own speed axis on the right.
        let mut bar_chart = ChartBuilder::on(&bar)
            .margin_left(14)
            .margin_right(10)
            .margin_top(margin_top)
            .margin_bottom(margin_bottom)
            .x_label_area_size(x_area)
            .right_y_label_area_size(86)
            .build_cartesian_2d(0.0..1.0, self.heat.speed.clone())?;
        let (lo, hi) = (self.heat.speed.start, self.heat.speed.end);
        let strips = 128;
        bar_chart.draw_series((0..strips).map(|i| {
            let a = lo + (hi - lo) * i as f64 / strips as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / strips as f64;
            Rectangle::new([(0.0, a), (1.0, b)], self.heat.colour((a + b) / 2.0).filled())
        }))?;
        bar_chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, lo), (1.0, hi)],
            AXIS.stroke_width(1),
        )))?;
        let fs = tick_formatter(&self.heat.speed, Y_LABELS);
        let mut bar_mesh = bar_chart.configure_mesh();
        house_mesh(&mut bar_mesh);
        bar_mesh
            .disable_mesh()
            .disable_x_axis()
            .x_labels(0)
            .y_desc("current speed (m/s)")
            .y_label_formatter(&fs)
            .draw()?;
        Ok(raster)
    }
}

// ------------------------------------------------------------------------------------------
// Figure 4: convergence of the outer optimizers

struct Convergence {
    lines: Vec<Line>,
    x: Range<f64>,
    y: Range<f64>,
}

/// A best-so-far curve as steps: the value holds until the next point.
fn steps_of(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(points.len() * 2);
    for (i, &p) in points.iter().enumerate() {
        if i > 0 {
            out.push((p.0, points[i - 1].1));
        }
        out.push(p);
    }
    out
}

/// Labels of a log axis: only 1, 2 and 5 times a power of ten, so the labels of the crowded
/// top of each decade do not run into each other (the grid lines stay).
fn log_tick_label(v: &f64) -> String {
    let leading = *v / 10f64.powf(v.abs().log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|d| (leading - d).abs() < 1e-6) {
        return String::new();
    }
    if *v >= 1.0 && (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round() as i64)
    } else {
        tick_label(v)
    }
}

impl Figure for Convergence {
    const STEM: &'static str = "convergence";
    const SIZE: (u32, u32) = LINE_FIGURE_SIZE_PX;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _: Canvas,
    ) -> DrawResult<Option<Raster>, DB> {
        let body = titled(root, "Convergence of the outer optimizers")?;
        let entries = marked_entries(&self.lines);
        let area = legend_strip(&body, &entries)?;
        let mut chart = ChartBuilder::on(&area)
            .margin_left(10)
            .margin_right(30)
            .margin_bottom(10)
            .margin_top(6)
            .x_label_area_size(64)
            .y_label_area_size(96)
            .build_cartesian_2d(self.x.clone().log_scale(), self.y.clone())?;
        let fy = tick_formatter(&self.y, Y_LABELS);
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.x_desc("inner solves (exact planner runs and QP solves, log scale)")
            .y_desc("best exact power-to-weight ratio P/m_t (W/kg)")
            .x_label_formatter(&log_tick_label)
            .y_label_formatter(&fy)
            .draw()?;
        for (i, line) in self.lines.iter().enumerate() {
            let Some(points) = line.segments.first() else { continue };
            let c = colour(i);
            chart.draw_series(LineSeries::new(steps_of(points), c.stroke_width(3)))?;
            if let Some(&last) = points.last() {
                chart.draw_series(std::iter::once(marker_element!(last, MARKERS[i % 4], c)))?;
            }
        }
        Ok(None)
    }
}

// ------------------------------------------------------------------------------------------
// Figure 5: power breakdown in three panels

struct Breakdown {
    /// Generated, hold pumping, change pumping (kW).
    panels: Vec<Line>,
    x: Range<f64>,
    ys: Vec<Range<f64>>,
}

impl Figure for Breakdown {
    const STEM: &'static str = "power_breakdown";
    const SIZE: (u32, u32) = BREAKDOWN_SIZE_PX;

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        _: Canvas,
    ) -> DrawResult<Option<Raster>, DB> {
        let body = titled(root, "Generated power and pumping power over time")?;
        let names = [
            ("generated P_OCT", "generated (kW)"),
            ("pumping to hold depth P_HD", "hold pumping (kW)"),
            ("pumping to change depth P_CD", "change pumping (kW)"),
        ];
        let entries: Vec<LegendEntry> = self
            .panels
            .iter()
            .zip(names)
            .enumerate()
            .map(|(i, (p, (name, _)))| LegendEntry {
                label: match p.mean {
                    Some(m) => format!("{name} (mean {} kW)", format_sig(m, 3)),
                    None => format!("{name} (no data)"),
                },
                swatch: Swatch::Line { colour: colour(i), width: 2, dashed: false, marker: None },
            })
            .collect();
        let area = legend_strip(&body, &entries)?;
        let (_, h) = area.dim_in_pixel();
        let x_area = 64;
        let panel_h = (h.saturating_sub(x_area)) as i32;
        let top_h = panel_h * 2 / 5;
        let mid_h = panel_h * 3 / 10;
        let (top, rest) = area.split_vertically(top_h);
        let (mid, bottom) = rest.split_vertically(mid_h);
        for (i, (panel_area, panel)) in [top, mid, bottom].iter().zip(&self.panels).enumerate() {
            let last = i == 2;
            let mut chart = ChartBuilder::on(panel_area)
                .margin_left(10)
                .margin_right(30)
                .margin_top(8)
                .margin_bottom(if last { 4 } else { 8 })
                .x_label_area_size(if last { x_area } else { 0 })
                .y_label_area_size(110)
                .build_cartesian_2d(self.x.clone(), self.ys[i].clone())?;
            let n_labels = if i == 0 { 6 } else { 4 };
            let (fx, fy) =
                (tick_formatter(&self.x, X_LABELS), tick_formatter(&self.ys[i], n_labels));
            let mut mesh = chart.configure_mesh();
            house_mesh(&mut mesh);
            mesh.y_labels(n_labels)
                .y_desc(names[i].1)
                .x_label_formatter(&fx)
                .y_label_formatter(&fy);
            if last {
                mesh.x_desc("time since start of data (h)");
            }
            mesh.draw()?;
            draw_line(&mut chart, panel, colour(i).stroke_width(2), false)?;
        }
        Ok(None)
    }
}

/// `v` with `sig` significant digits, without an exponent for the usual magnitudes.
fn format_sig(v: f64, sig: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{:.*e}", (sig - 1).max(0) as usize, v);
    }
    let decimals = (sig - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648_examples() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn viridis_ends_are_the_table_ends() {
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
    }

    #[test]
    fn constant_extent_is_padded() {
        let r = Extent::of([5.0, 5.0]).padded(0.1).unwrap();
        assert!(r.start < 5.0 && r.end > 5.0);
        let r = Extent::of([0.0]).padded(0.1).unwrap();
        assert_eq!(r, -1.0..1.0);
        assert!(Extent::of([f64::NAN]).padded(0.1).is_none());
    }

    #[test]
    fn nan_breaks_a_line_into_segments() {
        let s = finite_segments(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0], 1.0);
        assert_eq!(s, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn locate_finds_the_bracketing_cell() {
        let edges = cell_edges(&[0.0, 1.0, 2.0]);
        assert_eq!(edges, vec![-0.5, 0.5, 1.5, 2.5]);
        assert_eq!(Heat::locate(&edges, -0.5), Some(0));
        assert_eq!(Heat::locate(&edges, 0.7), Some(1));
        assert_eq!(Heat::locate(&edges, 2.5), Some(2));
        assert_eq!(Heat::locate(&edges, 2.6), None);
    }

    #[test]
    fn tick_labels_hide_float_noise() {
        assert_eq!(tick_label(&0.30000000000000004), "0.3");
        assert_eq!(tick_label(&-0.0), "0");
        assert_eq!(tick_label(&150.0), "150");
        assert_eq!(format_sig(9.4412, 3), "9.44");
        assert_eq!(format_sig(196.88, 3), "197");
    }
}
