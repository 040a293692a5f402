//! The CF conventions octcd reads from a NetCDF file's text attributes (docs/model.md §4), each
//! in a module of its own: time `units` and `calendar` ([`parse_time_units`]), velocity and
//! depth `units` and `positive` ([`velocity_factor`], [`depth_factor`], [`positive`]), and the
//! quality flags (`flag_values`, `flag_meanings`) with the `--qc` choice of which to keep
//! ([`parse_qc`], [`good_flag_values`]).
//!
//! Pure functions on attribute text, no I/O. Every refusal is a [`CfError`] whose message is one
//! clause naming the offending text (through [`echo`]) and the reason, without the file name: the
//! reader prefixes `FILE, variable `x`: `. No input makes any of them panic.

mod qc;
mod time;
mod units;

pub use qc::{GOOD_MEANINGS, QcChoice, good_flag_values, parse_qc};
pub use time::{
    NumericTimeUnits, TimeUnits, WRITABLE_TIMES_H, WRITABLE_TIMES_RULE, parse_time_units,
};
pub use units::{Positive, depth_factor, positive, velocity_factor};

#[cfg(doc)]
use crate::input::echo;

/// through [`echo`] (cut and escaped).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CfError {
    /// Time `units` that are not `UNIT since EPOCH` with a unit of fixed length and a valid epoch.
    #[error("time units `{units}`: {reason}")]
    TimeUnits {
        /// The `units` attribute (echoed).
        units: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A `calendar` other than standard, gregorian or proleptic_gregorian.
    #[error("calendar `{0}` is not supported (only standard, gregorian and proleptic_gregorian)")]
    Calendar(String),
    /// Velocity `units` that are not m/s, cm/s or mm/s.
    #[error("units `{0}` are not a velocity unit octcd reads (m s-1, cm s-1 or mm s-1)")]
    VelocityUnits(String),
    /// Depth `units` that are not a length octcd reads.
    #[error("units `{units}` {reason}")]
    DepthUnits {
        /// The `units` attribute (echoed).
        units: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A `positive` attribute other than up or down.
    #[error("positive `{0}` is neither up nor down")]
    Positive(String),
    /// A `--qc` value that cannot be read.
    #[error("--qc `{spec}`: {reason}")]
    QcSpec {
        /// The `--qc` value (echoed).
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
    /// `flag_values` and `flag_meanings` that do not pair up.
    #[error("flag_values has {values} values but flag_meanings has {meanings} meanings")]
    FlagCount {
        /// Number of flag values.
        values: usize,
        /// Number of flag meanings.
        meanings: usize,
    },
    /// The default `--qc` found no good meaning among the file's flags.
    #[error(
        "flag_meanings `{0}` name no good value (good, probably_good or pass); choose the flags \
         to keep with --qc (meanings or values, or all)"
    )]
    NoGoodFlag(String),
    /// A `--qc` item that is neither a meaning nor a value of the variable's flags.
    #[error(
        "--qc `{item}` is neither a flag meaning nor a flag value here (flag_meanings `{meanings}`, \
         flag_values `{values}`)"
    )]
    QcItem {
        /// The item (echoed).
        item: String,
        /// The variable's flag meanings (echoed).
        meanings: String,
        /// The variable's flag values (echoed).
        values: String,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn no_input_panics(text in any::<String>(), other in any::<String>(), values in proptest::collection::vec(any::<f64>(), 0..6)) {
            let _ = parse_time_units(&text, None);
            let _ = parse_time_units(&text, Some(&other));
            let _ = parse_time_units(&format!("days since {text}"), Some("proleptic_gregorian"));
            let _ = velocity_factor(Some(&text));
            let _ = depth_factor(Some(&text));
            let _ = positive(&text);
            if let Ok(choice) = parse_qc(&text) {
                let _ = good_flag_values(&values, &other, &choice);
            }
            let _ = good_flag_values(&values, &text, &QcChoice::Default);
        }

        #[test]
        fn no_epoch_panics(epoch in "[0-9:T .+Zz-]{0,40}", unit in "(ns|s|hours|days|months)") {
            for calendar in [None, Some("proleptic_gregorian")] {
                if let Ok(t) = parse_time_units(&format!("{unit} since {epoch}"), calendar) {
                    prop_assert!(t.epoch_subsec_ns < 1_000_000_000);
                    prop_assert!(t.unix_hours(1.0).is_finite());
                }
            }
        }
    }
}
