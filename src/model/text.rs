//! Designs in one line of text, for summaries and messages.

use super::{Design, DesignVar};

/// A design in one line with its numbers as given, e.g. `d 20 m, Pg 700 kW, nu 31.215 m3`.
pub fn design_numbers(design: &Design) -> String {
    DesignVar::ALL
        .map(|var| {
            format!("{} {} {}", var.symbol(), crate::input::number(design[var]), var.unit_ascii())
        })
        .join(", ")
}

/// A design in one line, e.g. `d 20.000 m, Pg 700.0 kW, nu 31.215 m3` (nu is each tank's).
pub fn design_human(design: &Design) -> String {
    DesignVar::ALL
        .map(|var| format!("{} {} {}", var.symbol(), var.format(design[var]), var.unit_ascii()))
        .join(", ")
}
