//! The map's colours: the scale of the values (viridis, or RdBu about 0 for a signed quantity
//! with values of both signs), the skip reasons' colours and the "no value" hatch.

use std::ops::Range;

use plotters::style::RGBColor;

use super::FIG;
use crate::figures::FigureError;
use crate::figures::data::{Extent, check_range};
use crate::figures::heatmap::{sample, viridis};
use crate::figures::style::Decade;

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
pub(super) const NO_VALUE_FILL: RGBColor = RGBColor(255, 255, 255);
pub(super) const NO_VALUE_HATCH: RGBColor = RGBColor(150, 150, 150);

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

pub(super) fn skip_colour(reason: usize) -> RGBColor {
    SKIP_COLOURS[reason % SKIP_COLOURS.len()]
}

/// How one cell is filled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Fill {
    Colour(RGBColor),
    /// Computed, but without a finite value: hatched.
    NoValue,
}

/// The colour scale of the finite values.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Scale {
    /// The values at the bar's two ends, in the layer's unit.
    pub range: Range<f64>,
    diverging: bool,
    /// The power of ten the bar's ticks are in.
    pub decade: Decade,
    /// Values beyond the range, drawn in its end colours ([`Scale::of`]'s outliers).
    pub clipped: usize,
}

/// The scale spans the values' 2nd to 98th percentiles when their full extent is more than
/// this many times wider: a few outliers (a gain over a near-zero power, say) would otherwise
/// wash every other cell into one colour.
const OUTLIER_SPAN: f64 = 4.0;
/// The percentiles of that clipped scale.
const CLIP_PERCENTILES: (f64, f64) = (0.02, 0.98);

impl Scale {
    /// The scale of `values` (finite ones; `None` without any): their extent, or their 2nd to
    /// 98th percentiles when outliers make the extent [`OUTLIER_SPAN`] times wider. `signed`:
    /// the scale follows the values' sign, diverging and symmetric about 0 only when both
    /// signs occur, else sequential from 0 to the farthest value (a gain of every site ≥ 0
    /// runs from 0 up, not from −100).
    pub(super) fn of(
        values: impl Iterator<Item = f64>,
        signed: bool,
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
        let (Some(lo), Some(hi), Some(magnitude)) = (extent.lo, extent.hi, extent.magnitude())
        else {
            return Ok(None);
        };
        // The sign of every value, the clipped ones too: one negative outlier still makes
        // the map's zero a middle.
        let both_signs =
            sorted.first().is_some_and(|&v| v < 0.0) && sorted.last().is_some_and(|&v| v > 0.0);
        let diverging = signed && both_signs;
        let range = if diverging {
            -magnitude..magnitude
        } else if signed && hi <= 0.0 && lo < 0.0 {
            lo..0.0
        } else if signed {
            0.0..if hi > 0.0 { hi } else { 1.0 }
        } else {
            extent.padded(0.0).ok_or(FigureError::Empty { figure: FIG })?
        };
        check_range(FIG, "value", &range)?;
        let top = range.start.abs().max(range.end.abs());
        let decade =
            if (1e-2..1e4).contains(&top) { Decade { exponent: 0 } } else { Decade::of(Some(top)) };
        Ok(Some(Scale { range, diverging, decade, clipped }))
    }

    pub(super) fn colour(&self, v: f64) -> RGBColor {
        let t = (v - self.range.start) / (self.range.end - self.range.start);
        if self.diverging { sample(&RDBU, t, 0.5) } else { viridis(t) }
    }

    /// The bar's range in its tick unit (the mantissas of the decade).
    pub(super) fn ticks_range(&self) -> Range<f64> {
        let f = self.decade.factor();
        self.range.start * f..self.range.end * f
    }

    /// The colour bar's title: `quantity` with the decade put in its unit's parentheses.
    pub(super) fn title(&self, quantity: &str) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_outliers_do_not_wash_out_the_scale() {
        let mut values: Vec<f64> = (0..100).map(f64::from).collect();
        let plain = Scale::of(values.iter().copied(), false).unwrap().unwrap();
        assert_eq!((plain.range.clone(), plain.clipped), (0.0..99.0, 0));
        values.push(5000.0);
        let clipped = Scale::of(values.iter().copied(), false).unwrap().unwrap();
        assert_eq!((clipped.range.clone(), clipped.clipped), (2.0..98.0, 4));
        let signed = Scale::of(values.iter().copied(), true).unwrap().unwrap();
        assert_eq!((signed.range.clone(), signed.diverging), (0.0..98.0, false));
        values.push(-1.0);
        let diverging = Scale::of(values.iter().copied(), true).unwrap().unwrap();
        assert_eq!((diverging.range.clone(), diverging.diverging), (-98.0..98.0, true));
        // Three values: no percentile to clip at.
        let few = Scale::of([0.0, 1.0, 1000.0].into_iter(), false).unwrap().unwrap();
        assert_eq!((few.range.clone(), few.clipped), (0.0..1000.0, 0));
    }

    /// Issue 30: the planning-gain map (every value ≥ 0) had a −100..100 diverging scale.
    #[test]
    fn a_signed_scale_of_values_of_one_sign_is_sequential_from_zero() {
        let gains = [3.0, 17.1, 19.9, 100.0, 42.0];
        let up = Scale::of(gains.into_iter(), true).unwrap().unwrap();
        assert_eq!((up.range.clone(), up.diverging), (0.0..100.0, false));
        assert_eq!(up.colour(0.0), viridis(0.0));
        assert_eq!(up.colour(100.0), viridis(1.0));
        let down = Scale::of(gains.into_iter().map(|g| -g), true).unwrap().unwrap();
        assert_eq!((down.range.clone(), down.diverging), (-100.0..0.0, false));
        let zeros = Scale::of([0.0, 0.0, 4.0].into_iter(), true).unwrap().unwrap();
        assert_eq!(zeros.range, 0.0..4.0);
        let nothing = Scale::of([0.0, 0.0].into_iter(), true).unwrap().unwrap();
        assert_eq!((nothing.range.clone(), nothing.diverging), (0.0..1.0, false));
        let both = Scale::of([-3.0, 100.0].into_iter(), true).unwrap().unwrap();
        assert_eq!((both.range.clone(), both.diverging), (-100.0..100.0, true));
        assert_eq!(both.colour(0.0), RGBColor(0xf7, 0xf7, 0xf7));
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
}
