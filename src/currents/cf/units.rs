//! CF units of velocity and depth, and the direction (`positive`) of a vertical axis.

use super::CfError;
use crate::input::echo;

/// `units` lowercased, whitespace runs made one space, no space around `/`.
fn normalize_units(units: &str) -> String {
    units
        .to_lowercase()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace(" /", "/")
        .replace("/ ", "/")
}

/// Whether `rest` (what follows a length in normalized units) means "per second": ` s-1`,
/// `.s-1`, ` s^-1`, ` s**-1` (also with `sec` or `second`), `/s`, `/sec`, `/second`, ` per
/// second`.
fn is_per_second(rest: &str) -> bool {
    const SECOND: [&str; 3] = ["s", "sec", "second"];
    let power = |s: &str| {
        SECOND.iter().any(|base| {
            s.strip_prefix(base).is_some_and(|exp| matches!(exp, "-1" | "^-1" | "**-1"))
        })
    };
    let per = |s: &str| s.strip_prefix("per ").is_some_and(|base| SECOND.contains(&base));
    match rest.split_at_checked(1) {
        Some((" ", s)) => power(s) || per(s),
        Some((".", s)) => power(s),
        Some(("/", s)) => SECOND.contains(&s),
        _ => false,
    }
}

/// Names of the metre, the centimetre and the millimetre, with their factors to metres.
const LENGTHS: [(&[&str], f64); 3] = [
    (&["m", "meter", "meters", "metre", "metres"], 1.0),
    (&["cm", "centimeter", "centimeters", "centimetre", "centimetres"], 0.01),
    (&["mm", "millimeter", "millimeters", "millimetre", "millimetres"], 0.001),
];

/// The factor from velocity `units` to m/s, and a note when it was assumed.
///
/// Reads metres, centimetres and millimetres per second in their usual spellings (`m s-1`,
/// `m/s`, `m s^-1`, `m.s-1`, `m s**-1`, `ms-1`, `meters/second`, `metres per second`, `m sec-1`,
/// `cm/s`, `mm s-1`, ...), case-insensitive, whitespace normalized. Missing units give 1 with a
/// note. Anything else (knots, `m`, `1`) is refused.
pub fn velocity_factor(units: Option<&str>) -> Result<(f64, Option<&'static str>), CfError> {
    let Some(text) = units else {
        return Ok((1.0, Some("no units attribute: m/s assumed")));
    };
    let normalized = normalize_units(text);
    if normalized == "ms-1" {
        return Ok((1.0, None));
    }
    for (names, factor) in LENGTHS {
        if names.iter().any(|name| normalized.strip_prefix(name).is_some_and(is_per_second)) {
            return Ok((factor, None));
        }
    }
    Err(CfError::VelocityUnits(echo(text)))
}

/// Names of pressure units, which a depth coordinate sometimes carries instead of a length.
const PRESSURES: [&str; 9] =
    ["dbar", "dbars", "decibar", "decibars", "db", "bar", "mbar", "pa", "hpa"];

/// The factor from depth `units` to metres, and a note when it was assumed.
///
/// Reads m, meter(s), metre(s) (1), cm and centimeter(s) (0.01), km and kilometer(s) (1000),
/// case-insensitive. Missing units give 1 with a note. Pressure (dbar, decibar) is refused: it
/// is not depth. Anything else is refused.
pub fn depth_factor(units: Option<&str>) -> Result<(f64, Option<&'static str>), CfError> {
    let Some(text) = units else {
        return Ok((1.0, Some("no units attribute: m assumed")));
    };
    let normalized = normalize_units(text);
    let kilometres = (&["km", "kilometer", "kilometers", "kilometre", "kilometres"][..], 1000.0);
    let lengths = [LENGTHS[0], LENGTHS[1], kilometres];
    if let Some((_, factor)) =
        lengths.iter().find(|(names, _)| names.contains(&normalized.as_str()))
    {
        return Ok((*factor, None));
    }
    let reason = if PRESSURES.contains(&normalized.as_str()) {
        "are pressure, not depth: octcd reads depth as a length (m)"
    } else {
        "are not a depth unit octcd reads (m, cm or km)"
    };
    Err(CfError::DepthUnits { units: echo(text), reason })
}

/// The direction of a vertical coordinate's increasing values (CF `positive`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Positive {
    /// Values increase upward (heights; depths are negative).
    Up,
    /// Values increase downward (depths).
    Down,
}

/// Reads a CF `positive` attribute: `up` or `down`, case-insensitive, trimmed.
pub fn positive(value: &str) -> Result<Positive, CfError> {
    let trimmed = value.trim();
    if trimmed.eq_ignore_ascii_case("up") {
        Ok(Positive::Up)
    } else if trimmed.eq_ignore_ascii_case("down") {
        Ok(Positive::Down)
    } else {
        Err(CfError::Positive(echo(value)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_spellings() {
        let m_s = [
            "m s-1",
            "m/s",
            "m s^-1",
            "m.s-1",
            "m s**-1",
            "ms-1",
            "meter/second",
            "meters/second",
            "metre/second",
            "metres per second",
            "meter second-1",
            "meters second-1",
            "m sec-1",
            "m/sec",
            "M S-1",
            "  m   s-1 ",
            "m / s",
            "m\ts-1",
            "meters per second",
            "M/S",
        ];
        for units in m_s {
            assert_eq!(velocity_factor(Some(units)), Ok((1.0, None)), "{units}");
        }
        let cm_s = [
            "cm s-1",
            "cm/s",
            "centimeters/second",
            "centimetres per second",
            "cm.s-1",
            "cm sec-1",
            "cm/sec",
            "CM S-1",
            "cm s^-1",
        ];
        for units in cm_s {
            assert_eq!(velocity_factor(Some(units)), Ok((0.01, None)), "{units}");
        }
        for units in ["mm s-1", "mm/s", "millimeters/second", "millimetres per second"] {
            assert_eq!(velocity_factor(Some(units)), Ok((0.001, None)), "{units}");
        }
        assert_eq!(velocity_factor(None), Ok((1.0, Some("no units attribute: m/s assumed"))));
    }

    #[test]
    fn other_velocity_units_are_refused() {
        assert_eq!(
            velocity_factor(Some("knots")).map_err(|e| e.to_string()),
            Err("units `knots` are not a velocity unit octcd reads (m s-1, cm s-1 or mm s-1)"
                .to_string())
        );
        for units in
            ["m", "1", "degrees", "", "m s-2", "km/s", "cms-1", "m/s/s", "s-1", "m\u{1b}[2J/s"]
        {
            assert!(velocity_factor(Some(units)).is_err(), "{units}");
        }
        let message = velocity_factor(Some("m\u{1b}[2J")).map_err(|e| e.to_string());
        assert!(message.is_err_and(|m| m.contains("\\u{1b}") && !m.contains('\u{1b}')));
    }

    #[test]
    fn depth_units() {
        for units in ["m", "meter", "meters", "metre", "metres", "M", " Meters "] {
            assert_eq!(depth_factor(Some(units)), Ok((1.0, None)), "{units}");
        }
        for units in ["cm", "centimeters", "centimetre"] {
            assert_eq!(depth_factor(Some(units)), Ok((0.01, None)), "{units}");
        }
        for units in ["km", "kilometers", "kilometre"] {
            assert_eq!(depth_factor(Some(units)), Ok((1000.0, None)), "{units}");
        }
        assert_eq!(depth_factor(None), Ok((1.0, Some("no units attribute: m assumed"))));
        for units in ["dbar", "decibar", "DBAR"] {
            let message = depth_factor(Some(units)).map_err(|e| e.to_string());
            assert_eq!(
                message,
                Err(format!(
                    "units `{units}` are pressure, not depth: octcd reads depth as a length (m)"
                ))
            );
        }
        for units in ["1", "level", "ft", "", "m s-1"] {
            let message = depth_factor(Some(units)).map_err(|e| e.to_string());
            assert_eq!(
                message,
                Err(format!("units `{units}` are not a depth unit octcd reads (m, cm or km)"))
            );
        }
    }

    #[test]
    fn positive_values() {
        assert_eq!(positive("up"), Ok(Positive::Up));
        assert_eq!(positive(" Down "), Ok(Positive::Down));
        assert_eq!(positive("DOWN"), Ok(Positive::Down));
        assert_eq!(
            positive("sideways").map_err(|e| e.to_string()),
            Err("positive `sideways` is neither up nor down".to_string())
        );
        assert!(positive("").is_err());
    }
}
