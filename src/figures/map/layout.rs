//! The map's pixel layout: the plot true to the ground's aspect, the colour bar and the
//! legend beside it, sized from the measured text.

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::{FIG, Map};
use crate::figures::FigureError;
use crate::figures::font::FONT;
use crate::figures::style::{AXIS_TITLE_PX, LEGEND_PX, NOTE_PX, TICK_PX, TITLE_PX, tick_formatter};

/// The plot's largest size, pixels; the ground's aspect decides which side is full.
pub(super) const PLOT_MAX_PX: (u32, u32) = (860, 720);
/// The figure's narrowest width, pixels, so a long title fits over a narrow map.
pub(super) const MIN_FIGURE_W: u32 = 1000;
/// Space for the title strip and its margin above the body, pixels.
pub(super) const TITLE_H: u32 = 60;
/// Left of the plot: the latitude labels and axis title, pixels.
pub(super) const Y_AREA: u32 = 124;
/// Below the plot: the longitude labels and axis title, pixels.
pub(super) const X_AREA: u32 = 66;
/// Between the plot and the colour bar, pixels.
pub(super) const GAP_W: u32 = 48;
/// Outer margins, pixels.
pub(super) const MARGIN: u32 = 18;
/// The colour bar's width and shortest height, pixels.
pub(super) const BAR_W: u32 = 26;
pub(super) const BAR_MIN_H: u32 = 220;
/// Between the colour bar and the legend below it, pixels.
pub(super) const BAR_GAP_H: u32 = 36;
/// One legend row, pixels.
pub(super) const ROW_H: u32 = 28;
/// The legend swatch's size, pixels.
pub(super) const SWATCH: (u32, u32) = (30, 18);
/// Tick labels asked of the colour bar.
pub(super) const BAR_LABELS: usize = 6;

/// The figure's pixel layout (see [`Map::layout`]).
#[derive(Debug, Clone, Copy)]
pub(super) struct Layout {
    pub size: (u32, u32),
    /// The plot's cells area, pixels.
    pub plot: (u32, u32),
    /// The content's left edge (the latitude labels' area), pixels.
    pub left: u32,
    /// The colour bar's width with its ticks and title, pixels.
    pub bar_col_w: u32,
    /// The colour bar's strip height, pixels.
    pub bar_h: u32,
}

impl Map<'_> {
    /// The colour bar's tick labels (in its tick unit), as plotters will place them.
    fn bar_tick_labels(&self) -> Vec<String> {
        let Some(scale) = &self.scale else { return Vec::new() };
        let range = scale.ticks_range();
        let format = tick_formatter(&range, BAR_LABELS);
        RangedCoordf64::from(range).key_points(BAR_LABELS).iter().map(format).collect()
    }

    /// Sizes and positions, from the aspect and the measured legend text.
    pub(super) fn layout(&self) -> Result<Layout, FigureError> {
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
        let bar_col_w = 14 + BAR_W + 8 + tick_w + 14 + AXIS_TITLE_PX + 16;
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
        let bar_title_w = measure(&bar_title, AXIS_TITLE_PX)?;
        let bar_min = BAR_MIN_H.max(bar_title_w + 40);
        let bar_h = plot.1.saturating_sub(below_h).max(bar_min);
        let body_h = (plot.1 + X_AREA).max(bar_h + below_h + 12);
        let content_w = Y_AREA + plot.0 + GAP_W + right_w;
        let title_w = measure(self.layer.title, TITLE_PX)? + 2 * MARGIN;
        let mut note_w = 0;
        for line in self.notes() {
            note_w = note_w.max(measure(&line, NOTE_PX)? + 2 * MARGIN);
        }
        let width = (content_w + 2 * MARGIN).max(MIN_FIGURE_W).max(title_w).max(note_w);
        let notes_h = (NOTE_PX + 8) * self.notes().len() as u32 + 4;
        let height = TITLE_H + notes_h + body_h + MARGIN;
        Ok(Layout { size: (width, height), plot, left: (width - content_w) / 2, bar_col_w, bar_h })
    }
}
