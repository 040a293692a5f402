//! CF quality flags: which `flag_values` the `--qc` choice keeps, by `flag_meanings` or value.

use super::CfError;
use crate::input::{echo, number};

/// The flag meanings the default `--qc` keeps, normalized (lowercase, `-` as `_`): good,
/// probably good and pass, as the common QC schemes (Argo, SeaDataNet, IOOS QARTOD) name them.
pub const GOOD_MEANINGS: [&str; 8] = [
    "good",
    "good_data",
    "good_value",
    "probably_good",
    "probably_good_data",
    "probably_good_value",
    "pass",
    "passed",
];

/// Which values a quality-flag variable lets through (`--qc`).
#[derive(Debug, Clone, PartialEq)]
pub enum QcChoice {
    /// Keep the values whose flag meaning is one of [`GOOD_MEANINGS`].
    Default,
    /// Ignore the flags: keep every value.
    All,
    /// Keep the values whose flag has one of these meanings or values, as written (trimmed).
    Keep(Vec<String>),
}

/// Reads a `--qc` value: `default`, `all` (case-insensitive), or a comma-separated list of flag
/// meanings or flag values (`good,probably_good` or `1,2`). Empty items are refused.
pub fn parse_qc(spec: &str) -> Result<QcChoice, CfError> {
    let trimmed = spec.trim();
    if trimmed.eq_ignore_ascii_case("default") {
        return Ok(QcChoice::Default);
    }
    if trimmed.eq_ignore_ascii_case("all") {
        return Ok(QcChoice::All);
    }
    let mut items = Vec::new();
    for (index, item) in trimmed.split(',').enumerate() {
        let item = item.trim();
        if item.is_empty() {
            let reason = if trimmed.is_empty() {
                "expected default, all or a comma-separated list of flag meanings or values"
                    .to_string()
            } else {
                format!("item {} is empty", index + 1)
            };
            return Err(CfError::QcSpec { spec: echo(spec), reason });
        }
        items.push(item.to_string());
    }
    Ok(QcChoice::Keep(items))
}

/// A flag meaning or `--qc` item compared as CF writes meanings: lowercase, `-` as `_`.
fn normalize_meaning(meaning: &str) -> String {
    meaning.to_lowercase().replace('-', "_")
}

/// The flag values to keep under `choice`, in the order of `flag_values`; None for
/// [`QcChoice::All`], which ignores the flags (and does not read them).
///
/// `flag_meanings` is the space-separated CF attribute, one meaning per flag value. The default
/// keeps the values whose meaning is in [`GOOD_MEANINGS`] and is refused when there is none;
/// [`QcChoice::Keep`] keeps the values named by meaning or by number, and refuses an item that
/// names neither.
pub fn good_flag_values(
    flag_values: &[f64],
    flag_meanings: &str,
    choice: &QcChoice,
) -> Result<Option<Vec<f64>>, CfError> {
    let items = match choice {
        QcChoice::All => return Ok(None),
        QcChoice::Default => None,
        QcChoice::Keep(items) => Some(items),
    };
    let meanings: Vec<String> = flag_meanings.split_whitespace().map(normalize_meaning).collect();
    if meanings.len() != flag_values.len() {
        return Err(CfError::FlagCount { values: flag_values.len(), meanings: meanings.len() });
    }
    let mut keep = vec![false; flag_values.len()];
    match items {
        None => {
            for (kept, meaning) in keep.iter_mut().zip(&meanings) {
                *kept = GOOD_MEANINGS.contains(&meaning.as_str());
            }
            if !keep.contains(&true) {
                return Err(CfError::NoGoodFlag(echo(flag_meanings)));
            }
        }
        Some(items) => {
            for item in items {
                let wanted = normalize_meaning(item);
                let as_value = item.trim().parse::<f64>().ok();
                let mut found = false;
                for ((kept, meaning), value) in keep.iter_mut().zip(&meanings).zip(flag_values) {
                    if *meaning == wanted || as_value == Some(*value) {
                        *kept = true;
                        found = true;
                    }
                }
                if !found {
                    let values: Vec<String> = flag_values.iter().map(|v| number(*v)).collect();
                    return Err(CfError::QcItem {
                        item: echo(item),
                        meanings: echo(flag_meanings),
                        values: echo(&values.join(" ")),
                    });
                }
            }
        }
    }
    Ok(Some(flag_values.iter().zip(&keep).filter(|(_, kept)| **kept).map(|(v, _)| *v).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn qc_specs() {
        assert_eq!(parse_qc("default"), Ok(QcChoice::Default));
        assert_eq!(parse_qc(" ALL "), Ok(QcChoice::All));
        assert_eq!(
            parse_qc("good, probably_good,not_evaluated"),
            Ok(QcChoice::Keep(vec!["good".into(), "probably_good".into(), "not_evaluated".into()]))
        );
        assert_eq!(parse_qc("1,2"), Ok(QcChoice::Keep(vec!["1".into(), "2".into()])));
        assert_eq!(
            parse_qc("1,,2").map_err(|e| e.to_string()),
            Err("--qc `1,,2`: item 2 is empty".to_string())
        );
        assert!(parse_qc("1,").is_err());
        assert!(parse_qc("").is_err_and(|e| e.to_string().contains("expected default, all")));
    }

    const ARGO_VALUES: [f64; 10] = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
    const ARGO_MEANINGS: &str = "no_qc_performed good_data probably_good_data \
        bad_data_that_are_potentially_correctable bad_data value_changed not_used \
        not_used interpolated_value missing_value";

    #[test]
    fn default_qc_keeps_good_meanings() {
        assert_eq!(
            good_flag_values(&ARGO_VALUES, ARGO_MEANINGS, &QcChoice::Default),
            Ok(Some(vec![1.0, 2.0]))
        );
        let qartod = [1.0, 2.0, 3.0, 4.0, 9.0];
        let meanings = "PASS NOT_EVALUATED SUSPECT FAIL MISSING";
        assert_eq!(good_flag_values(&qartod, meanings, &QcChoice::Default), Ok(Some(vec![1.0])));
        let meanings = "Good Probably-Good bad";
        assert_eq!(
            good_flag_values(&[1.0, 2.0, 4.0], meanings, &QcChoice::Default),
            Ok(Some(vec![1.0, 2.0]))
        );
        for meaning in GOOD_MEANINGS {
            assert_eq!(
                good_flag_values(&[7.0, 8.0], &format!("bad {meaning}"), &QcChoice::Default),
                Ok(Some(vec![8.0]))
            );
        }
        let message =
            good_flag_values(&[1.0, 2.0], "ok meh", &QcChoice::Default).map_err(|e| e.to_string());
        assert_eq!(
            message,
            Err("flag_meanings `ok meh` name no good value (good, probably_good or pass); \
                 choose the flags to keep with --qc (meanings or values, or all)"
                .to_string())
        );
    }

    #[test]
    fn all_ignores_the_flags() {
        assert_eq!(good_flag_values(&ARGO_VALUES, ARGO_MEANINGS, &QcChoice::All), Ok(None));
        assert_eq!(good_flag_values(&[1.0], "a b c", &QcChoice::All), Ok(None));
    }

    #[test]
    fn counts_must_match() {
        assert_eq!(
            good_flag_values(&[1.0, 2.0, 3.0], "good bad", &QcChoice::Default)
                .map_err(|e| e.to_string()),
            Err("flag_values has 3 values but flag_meanings has 2 meanings".to_string())
        );
    }

    #[test]
    fn keep_by_meaning_or_value() {
        let keep = |items: &[&str]| {
            let choice = QcChoice::Keep(items.iter().map(|s| s.to_string()).collect());
            good_flag_values(&ARGO_VALUES, ARGO_MEANINGS, &choice)
        };
        assert_eq!(keep(&["good_data", "Probably-Good-Data"]), Ok(Some(vec![1.0, 2.0])));
        assert_eq!(keep(&["1", "2.0", "interpolated_value"]), Ok(Some(vec![1.0, 2.0, 8.0])));
        assert_eq!(keep(&["not_used"]), Ok(Some(vec![6.0, 7.0])));
        assert_eq!(keep(&["9", "9"]), Ok(Some(vec![9.0])));
        let message = keep(&["good_data", "excellent"]).map_err(|e| e.to_string());
        assert!(
            message.as_ref().is_err_and(|m| m.starts_with(
                "--qc `excellent` is neither a flag meaning nor a flag value here (flag_meanings \
                 `no_qc_performed good_data"
            )),
            "{message:?}"
        );
        assert!(
            keep(&["10"])
                .is_err_and(|e| e.to_string().contains("flag_values `0 1 2 3 4 5 6 7 8 9`"))
        );
        assert!(keep(&["good"]).is_err());
    }
}
