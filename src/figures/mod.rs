//! The study's figures: plain data in, `<stem>.png` and `<stem>.svg` out.
//!
//! Every function here takes plain numbers (plus a [`CurrentField`] for the heatmap and the
//! resource), draws the
//! figure once, as SVG, with plotters, then rasterises that SVG with `resvg` into the PNG, and
//! only when both are complete writes the two files through [`crate::output::write_atomically`]:
//! a failed drawing leaves no file and an interrupted run leaves no half-written one. The PNG is
//! the SVG's own rendering, so its text is laid out as in the SVG (kerning and glyph spacing
//! by `resvg`'s text shaper, not by plotters' bitmap text).
//!
//! Text uses the DejaVu Sans font embedded in the binary (the `dejavu` crate), registered with
//! plotters (for measuring text while laying out) and loaded into `resvg`'s font database (for
//! drawing it): no system fonts are needed or read. The SVG names the family list
//! `"DejaVu Sans, sans-serif"`, so a viewer with DejaVu Sans draws the SVG as the PNG, one
//! without it falls back to its own sans-serif.
//!
//! **Units.** Power-to-weight ratios P/m_t are passed and drawn in **kW/kg**, the unit of the
//! tables (`summary.md`, `cases.csv`) and of docs/model.md §7. Since the values are near 5e-4 kW/kg,
//! an axis of P/m_t shows the mantissa and says the power of ten in its title, e.g.
//! "P/m_t (10⁻⁴ kW/kg)": a tick at 5.15 is the tables' 5.15e-4. Relative quantities (the
//! sensitivity, the optimizers' gaps) are in percent, as the tables' "gap to best (%)".
//!
//! Input rules shared by all figures:
//!
//! - non-finite values (NaN, ±inf) are skipped; a line is broken where they were;
//! - a figure with no finite point at all is [`FigureError::Empty`];
//! - a constant series (all x or all y equal) is drawn on a padded axis range;
//! - inputs that must be equally long and are not are [`FigureError::LengthMismatch`];
//! - nothing panics on bad input: every case is an error or a drawing.
//!
//! The figures and what each answers:
//!
//! | function | file stem | question |
//! |---|---|---|
//! | [`sensitivity`] | `sensitivity` | how much does P/m_t change with each design variable, and which one dominates? |
//! | [`resource`] | `resource` | how fast is the water at each depth, how often, and where is the operating band? |
//! | [`power_to_weight_hourly`] | `power_to_weight_hourly` | where in time (step by step: hourly, 15-minute) does each co-design step gain or lose? |
//! | [`depth_path`] | `depth_path` | where does each case fly, in which water, and in which steps do the cases part? |
//! | [`convergence`] | `convergence` | how fast, in solves and in seconds, does each optimizer get close to the best? |
//! | [`power_breakdown`] | `power_breakdown` | what does pumping cost against generation, and how often is the generator at its rating? |
//! | [`power_breakdown_cases`] | `power_breakdown` | the same for every case of a study, side by side: each case's mean generation against its mean pumping, and its share of steps at the rating |
//! | [`map`] | the layer's stem, e.g. `map_power_to_weight` | across a region, where is the quantity (a site's best P/m_t, a gain) high, which water columns were skipped and why, and where are the best sites? |
//! | [`certify`] | `certify` | how did branch and bound close the gap to its tolerance, and how did it cut the box around the best design? |
//!
//! ```no_run
//! use octcd::figures::{self, Series};
//! let dir = std::path::Path::new("results");
//! let rotor = Series {
//!     label: "rotor diameter d".into(),
//!     x: vec![-10.0, 0.0, 10.0],
//!     y: vec![3.6e-4, 4.35e-4, 5.06e-4],
//! };
//! // P/m_t of the base design, kW/kg: the sweep is drawn relative to it, in percent.
//! figures::sensitivity(dir, "the base design", 4.3454e-4, &[rotor]).unwrap(); // sensitivity.png, .svg
//! ```

use std::path::PathBuf;

#[cfg(doc)]
use crate::field::CurrentField;

mod breakdown;
mod case_breakdown;
mod certify;
mod convergence;
mod data;
mod depth_path;
mod font;
mod heatmap;
mod hourly;
mod map;
mod render;
mod resource;
mod sensitivity;
mod style;

pub use breakdown::{PowerTrace, power_breakdown};
pub use case_breakdown::{MAX_CASES, power_breakdown_cases};
pub use certify::{BoundStep, CertifyBest, CertifySearch, LeafRect, certify, certify_as};
pub use convergence::{ConvergenceRun, GAP_FLOOR_PERCENT, convergence};
pub use depth_path::depth_path;
pub use hourly::{HourlyCase, power_to_weight_hourly};
pub use map::{MapLayer, map};
pub use resource::{RESOURCE_PERCENTILES, resource};
pub use sensitivity::sensitivity;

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
    /// plotters, resvg or the PNG encoder reported an error while drawing or encoding.
    #[error("figure `{figure}`: drawing failed: {message}")]
    Draw {
        /// The figure's file stem.
        figure: &'static str,
        /// The drawing library's message.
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

/// Pixel size of the line figures with one row of panels (sensitivity, convergence, certify).
pub const LINE_FIGURE_SIZE_PX: (u32, u32) = (1400, 700);
/// Width of the stacked-panel figures (hourly, depth path, breakdown); their height grows with
/// the number of panels.
pub const STACKED_FIGURE_WIDTH_PX: u32 = 1200;
/// Pixel size of the resource figure (speed against depth).
pub const RESOURCE_SIZE_PX: (u32, u32) = (1100, 900);
/// Pixel size of the three-panel power breakdown.
pub const BREAKDOWN_SIZE_PX: (u32, u32) = (STACKED_FIGURE_WIDTH_PX, 900);

impl From<FigureError> for crate::error::Error {
    /// A figure's failure as the commands report it: a failed write names its file, anything
    /// else is a failure of the drawing.
    fn from(e: FigureError) -> Self {
        match e {
            FigureError::Io { path, message } => {
                crate::error::Error::io(path.display(), std::io::Error::other(message))
            }
            other => crate::error::Error::Failed(other.to_string()),
        }
    }
}
