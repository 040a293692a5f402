//! The QC flags of a velocity component (docs/model.md §4, "QC flags"): its
//! `ancillary_variables` lead to a flag variable with `flag_values` and `flag_meanings`, of
//! which `--qc` keeps some ([`crate::currents::cf::good_flag_values`]).

use super::source::{AttrValue, Variable};
use super::{Problem, at_var, text_attr};
use crate::currents::cf;
use crate::currents::{Provenance, UsedVariable};
use crate::input::echo;

/// The QC flags of a component: the flag variable, the values kept, the values masked so far.
pub(super) struct Flags<'f> {
    pub(super) var: &'f Variable,
    pub(super) keep: Vec<f64>,
    pub(super) masked: usize,
    /// The meanings kept, for the note.
    pub(super) kept_meanings: String,
}

/// The QC flags of `var` (its `ancillary_variables` with `flag_values` and `flag_meanings`)
/// under `choice`: `None` when it has none, or when they are ignored (then with a note).
pub(super) fn find_flags<'f>(
    vars: &'f [Variable],
    var: &Variable,
    choice: &cf::QcChoice,
    provenance: &mut Provenance,
) -> Result<Option<Flags<'f>>, Problem> {
    let Some(list) = text_attr(var, "ancillary_variables") else { return Ok(None) };
    let flags = list
        .split_whitespace()
        .filter_map(|n| vars.iter().find(|v| v.name == n))
        .find(|v| v.attribute("flag_values").is_some() || v.attribute("flag_masks").is_some());
    let Some(flags) = flags else { return Ok(None) };
    let role = format!("flags of {}", var.name);
    if matches!(choice, cf::QcChoice::All) {
        let used = UsedVariable { role, name: flags.name.clone(), attributes: vec![] };
        provenance.variables.push(used);
        provenance.conventions.push(format!("{}: flags ignored (--qc all)", flags.name));
        return Ok(None);
    }
    let flag_values = flags.attribute("flag_values").and_then(AttrValue::numbers);
    let meanings = text_attr(flags, "flag_meanings");
    let (Some(flag_values), Some(meanings)) = (flag_values, meanings) else {
        return Err(at_var(
            &flags.name,
            "has flag_masks or lacks flag_meanings: octcd reads flag_values with flag_meanings; \
             use --qc all to ignore the flags",
        ));
    };
    let keep = cf::good_flag_values(&flag_values, &meanings, choice)
        .map_err(|e| at_var(&flags.name, e.to_string()))?;
    let Some(keep) = keep else { return Ok(None) };
    if flags
        .dimensions
        .iter()
        .map(|d| (&d.name, d.size))
        .ne(var.dimensions.iter().map(|d| (&d.name, d.size)))
    {
        return Err(at_var(
            &flags.name,
            format!("its dimensions differ from those of `{}`", echo(&var.name)),
        ));
    }
    let kept_meanings: Vec<&str> = meanings
        .split_whitespace()
        .zip(&flag_values)
        .filter(|(_, f)| keep.contains(f))
        .map(|(m, _)| m)
        .collect();
    provenance.variables.push(UsedVariable {
        role,
        name: flags.name.clone(),
        attributes: vec![format!("flag_meanings = {}", echo(&meanings))],
    });
    Ok(Some(Flags { var: flags, keep, masked: 0, kept_meanings: echo(&kept_meanings.join(", ")) }))
}
