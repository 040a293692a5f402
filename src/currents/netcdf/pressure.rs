//! A dolfyn ADCP file's depth from its pressure, `--depth-from-pressure` (docs/cli.md "Current
//! data", "Depth from pressure"): depth = p / (ρ g), as dolfyn's own `find_surface_from_P`
//! computes it (p in Pa from the variable's CF `units`, g = 9.81 m/s² as dolfyn takes it, ρ of
//! `--water-density`), the instrument's height above the bed `h_deploy` added for one that
//! looks up from the bed, whose bins are placed from the water depth.

use super::column::read_axis;
use super::source::{Source, Variable};
use super::{Problem, at_var, global_text, text_attr};
use crate::currents::{DEFAULT_WATER_DENSITY_KG_M3, ReadOptions};
use crate::input::{approx, echo, number};

/// The gravity dolfyn's `find_surface_from_P` divides by, m/s².
pub const DOLFYN_GRAVITY_M_S2: f64 = 9.81;

/// Pascals in one unit of a pressure's CF `units`, and the unit as named; `None` for a unit
/// octcd does not read.
fn pascals_per_unit(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "dbar" | "decibar" | "decibars" => Some(1e4),
        "pa" | "pascal" | "pascals" => Some(1.0),
        "hpa" | "mbar" | "millibar" | "millibars" => Some(100.0),
        "kpa" => Some(1e3),
        "bar" | "bars" => Some(1e5),
        _ => None,
    }
}

/// The depth over time of the instrument (looking down) or of the water (looking up from the
/// bed, `up`), m, from the file's `pressure(time)` (the module's documentation), and the note
/// that says how it was made.
pub(super) fn depth_from_pressure(
    source: &dyn Source,
    pressure: &Variable,
    up: bool,
    options: &ReadOptions,
) -> Result<(Vec<f64>, String), Problem> {
    let units = text_attr(pressure, "units").ok_or_else(|| {
        at_var(&pressure.name, "--depth-from-pressure: has no units (dbar or Pa, CF `units`)")
    })?;
    let Some(pa) = pascals_per_unit(&units) else {
        return Err(at_var(
            &pressure.name,
            format!(
                "--depth-from-pressure: units `{}` are not a pressure unit octcd reads (dbar, \
                 Pa, hPa, mbar, kPa, bar)",
                echo(&units)
            ),
        ));
    };
    let rho = options.water_density_kg_m3.unwrap_or(DEFAULT_WATER_DENSITY_KG_M3);
    // The instrument's height above the bed: a depth from pressure is the instrument's, and a
    // bed-mounted one places its bins from the water depth (dolfyn adds `h_deploy` alike).
    let h_deploy = match up {
        true => source
            .global_attributes()
            .iter()
            .find(|a| a.name == "h_deploy")
            .and_then(|a| a.value.first_number())
            .filter(|h| h.is_finite() && *h >= 0.0)
            .unwrap_or(0.0),
        false => 0.0,
    };
    let p = read_axis(source, pressure)?;
    if let Some(k) = p.iter().position(|x| x.is_finite() && (*x < 0.0 || *x * pa > 1.2e8)) {
        return Err(at_var(
            &pressure.name,
            format!(
                "--depth-from-pressure: value {k} ({} {}) is not a pressure under the sea \
                 (0 to 12000 dbar)",
                number(p[k]),
                echo(&units)
            ),
        ));
    }
    let depth: Vec<f64> =
        p.iter().map(|&x| x * pa / (rho * DOLFYN_GRAVITY_M_S2) + h_deploy).collect();
    let deploy = match h_deploy > 0.0 {
        true => {
            format!(" + h_deploy {} m (on the bed looking up: the water depth)", number(h_deploy))
        }
        false => String::new(),
    };
    let model =
        global_text(source, "inst_model").map_or(String::new(), |m| format!(" ({})", echo(&m)));
    let note = format!(
        "depth from `{}` in {}{model}: p / (rho g) with rho = {} kg/m³ (--water-density), g = {} \
         m/s²{deploy} (--depth-from-pressure)",
        echo(&pressure.name),
        echo(&units),
        approx(rho),
        number(DOLFYN_GRAVITY_M_S2)
    );
    Ok((depth, note))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_units_convert_to_pascals() {
        assert_eq!(pascals_per_unit("dbar"), Some(1e4));
        assert_eq!(pascals_per_unit(" Pa "), Some(1.0));
        assert_eq!(pascals_per_unit("mbar"), Some(100.0));
        assert_eq!(pascals_per_unit("psi"), None);
        // 10 dbar of sea water at 1025 kg/m³ are 9.945 m.
        let d = 10.0 * 1e4 / (1025.0 * DOLFYN_GRAVITY_M_S2);
        assert!((d - 9.9453).abs() < 1e-3, "{d}");
    }
}
