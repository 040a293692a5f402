//! The CF coders of raw values (docs/model.md §4, "Packing and missing values"), each convention
//! one small step applied in CF's order, as xarray's `coding.variables` does: the signedness an
//! `_Unsigned` attribute declares, then the mask (`_FillValue`, `missing_value`, `valid_min`,
//! `valid_max`, `valid_range`, compared with the stored values), then the packing
//! (`scale_factor`, `add_offset`). The raw values stay what the [`Source`](super::Source)
//! read, so that flags can be compared as stored; the coders make decoded copies.

use super::source::{StoredType, Variable};
use super::{Problem, at_var};
use crate::input::{approx, echo};

/// The signedness `_Unsigned` declares, when it differs from the stored type's: integers stored
/// in the type of the opposite signedness (the classic formats have no unsigned types).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sign {
    /// 2^bits.
    modulus: f64,
    /// Whether the values are unsigned (stored signed), else signed (stored unsigned).
    to_unsigned: bool,
}

impl Sign {
    fn of(var: &Variable) -> Option<Sign> {
        let declared = var.attribute("_Unsigned")?.text()?;
        let unsigned = if declared.eq_ignore_ascii_case("true") {
            true
        } else if declared.eq_ignore_ascii_case("false") {
            false
        } else {
            return None;
        };
        let (bits, stored_unsigned) = var.stored.integer()?;
        (unsigned != stored_unsigned)
            .then_some(Sign { modulus: 2f64.powi(bits), to_unsigned: unsigned })
    }

    fn value(&self, v: f64) -> f64 {
        if self.to_unsigned && v < 0.0 {
            v + self.modulus
        } else if !self.to_unsigned && v >= self.modulus / 2.0 {
            v - self.modulus
        } else {
            v
        }
    }
}

/// The values that mark a missing value, in the stored type (a single-precision variable's
/// `_FillValue` is compared as single precision) and its declared signedness.
#[derive(Debug, Clone, PartialEq)]
struct Mask {
    fill: Option<f64>,
    /// `missing_value` may list several.
    missing: Vec<f64>,
    /// `valid_range` before `valid_min` and `valid_max`.
    valid_min: Option<f64>,
    valid_max: Option<f64>,
}

impl Mask {
    fn of(var: &Variable, sign: Option<Sign>) -> Option<Mask> {
        let stored = |value: f64| {
            let value = match var.stored == StoredType::Float {
                true => f64::from(value as f32),
                false => value,
            };
            sign.map_or(value, |s| s.value(value))
        };
        let scalar = |name: &str| var.attribute(name).and_then(|a| a.first_number()).map(stored);
        let fill = scalar("_FillValue");
        let missing: Vec<f64> = var
            .attribute("missing_value")
            .and_then(|a| a.numbers())
            .unwrap_or_default()
            .into_iter()
            .map(stored)
            .collect();
        let (valid_min, valid_max) = match var.attribute("valid_range").and_then(|a| a.numbers()) {
            Some(range) if range.len() >= 2 => (Some(stored(range[0])), Some(stored(range[1]))),
            Some(_) => (None, None),
            None => (scalar("valid_min"), scalar("valid_max")),
        };
        let any =
            fill.is_some() || !missing.is_empty() || valid_min.is_some() || valid_max.is_some();
        any.then_some(Mask { fill, missing, valid_min, valid_max })
    }

    /// Whether `v` is missing. A NaN stays NaN, so a NaN fill needs no comparison of its own.
    fn masks(&self, v: f64) -> bool {
        self.fill == Some(v)
            || self.missing.contains(&v)
            || self.valid_min.is_some_and(|lo| v < lo)
            || self.valid_max.is_some_and(|hi| v > hi)
    }
}

/// `stored × scale_factor + add_offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Unpack {
    scale: f64,
    offset: f64,
}

impl Unpack {
    /// The packing of `var`; a `scale_factor` or `add_offset` of more than one value is
    /// refused, naming both (CF packs with one of each; which value applies would be a guess).
    fn of(var: &Variable) -> Result<Option<Unpack>, Problem> {
        let single = |name: &str| -> Result<Option<f64>, Problem> {
            let Some(values) = var.attribute(name).and_then(|a| a.numbers()) else {
                return Ok(None);
            };
            match values.as_slice() {
                [] => Ok(None),
                [x] => Ok(Some(*x)),
                several => {
                    let shown: Vec<String> = several.iter().map(|&x| approx(x)).collect();
                    Err(at_var(
                        &var.name,
                        format!(
                            "attribute {name} has {} values ({}); CF packing takes one",
                            several.len(),
                            echo(&shown.join(" "))
                        ),
                    ))
                }
            }
        };
        let (scale, offset) = (single("scale_factor")?, single("add_offset")?);
        if scale.is_none() && offset.is_none() {
            return Ok(None);
        }
        let (scale, offset) = (scale.unwrap_or(1.0), offset.unwrap_or(0.0));
        // An identity leaves the values as they are (a -0 stays -0).
        Ok((scale != 1.0 || offset != 0.0).then_some(Unpack { scale, offset }))
    }
}

/// The decoding of one variable's raw values: the coders its attributes ask for.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Decoding {
    sign: Option<Sign>,
    mask: Option<Mask>,
    unpack: Option<Unpack>,
}

impl Decoding {
    /// Every coder: signedness, mask, packing; a packing of several values is refused.
    pub(super) fn of(var: &Variable) -> Result<Decoding, Problem> {
        let sign = Sign::of(var);
        Ok(Decoding { sign, mask: Mask::of(var, sign), unpack: Unpack::of(var)? })
    }

    /// Signedness and packing, without the mask (a site's scalar latitude and longitude).
    pub(super) fn unpacking(var: &Variable) -> Result<Decoding, Problem> {
        Ok(Decoding { sign: Sign::of(var), mask: None, unpack: Unpack::of(var)? })
    }

    /// Decodes `values` in place: missing ones become NaN.
    pub(super) fn apply(&self, values: &mut [f64]) {
        if let Some(sign) = self.sign {
            values.iter_mut().for_each(|v| *v = sign.value(*v));
        }
        if let Some(mask) = &self.mask {
            values.iter_mut().filter(|v| mask.masks(**v)).for_each(|v| *v = f64::NAN);
        }
        if let Some(Unpack { scale, offset }) = self.unpack {
            values.iter_mut().for_each(|v| *v = *v * scale + offset);
        }
    }
}

/// Values of a single-precision variable that is not packed, as the shortest decimal of each
/// (0.494025, not 0.49402499198913574): the value the file's writer meant. Others unchanged.
pub(super) fn as_written(var: &Variable, values: &mut [f64]) {
    if var.stored == StoredType::Float && var.attribute("scale_factor").is_none() {
        for x in values {
            *x = (*x as f32).to_string().parse().unwrap_or(*x);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::source::{AttrValue, Attribute};
    use super::*;

    fn var(stored: StoredType, attrs: &[(&str, AttrValue)]) -> Variable {
        Variable {
            name: "x".into(),
            dimensions: vec![],
            stored,
            attributes: attrs
                .iter()
                .map(|(n, v)| Attribute { name: n.to_string(), value: v.clone() })
                .collect(),
        }
    }

    fn decoded(v: &Variable, raw: &[f64]) -> Vec<f64> {
        let mut values = raw.to_vec();
        Decoding::of(v).unwrap().apply(&mut values);
        values
    }

    #[test]
    fn the_mask_compares_stored_values_before_the_packing() {
        let v = var(
            StoredType::Short,
            &[
                ("_FillValue", AttrValue::Numbers(vec![-32767.0])),
                ("scale_factor", AttrValue::Floats(vec![0.001])),
                ("add_offset", AttrValue::Numbers(vec![0.0])),
            ],
        );
        let got = decoded(&v, &[-32767.0, 1000.0]);
        assert!(got[0].is_nan());
        assert_eq!(got[1], 1000.0 * f64::from(0.001f32));
    }

    #[test]
    fn a_single_precision_fill_is_compared_in_single_precision() {
        let v = var(StoredType::Float, &[("missing_value", AttrValue::Numbers(vec![1e20]))]);
        let got = decoded(&v, &[f64::from(1e20f32), 1.0]);
        assert!(got[0].is_nan());
        assert_eq!(got[1], 1.0);
    }

    #[test]
    fn valid_range_comes_before_valid_min_and_max() {
        let v = var(
            StoredType::Double,
            &[
                ("valid_range", AttrValue::Numbers(vec![0.0, 10.0])),
                ("valid_min", AttrValue::Numbers(vec![5.0])),
            ],
        );
        let got = decoded(&v, &[-1.0, 3.0, 11.0]);
        assert!(got[0].is_nan() && got[2].is_nan());
        assert_eq!(got[1], 3.0);
        let v = var(StoredType::Double, &[("valid_max", AttrValue::Numbers(vec![5.0]))]);
        assert!(decoded(&v, &[6.0])[0].is_nan());
    }

    #[test]
    fn unsigned_reinterprets_values_and_mask() {
        let v = var(
            StoredType::Short,
            &[
                ("_Unsigned", AttrValue::Text("true".into())),
                ("_FillValue", AttrValue::Numbers(vec![-1.0])),
            ],
        );
        let got = decoded(&v, &[-32768.0, -1.0, 5.0]);
        assert_eq!(got[0], 32768.0);
        assert!(got[1].is_nan(), "-1 is 65535, the fill");
        assert_eq!(got[2], 5.0);
        let v = var(StoredType::UByte, &[("_Unsigned", AttrValue::Text("false".into()))]);
        assert_eq!(decoded(&v, &[255.0, 127.0]), [-1.0, 127.0]);
    }

    #[test]
    fn an_identity_packing_keeps_negative_zero_and_unpacking_skips_the_mask() {
        let v = var(
            StoredType::Double,
            &[
                ("scale_factor", AttrValue::Numbers(vec![1.0])),
                ("_FillValue", AttrValue::Numbers(vec![7.0])),
            ],
        );
        assert!(decoded(&v, &[-0.0])[0].is_sign_negative());
        let mut values = vec![7.0];
        Decoding::unpacking(&v).unwrap().apply(&mut values);
        assert_eq!(values, [7.0]);
    }

    #[test]
    fn single_precision_is_read_as_written() {
        let mut values = vec![f64::from(0.494025f32)];
        as_written(&var(StoredType::Float, &[]), &mut values);
        assert_eq!(values, [0.494025]);
        let packed = var(StoredType::Float, &[("scale_factor", AttrValue::Floats(vec![2.0]))]);
        let mut values = vec![f64::from(0.494025f32)];
        as_written(&packed, &mut values);
        assert_eq!(values, [f64::from(0.494025f32)]);
    }

    /// Bug (issue 31, item 4): a `scale_factor` of `0.001 0.002` was taken as its first value.
    #[test]
    fn a_vector_scale_factor_or_add_offset_is_refused_naming_both() {
        for (attr, values) in
            [("scale_factor", vec![0.001f32, 0.002]), ("add_offset", vec![1.0, 2.0])]
        {
            let v = var(StoredType::Short, &[(attr, AttrValue::Floats(values))]);
            let Err(problem) = Decoding::of(&v) else { panic!("{attr}: a vector was taken") };
            assert_eq!(problem.variable.as_deref(), Some("x"));
            assert!(
                problem.reason.contains(attr) && problem.reason.contains("2 values"),
                "{}",
                problem.reason
            );
        }
    }
}
