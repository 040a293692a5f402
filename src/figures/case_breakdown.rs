//! The study's power breakdown: each case's mean generated power against its two mean pumping
//! terms, as bars, one per case, in three stacked panels.

use std::ops::Range;
use std::path::Path;

use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::breakdown::{PowerTrace, TERMS};
use super::data::{Extent, check_len, check_range};
use super::render::{Area, DrawResult, Figure, Raster, render};
use super::style::{
    AXIS, AXIS_TITLE_PX, NOTE_PX, colour, format_sig, house_mesh, notes, text_style,
    tick_formatter, titled,
};
use super::{BREAKDOWN_SIZE_PX, FigureError};

/// Every case's power breakdown side by side: for each trace (a case of the study), the mean
/// over its finite steps of generated power P_OCT, of pumping to hold depth P_HD and of
/// pumping to change depth P_CD, in kW, as one bar per case in each of three stacked panels
/// (pumping is 100-1000 times smaller than generation, so each term has its own axis). The
/// generated-power panel marks each case's rated power Pg (`generator_rating_kw`, left out
/// when it is not finite and positive) with a dashed line over its bar, labelled with the
/// share of steps the generator is at it ("Pg 522.7 kW (2.1% of steps)"); a note gives each
/// case's pumping as a share of its generation. Each case keeps its colour (the palette's, in order) in all three panels; the
/// cases are named under the bottom panel (`trace.label`). Writes `power_breakdown.png` and
/// `power_breakdown.svg` in `dir`.
///
/// Errors: no case, or no finite value in any ([`FigureError::Empty`]); a series not as long
/// as its `time_h` ([`FigureError::LengthMismatch`]); more than [`MAX_CASES`] cases
/// ([`FigureError::Invalid`]).
pub fn power_breakdown_cases(dir: &Path, cases: &[PowerTrace<'_>]) -> Result<(), FigureError> {
    if cases.len() > MAX_CASES {
        return Err(FigureError::Invalid {
            figure: FIG,
            message: format!("{} cases are more than the {MAX_CASES} it draws", cases.len()),
        });
    }
    let bars = cases.iter().map(CaseBars::of).collect::<Result<Vec<_>, _>>()?;
    if bars.iter().all(|b| b.means_kw.iter().all(Option::is_none)) {
        return Err(FigureError::Empty { figure: FIG });
    }
    let mut ys = Vec::with_capacity(TERMS.len());
    for term in 0..TERMS.len() {
        let mut e = Extent::of(bars.iter().filter_map(|b| b.means_kw[term]));
        e.include(0.0);
        if term == 0 {
            bars.iter().filter_map(|b| b.rated_kw).for_each(|r| e.include(r));
        }
        // Room above the tallest bar for its label (and the rating's).
        let y = e.padded_from_zero(0.25);
        check_range(FIG, "power", &y)?;
        ys.push(y);
    }
    render(dir, &CaseBreakdown { bars, ys })
}

/// The most cases the figure draws (each needs its own bar's width for its labels).
pub const MAX_CASES: usize = 8;

const FIG: &str = "power_breakdown";

/// One case's bars.
#[derive(Debug, Clone, PartialEq)]
struct CaseBars {
    label: String,
    /// The mean of each term of [`TERMS`] over its finite steps, kW (`None` without any).
    means_kw: [Option<f64>; 3],
    /// The rated power Pg, kW, when it can be drawn.
    rated_kw: Option<f64>,
    /// The share of the finite steps whose generated power is at the rating, in [0, 1].
    at_rating: Option<f64>,
}

impl CaseBars {
    fn of(trace: &PowerTrace<'_>) -> Result<CaseBars, FigureError> {
        let series = [trace.generated_kw, trace.hold_pump_kw, trace.change_pump_kw];
        let mut means_kw = [None; 3];
        for ((term, values), mean) in TERMS.iter().zip(series).zip(&mut means_kw) {
            let what = || format!("{} of {}", term.0, trace.label);
            check_len(FIG, what, trace.time_h.len(), values.len())?;
            let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
            *mean = (!finite.is_empty()).then(|| finite.iter().sum::<f64>() / finite.len() as f64);
        }
        let rated_kw = Some(trace.generator_rating_kw).filter(|p| p.is_finite() && *p > 0.0);
        let generated = trace.generated_kw.iter().filter(|v| v.is_finite());
        let at_rating = rated_kw.zip(means_kw[0]).map(|(rated, _)| {
            // P_OCT = Pg exactly when it saturates; the tolerance keeps rounding there.
            let at = generated.clone().filter(|&&p| p >= rated * (1.0 - 1e-9)).count();
            at as f64 / generated.count() as f64
        });
        Ok(CaseBars { label: trace.label.to_string(), means_kw, rated_kw, at_rating })
    }

    /// Pumping's share of generation, when both are known and generation is positive.
    fn pumping_share(&self) -> Option<f64> {
        match self.means_kw {
            [Some(g), Some(h), Some(c)] if g > 0.0 => Some((h + c) / g),
            _ => None,
        }
    }
}

struct CaseBreakdown {
    bars: Vec<CaseBars>,
    /// Each panel's power axis, kW.
    ys: Vec<Range<f64>>,
}

/// Half a bar's width, in cases (a case's slot is 1 wide).
const HALF_BAR: f64 = 0.3;

/// `0.047%`, `1.2%`: a share with three significant digits.
fn percent(share: f64) -> String {
    format!("{}%", format_sig(100.0 * share, 3))
}

impl CaseBreakdown {
    /// The notes under the title: what a bar is, and each case's pumping against generation.
    fn notes(&self) -> Vec<String> {
        let mut lines = vec![
            "Bars: each case's mean over the record's steps; dashed: its rating Pg, with the \
             share of steps the generator is at it."
                .to_string(),
        ];
        let shares: Vec<String> = self
            .bars
            .iter()
            .filter_map(|b| b.pumping_share().map(|s| format!("{} {}", b.label, percent(s))))
            .collect();
        if !shares.is_empty() {
            lines.push(format!("Pumping (P_HD + P_CD) against generation: {}.", shares.join(", ")));
        }
        lines
    }

    /// The cases' slots: case k at k, from -0.5 to n - 0.5.
    fn x(&self) -> Range<f64> {
        -0.5..self.bars.len() as f64 - 0.5
    }

    fn draw_panel(&self, area: &Area<'_>, term: usize) -> DrawResult<()> {
        let last = term == TERMS.len() - 1;
        let x_area = if last { 48 } else { 0 };
        let y = self.ys[term].clone();
        let mut chart = ChartBuilder::on(area)
            .margin_left(10)
            .margin_right(30)
            .margin_top(8)
            .margin_bottom(if last { 4 } else { 10 })
            .x_label_area_size(x_area)
            .y_label_area_size(110)
            .build_cartesian_2d(self.x(), y.clone())?;
        let n_labels = if term == 0 { 6 } else { 4 };
        let fy = tick_formatter(&y, n_labels);
        let mut mesh = chart.configure_mesh();
        house_mesh(&mut mesh);
        mesh.disable_x_mesh().x_labels(0).y_labels(n_labels).y_desc(TERMS[term].1);
        mesh.y_label_formatter(&fy).draw()?;
        let value_style = text_style(NOTE_PX + 1).pos(Pos::new(HPos::Center, VPos::Bottom));
        for (k, bar) in self.bars.iter().enumerate() {
            let at = k as f64;
            let Some(mean) = bar.means_kw[term] else {
                chart.draw_series(std::iter::once(Text::new(
                    "no data",
                    (at, 0.0),
                    value_style.clone(),
                )))?;
                continue;
            };
            let corners = [(at - HALF_BAR, 0.0), (at + HALF_BAR, mean)];
            chart.draw_series(std::iter::once(Rectangle::new(corners, colour(k).filled())))?;
            let label = format!("{} kW", format_sig(mean, 3));
            chart.draw_series(std::iter::once(
                EmptyElement::at((at, mean)) + Text::new(label, (0, -4), value_style.clone()),
            ))?;
            if let (0, Some(rated)) = (term, bar.rated_kw) {
                let line = vec![(at - HALF_BAR - 0.05, rated), (at + HALF_BAR + 0.05, rated)];
                chart.draw_series(std::iter::once(DashedPathElement::new(
                    line,
                    7,
                    5,
                    AXIS.stroke_width(2),
                )))?;
                let share =
                    bar.at_rating.map_or(String::new(), |s| format!(" ({} of steps)", percent(s)));
                let label = format!("Pg {} kW{share}", format_sig(rated, 4));
                chart.draw_series(std::iter::once(
                    EmptyElement::at((at, rated)) + Text::new(label, (0, -6), value_style.clone()),
                ))?;
            }
        }
        if last {
            // The cases' names under their bars, in pixels of `area`.
            let (bx, by) = area.get_base_pixel();
            let style = text_style(AXIS_TITLE_PX).pos(Pos::new(HPos::Center, VPos::Top));
            for (k, bar) in self.bars.iter().enumerate() {
                let (px, py) = chart.backend_coord(&(k as f64, y.start));
                area.draw(&Text::new(bar.label.clone(), (px - bx, py - by + 12), style.clone()))?;
            }
        }
        Ok(())
    }
}

impl Figure for CaseBreakdown {
    const STEM: &'static str = "power_breakdown";

    fn size(&self) -> (u32, u32) {
        BREAKDOWN_SIZE_PX
    }

    fn draw(&self, root: &Area<'_>) -> DrawResult<Vec<Raster>> {
        let body = titled(root, "Mean generated power and pumping power of each case")?;
        let area = notes(&body, &self.notes())?;
        let (_, h) = area.dim_in_pixel();
        let panel_h = h.saturating_sub(48) as i32;
        let (top, rest) = area.split_vertically(panel_h * 2 / 5);
        let (mid, bottom) = rest.split_vertically(panel_h * 3 / 10);
        for (term, panel) in [top, mid, bottom].iter().enumerate() {
            self.draw_panel(panel, term)?;
        }
        Ok(Vec::new())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace<'a>(label: &'a str, t: &'a [f64], g: &'a [f64], h: &'a [f64]) -> PowerTrace<'a> {
        PowerTrace {
            label,
            generator_rating_kw: 100.0,
            time_h: t,
            generated_kw: g,
            hold_pump_kw: h,
            change_pump_kw: h,
        }
    }

    #[test]
    fn a_cases_bars_are_its_means_and_the_share_at_its_rating() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let bars = CaseBars::of(&trace(
            "Case I",
            &t,
            &[100.0, 50.0, f64::NAN, 100.0],
            &[0.1, 0.3, 0.2, 0.2],
        ))
        .unwrap();
        assert_eq!(bars.means_kw, [Some(250.0 / 3.0), Some(0.2), Some(0.2)]);
        assert_eq!((bars.rated_kw, bars.at_rating), (Some(100.0), Some(2.0 / 3.0)));
        let share = bars.pumping_share().unwrap();
        assert!((share - 0.4 / (250.0 / 3.0)).abs() < 1e-15);
        let none = CaseBars::of(&trace("Case II", &t, &[f64::NAN; 4], &[0.0; 4])).unwrap();
        assert_eq!((none.means_kw[0], none.at_rating, none.pumping_share()), (None, None, None));
        assert!(CaseBars::of(&trace("Case III", &t, &[1.0; 3], &[0.0; 4])).is_err());
    }
}
