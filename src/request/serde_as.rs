//! How the requests' values are written as text by the command line ([`parse_site`],
//! [`parse_columns`]; the other types' `FromStr`) and as data by serde (Python's keywords, a
//! sweep's identity): a site as `[lat, lon]`, columns as `{role: name}`, a design as its
//! numbers, a box as `{name: [lo, hi]}`, variables as `"d,pg,nu"` or a list of names. Either
//! way the same rules apply and the same messages say what is wrong.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::currents::{Columns, Site};
use crate::error::Error;
use crate::param::Param;

/// A request of type `T` from `value` (a JSON-like tree: the Python package's keywords, a
/// sweep's identity): every key must be one of `T`'s ([`keys`]), and a value that does not
/// deserialize is an error naming its parameter.
pub fn from_value<T: DeserializeOwned + Serialize + Default>(
    value: serde_json::Value,
) -> Result<T, Error> {
    let serde_json::Value::Object(map) = value else {
        return Err(Error::usage("a request is a table of parameters"));
    };
    let known = keys::<T>();
    if let Some(key) = map.keys().find(|k| !known.contains(k)) {
        return Err(Error::usage(format_args!(
            "`{}` is not a parameter of this command; its parameters are {}",
            crate::input::echo(key),
            known.join(", ")
        )));
    }
    let refused = |key: Option<&String>, e: serde_json::Error| {
        let message = crate::input::clean_message(&e.to_string());
        match key.and_then(|k| Param::from_key(k)) {
            Some(param) => Error::input(param, message),
            None => Error::usage(message),
        }
    };
    match serde_json::from_value(serde_json::Value::Object(map.clone())) {
        Ok(request) => Ok(request),
        // Flattened parts lose the path of the value refused: each parameter is tried alone
        // to find it (the rules of a value never depend on another's).
        Err(e) => {
            for (key, value) in map {
                let alone = serde_json::Value::Object([(key.clone(), value)].into_iter().collect());
                if let Err(e) = serde_json::from_value::<T>(alone) {
                    return Err(refused(Some(&key), e));
                }
            }
            Err(refused(None, e))
        }
    }
}

/// The keys of a request of type `T`: its parameters, as serialized.
pub fn keys<T: Serialize + Default>() -> Vec<String> {
    match serde_json::to_value(T::default()) {
        Ok(serde_json::Value::Object(map)) => map.keys().cloned().collect(),
        _ => Vec::new(),
    }
}

/// `--site LAT,LON`: degrees north in −90..90, degrees east in −180..360.
pub fn parse_site(text: &str) -> Result<Site, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [lat, lon] = parts.as_slice() else {
        return Err(format!("expected LAT,LON, two numbers, got {}", parts.len()));
    };
    let number =
        |part: &str, what: &str, range: std::ops::RangeInclusive<f64>| match part.parse::<f64>() {
            Ok(x) if range.contains(&x) => Ok(x),
            _ => Err(range_message(what, &crate::input::echo(part), &range)),
        };
    Ok(Site {
        lat_deg: number(lat, "latitude", LATITUDES)?,
        lon_deg: number(lon, "longitude", LONGITUDES)?,
    })
}

/// The latitudes of a site, degrees north.
const LATITUDES: std::ops::RangeInclusive<f64> = -90.0..=90.0;
/// The longitudes of a site, degrees east (both conventions).
const LONGITUDES: std::ops::RangeInclusive<f64> = -180.0..=360.0;

fn range_message(what: &str, shown: &str, range: &std::ops::RangeInclusive<f64>) -> String {
    format!("{what} `{shown}` must be a number from {} to {}", range.start(), range.end())
}

/// `Ok` if `site` is within [`parse_site`]'s ranges.
pub(super) fn check_site(site: Site) -> Result<(), String> {
    for (what, x, range) in
        [("latitude", site.lat_deg, LATITUDES), ("longitude", site.lon_deg, LONGITUDES)]
    {
        if !range.contains(&x) {
            return Err(range_message(what, &crate::input::number(x), &range));
        }
    }
    Ok(())
}

/// `--columns time=NAME,depth=NAME,speed=NAME` (or `u=NAME,v=NAME`).
pub fn parse_columns(text: &str) -> Result<Columns, String> {
    let mut columns = Columns::default();
    for item in text.split(',') {
        let Some((role, name)) = item.split_once('=') else {
            return Err(format!(
                "`{}` is not ROLE=NAME (roles: time, depth, speed, u, v)",
                crate::input::echo(item)
            ));
        };
        set_column(&mut columns, role.trim(), name)?;
    }
    check_columns(&columns)?;
    Ok(columns)
}

/// Names the column of `role` `name` in `columns`.
fn set_column(columns: &mut Columns, role: &str, name: &str) -> Result<(), String> {
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("role `{}` names no column", crate::input::echo(role)));
    }
    let slot = match role {
        "time" => &mut columns.time,
        "depth" => &mut columns.depth,
        "speed" => &mut columns.speed,
        "u" => &mut columns.u,
        "v" => &mut columns.v,
        other => {
            return Err(format!(
                "unknown role `{}` (roles: time, depth, speed, u, v)",
                crate::input::echo(other)
            ));
        }
    };
    if slot.replace(name.to_string()).is_some() {
        return Err(format!("role `{role}` is given twice"));
    }
    Ok(())
}

/// `Ok` unless `columns` name both a speed and velocity components.
fn check_columns(columns: &Columns) -> Result<(), String> {
    match columns.speed.is_some() && (columns.u.is_some() || columns.v.is_some()) {
        true => Err("give speed= or u= and v=, not both".into()),
        false => Ok(()),
    }
}

/// An `Option<Site>` as `[lat, lon]`.
pub(super) mod site {
    use super::*;

    pub fn serialize<S: Serializer>(site: &Option<Site>, s: S) -> Result<S::Ok, S::Error> {
        site.map(|p| [p.lat_deg, p.lon_deg]).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Site>, D::Error> {
        let pair = Option::<[f64; 2]>::deserialize(d)?;
        let Some([lat_deg, lon_deg]) = pair else { return Ok(None) };
        let site = Site { lat_deg, lon_deg };
        check_site(site).map_err(serde::de::Error::custom)?;
        Ok(Some(site))
    }
}

/// An `Option<Columns>` as `{role: name}` (roles time, depth, speed, u, v).
pub(super) mod columns {
    use std::collections::BTreeMap;

    use super::*;

    pub fn serialize<S: Serializer>(columns: &Option<Columns>, s: S) -> Result<S::Ok, S::Error> {
        columns
            .as_ref()
            .map(|c| {
                [
                    ("time", &c.time),
                    ("depth", &c.depth),
                    ("speed", &c.speed),
                    ("u", &c.u),
                    ("v", &c.v),
                ]
                .into_iter()
                .filter_map(|(role, name)| Some((role, name.as_deref()?)))
                .collect::<BTreeMap<&str, &str>>()
            })
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Columns>, D::Error> {
        let Some(map) = Option::<BTreeMap<String, String>>::deserialize(d)? else {
            return Ok(None);
        };
        let mut columns = Columns::default();
        for (role, name) in &map {
            set_column(&mut columns, role, name).map_err(serde::de::Error::custom)?;
        }
        check_columns(&columns).map_err(serde::de::Error::custom)?;
        Ok(Some(columns))
    }
}

/// An `Option<(f64, f64)>` band as `[min, max]`, m.
pub(super) mod band {
    use super::*;

    pub fn serialize<S: Serializer>(band: &Option<(f64, f64)>, s: S) -> Result<S::Ok, S::Error> {
        band.map(|(a, b)| [a, b]).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<(f64, f64)>, D::Error> {
        Ok(Option::<[f64; 2]>::deserialize(d)?.map(|[a, b]| (a, b)))
    }
}

/// `--band MIN:MAX`: two depths, m (checked by the request).
pub fn parse_band(text: &str) -> Result<(f64, f64), String> {
    let (top, bottom) = text.split_once(':').ok_or_else(|| {
        format!("`{}` is not MIN:MAX (depths in m, e.g. 5:20)", crate::input::echo(text))
    })?;
    let number = |part: &str| {
        part.trim().parse::<f64>().map_err(|_| {
            format!(
                "`{}` of `{}` is not a number",
                crate::input::echo(part),
                crate::input::echo(text)
            )
        })
    };
    Ok((number(top)?, number(bottom)?))
}

/// An `Option<DesignInput>` as its numbers, in the design table's order.
pub(super) mod design {
    use super::*;
    use crate::model::DesignInput;

    pub fn serialize<S: Serializer>(design: &Option<DesignInput>, s: S) -> Result<S::Ok, S::Error> {
        design.map(|d| d.values().iter().flatten().copied().collect::<Vec<f64>>()).serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<DesignInput>, D::Error> {
        let Some(values) = Option::<Vec<f64>>::deserialize(d)? else { return Ok(None) };
        DesignInput::from_values(&values).map(Some).map_err(serde::de::Error::custom)
    }
}

/// An `Option<BoundsInput>` as `{name: [lo, hi]}`.
pub(super) mod bounds {
    use std::collections::BTreeMap;

    use super::*;
    use crate::model::{BoundsInput, DesignVar};

    pub fn serialize<S: Serializer>(bounds: &Option<BoundsInput>, s: S) -> Result<S::Ok, S::Error> {
        bounds
            .as_ref()
            .map(|b| {
                b.0.iter().map(|&(var, lo, hi)| (var.name(), [lo, hi])).collect::<BTreeMap<_, _>>()
            })
            .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<BoundsInput>, D::Error> {
        use serde::de::Error as _;
        let Some(map) = Option::<BTreeMap<String, [f64; 2]>>::deserialize(d)? else {
            return Ok(None);
        };
        let mut bounds = Vec::new();
        for (name, [lo, hi]) in map {
            let var = DesignVar::from_name(&name).ok_or_else(|| {
                D::Error::custom(format!(
                    "unknown design variable `{}` (use {})",
                    crate::input::echo(&name),
                    DesignVar::names(", ")
                ))
            })?;
            if !(lo.is_finite() && hi.is_finite()) {
                return Err(D::Error::custom(format!(
                    "{} bounds {} and {} must be finite numbers",
                    var.name(),
                    crate::input::number(lo),
                    crate::input::number(hi)
                )));
            }
            bounds.push((var, lo, hi));
        }
        Ok(Some(BoundsInput(bounds)))
    }
}

/// A `VarSet` as `"d,pg,nu"` (read also from a list of names).
pub(super) mod vars {
    use super::*;
    use crate::codesign::VarSet;

    pub fn serialize<S: Serializer>(vars: &VarSet, s: S) -> Result<S::Ok, S::Error> {
        vars.label().serialize(s)
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Names {
        Text(String),
        List(Vec<String>),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<VarSet, D::Error> {
        let text = match Names::deserialize(d)? {
            Names::Text(text) => text,
            Names::List(names) => names.join(","),
        };
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// A `Vec<Method>` as a list of names (read also from one name, or `all`).
pub(super) mod methods {
    use super::*;
    use crate::codesign::methods::Method;
    use crate::names::Named;

    pub fn serialize<S: Serializer>(methods: &[Method], s: S) -> Result<S::Ok, S::Error> {
        methods.iter().map(|m| m.name()).collect::<Vec<_>>().serialize(s)
    }

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Names {
        One(String),
        List(Vec<String>),
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Method>, D::Error> {
        let names = match Names::deserialize(d)? {
            Names::One(name) if name == "all" => return Ok(Method::ALL.to_vec()),
            Names::One(name) => vec![name],
            Names::List(names) => names,
        };
        names.iter().map(|n| Method::from_name(n).map_err(serde::de::Error::custom)).collect()
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;
    use crate::request::{OptimizeRequest, PlanRequest, SweepRequest};

    #[test]
    fn a_request_round_trips_through_its_value() {
        let text = json!({
            "currents": "a.nc", "site": [26.1, -79.8], "max_gap": 3, "columns": {"speed": "spd,m/s"},
            "design": [20.0, 700.0, 31.215], "bounds": {"d": [18.0, 26.0]}, "planner": "dp",
            "depths": 9, "vars": ["d", "nu"], "method": "lbfgs", "surrogate": "qp",
        });
        let r: SweepRequest = from_value(text).unwrap();
        assert_eq!(r.read.site.map(|s| s.lat_deg), Some(26.1));
        assert_eq!(
            r.read.columns.as_ref().and_then(|c| c.speed.clone()).as_deref(),
            Some("spd,m/s")
        );
        assert_eq!(r.search.vars.label(), "d,nu");
        let back: SweepRequest = from_value(serde_json::to_value(&r).unwrap()).unwrap();
        assert_eq!(back, r);
        let all: OptimizeRequest = from_value(json!({"method": "all"})).unwrap();
        assert_eq!(all.method.len(), 5);
    }

    #[test]
    fn a_bad_value_names_its_parameter_and_an_unknown_key_is_refused() {
        let e = from_value::<PlanRequest>(json!({"depths": -1})).unwrap_err();
        assert_eq!(e.param(), Some(Param::Depths), "{e}");
        let e = from_value::<PlanRequest>(json!({"planner": "fast"})).unwrap_err();
        assert_eq!(e.param(), Some(Param::Planner), "{e}");
        assert!(e.to_string().contains("dp, mpc, relaxed, soft"), "{e}");
        let e = from_value::<PlanRequest>(json!({"design": [20.0, -1.0, 3.0]})).unwrap_err();
        assert_eq!(e.param(), Some(Param::Design), "{e}");
        let e = from_value::<PlanRequest>(json!({"site": [95.0, 0.0]})).unwrap_err();
        assert_eq!(e.param(), Some(Param::Site), "{e}");
        let e = from_value::<PlanRequest>(json!({"depth": 9})).unwrap_err();
        assert!(e.to_string().contains("`depth` is not a parameter"), "{e}");
    }
}
