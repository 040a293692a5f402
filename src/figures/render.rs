//! From a figure to its two files: draw the SVG with plotters, embed its rasters as PNG
//! `<image>`s, rasterise the SVG with resvg into the PNG, then write both files.

use std::path::Path;

use base64::Engine as _;
use plotters::coord::Shift;
use plotters::prelude::*;
use resvg::tiny_skia;
use resvg::usvg;

use super::FigureError;
use super::font::{ensure_plotters_font, font_database};
use crate::output::write_atomically;

/// The drawing area every figure draws on: plotters' SVG backend writing into a string.
pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// What plotters' drawing calls return on the SVG backend.
pub(super) type DrawResult<T> = Result<T, DrawingAreaErrorKind<std::io::Error>>;

/// An RGB raster (a heatmap) placed at `pos` (pixels from the top left of the figure), `size`
/// pixels wide and high, row by row.
pub(super) struct Raster {
    pub pos: (i32, i32),
    pub size: (u32, u32),
    pub rgb: Vec<u8>,
}

/// A fill colour no figure uses: the stand-in rectangle drawn where a raster goes (plotters'
/// SVG backend would write one `<rect>` per pixel of a bitmap); each is replaced by an
/// `<image>` after drawing, the n-th stand-in by the n-th raster.
pub(super) const RASTER_STAND_IN: RGBColor = RGBColor(1, 2, 3);
const STAND_IN_SVG: &str = "fill=\"#010203\"";

/// A figure: a file stem, a size, and how to draw it.
pub(super) trait Figure {
    /// The file stem: `<stem>.svg` and `<stem>.png`.
    const STEM: &'static str;
    /// Width and height in pixels (SVG user units, PNG pixels).
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root`; returns the rasters for the stand-ins it drew, in order.
    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>>;
}

fn draw_error<E: std::fmt::Display>(figure: &'static str) -> impl Fn(E) -> FigureError {
    move |e| FigureError::Draw { figure, message: e.to_string() }
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> FigureError + '_ {
    move |e| FigureError::Io { path: path.to_path_buf(), message: e.to_string() }
}

/// Draws `figure` and writes `<stem>.svg` and `<stem>.png` in `dir` (created if missing), both
/// only after both are complete.
pub(super) fn render<F: Figure>(dir: &Path, figure: &F) -> Result<(), FigureError> {
    render_as(dir, F::STEM, figure)
}

/// [`render`] into the files `<file_stem>.svg` and `<file_stem>.png`: a figure drawn more than
/// once into one folder (one certificate figure per certified case). Errors still name the
/// figure by its own stem.
pub(super) fn render_as<F: Figure>(
    dir: &Path,
    file_stem: &str,
    figure: &F,
) -> Result<(), FigureError> {
    let stem = F::STEM;
    ensure_plotters_font()?;
    let size = figure.size();

    let mut svg = String::new();
    let rasters = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let rasters = figure.draw(&root).map_err(draw_error(stem))?;
        root.present().map_err(draw_error(stem))?;
        rasters
    };
    let svg = embed_rasters(stem, &svg, &rasters)?;
    write_pair(dir, stem, file_stem, &svg, size)
}

/// Rasterises the finished `svg` of `figure` (`size` pixels) and writes `<stem>.png` and
/// `<stem>.svg` in `dir` (created if missing), both only after both are complete: the end of
/// [`render`], and of the figures whose stem is the caller's (the sweep's maps).
pub(super) fn write_pair(
    dir: &Path,
    figure: &'static str,
    stem: &str,
    svg: &str,
    size: (u32, u32),
) -> Result<(), FigureError> {
    let png = rasterise(figure, svg, size)?;
    std::fs::create_dir_all(dir).map_err(io_error(dir))?;
    let png_path = dir.join(format!("{stem}.png"));
    write_atomically(&png_path, &png).map_err(io_error(&png_path))?;
    let svg_path = dir.join(format!("{stem}.svg"));
    write_atomically(&svg_path, svg.as_bytes()).map_err(io_error(&svg_path))?;
    Ok(())
}

/// The SVG rendered by resvg on white, as PNG bytes.
fn rasterise(stem: &'static str, svg: &str, (w, h): (u32, u32)) -> Result<Vec<u8>, FigureError> {
    let options = usvg::Options { fontdb: font_database(), ..usvg::Options::default() };
    let tree = usvg::Tree::from_str(svg, &options).map_err(draw_error(stem))?;
    let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or_else(|| FigureError::Draw {
        figure: stem,
        message: format!("cannot make a {w} x {h} pixel canvas"),
    })?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::identity(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(draw_error(stem))
}

/// PNG bytes of an RGB raster.
fn encode_rgb(stem: &'static str, raster: &Raster) -> Result<Vec<u8>, FigureError> {
    let (w, h) = raster.size;
    let bad = || FigureError::Draw {
        figure: stem,
        message: format!("a {w} x {h} raster needs {} RGB bytes", 3 * w as usize * h as usize),
    };
    if raster.rgb.len() != 3 * w as usize * h as usize {
        return Err(bad());
    }
    let rgba: Vec<u8> = raster.rgb.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect();
    let pixmap =
        tiny_skia::Pixmap::from_vec(rgba, tiny_skia::IntSize::from_wh(w, h).ok_or_else(bad)?)
            .ok_or_else(bad)?;
    pixmap.encode_png().map_err(draw_error(stem))
}

/// Replaces the n-th stand-in rectangle of `svg` by an `<image>` holding the n-th raster.
fn embed_rasters(stem: &'static str, svg: &str, rasters: &[Raster]) -> Result<String, FigureError> {
    if rasters.is_empty() {
        return Ok(svg.to_string());
    }
    let missing = || FigureError::Draw {
        figure: stem,
        message: "raster stand-in not found in the SVG".into(),
    };
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    for raster in rasters {
        let at = rest.find(STAND_IN_SVG).ok_or_else(missing)?;
        let start = rest[..at].rfind("<rect").ok_or_else(missing)?;
        let end = at + rest[at..].find("/>").ok_or_else(missing)? + 2;
        let data = base64::engine::general_purpose::STANDARD.encode(encode_rgb(stem, raster)?);
        out.push_str(&rest[..start]);
        out.push_str(&format!(
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" \
             href=\"data:image/png;base64,{data}\" xlink:href=\"data:image/png;base64,{data}\"/>",
            raster.pos.0, raster.pos.1, raster.size.0, raster.size.1
        ));
        rest = &rest[end..];
    }
    out.push_str(rest);
    // `xlink:href` (for SVG 1.1 readers) needs its namespace on the root element.
    Ok(out.replacen(
        "xmlns=\"http://www.w3.org/2000/svg\"",
        "xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\"",
        1,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stand_ins_are_replaced_in_order() {
        let svg = "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect x=\"0\" fill=\"#010203\"/>\
                   <line/><rect x=\"5\" fill=\"#010203\"/></svg>";
        let raster = |v: u8| Raster { pos: (i32::from(v), 0), size: (1, 1), rgb: vec![v; 3] };
        let out = embed_rasters("t", svg, &[raster(7), raster(9)]).unwrap();
        assert!(!out.contains("#010203"));
        let first = out.find("<image x=\"7\"").unwrap();
        let second = out.find("<image x=\"9\"").unwrap();
        assert!(first < out.find("<line/>").unwrap() && out.find("<line/>").unwrap() < second);
        assert!(out.contains("xmlns:xlink"));
        assert!(matches!(
            embed_rasters("t", svg, &[raster(1), raster(2), raster(3)]),
            Err(FigureError::Draw { .. })
        ));
    }

    #[test]
    fn a_raster_of_the_wrong_length_is_an_error() {
        let raster = Raster { pos: (0, 0), size: (2, 2), rgb: vec![0; 11] };
        assert!(matches!(encode_rgb("t", &raster), Err(FigureError::Draw { .. })));
    }

    #[test]
    fn embedded_text_is_rendered_without_system_fonts() {
        let blank = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"60\" height=\"30\"></svg>";
        let text = |family: &str| {
            format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"60\" height=\"30\">\
                 <text x=\"2\" y=\"22\" font-family=\"{family}\" font-size=\"20\">Ag</text></svg>"
            )
        };
        let blank = rasterise("t", blank, (60, 30)).unwrap();
        let named = rasterise("t", &text(super::super::font::FONT), (60, 30)).unwrap();
        // The list the figures write and the generic fallback both reach the embedded font.
        assert_ne!(blank, named);
        assert_eq!(named, rasterise("t", &text("sans-serif"), (60, 30)).unwrap());
    }
}
