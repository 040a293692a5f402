//! The figures' one font: the family name the SVG text uses, and the embedded DejaVu Sans
//! behind it, for plotters (which measures text while laying out) and for resvg (which draws
//! it). The house style ([`super::style`]) and the renderer ([`super::render`]) both use it.

use std::sync::{Arc, OnceLock};

use plotters::style::FontStyle;
use resvg::usvg;

use super::FigureError;

/// The font family list the SVG names: the embedded font first, so an SVG viewer with DejaVu
/// Sans installed draws what the PNG shows, then the generic family as the fallback of one
/// without it. The renderer finds the first name in its database of the embedded font alone.
pub(super) const FONT: &str = "DejaVu Sans, sans-serif";

/// Registers the embedded font with plotters once per process (plotters keeps a global font
/// table; it measures text with it while laying out legends and label areas).
pub(super) fn ensure_plotters_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok()
    });
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// resvg's font database: the embedded DejaVu Sans only, answering for its own name (the first
/// of the [`FONT`] list) and for the generic `sans-serif`, so no system font is ever looked up.
pub(super) fn font_database() -> Arc<usvg::fontdb::Database> {
    static DATABASE: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DATABASE
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(dejavu::sans::regular().to_vec());
            db.set_sans_serif_family("DejaVu Sans");
            Arc::new(db)
        })
        .clone()
}
