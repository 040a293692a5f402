//! What makes two sweeps the same sweep (docs/cli.md "sweep"): the data (its size and CRC-32,
//! not its path), the settings, the octcd version and the shard. A sweep resumes only its own
//! journal, writes over only its own folder, and `sweep merge` joins only shards of one sweep;
//! each refusal names what differs.

use std::collections::BTreeMap;
use std::fmt;
use std::io::Read;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::param::Param;
pub(crate) use crate::request::Shard;
use crate::request::SweepRequest;

/// The data a sweep reads, as it identifies them: the same bytes wherever the file lies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataIdentity {
    /// The file as the command named it (shown, not compared).
    pub file: String,
    /// Its size, bytes.
    pub bytes: u64,
    /// The CRC-32 of its bytes, hex.
    pub crc32: String,
    /// The velocity variable read.
    pub velocity: String,
    /// Latitudes × longitudes of its grid.
    pub grid: (usize, usize),
}

impl DataIdentity {
    /// Reads the file at `path` (named `file`) once for its CRC-32.
    pub fn of_file(
        path: &Path,
        file: &str,
        velocity: &str,
        grid: (usize, usize),
    ) -> Result<DataIdentity, Error> {
        let io = |e: std::io::Error| Error::io(crate::input::path(file), e);
        let mut reader = std::fs::File::open(path).map_err(io)?;
        let mut hasher = crc32fast::Hasher::new();
        let mut buffer = vec![0u8; 1 << 20];
        let mut bytes = 0u64;
        loop {
            let n = reader.read(&mut buffer).map_err(io)?;
            if n == 0 {
                break;
            }
            hasher.update(&buffer[..n]);
            bytes += n as u64;
        }
        Ok(DataIdentity {
            file: file.to_string(),
            bytes,
            crc32: format!("{:08x}", hasher.finalize()),
            velocity: velocity.to_string(),
            grid,
        })
    }

    /// The same bytes read the same way.
    fn same(&self, other: &DataIdentity) -> bool {
        (self.bytes, &self.crc32, &self.velocity, self.grid)
            == (other.bytes, &other.crc32, &other.velocity, other.grid)
    }
}

impl fmt::Display for DataIdentity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} ({} bytes, CRC-32 {}, `{}` on {} × {})",
            crate::input::path(&self.file),
            self.bytes,
            self.crc32,
            self.velocity,
            self.grid.0,
            self.grid.1
        )
    }
}

/// A sweep's identity (`sweep.json`'s `identity`, the journal's first line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepIdentity {
    /// The octcd version.
    pub octcd_version: String,
    /// The data.
    pub data: DataIdentity,
    /// Every setting that shapes a site's result, by its parameter's key
    /// ([`identity_settings`]).
    pub settings: BTreeMap<String, String>,
    /// The share of the sites.
    pub shard: Shard,
}

impl SweepIdentity {
    /// What differs between this sweep (`a`) and `other` (`b`), in words, each line naming one
    /// difference; empty when they are one sweep. `shard_index`: whether the shard's index
    /// counts (not when merging shards).
    pub fn differences(&self, other: &SweepIdentity, shard_index: bool) -> Vec<String> {
        let mut out = Vec::new();
        if self.octcd_version != other.octcd_version {
            out.push(format!(
                "octcd version {} against {}",
                self.octcd_version, other.octcd_version
            ));
        }
        if !self.data.same(&other.data) {
            out.push(format!("data {} against {}", self.data, other.data));
        }
        let keys: std::collections::BTreeSet<&String> =
            self.settings.keys().chain(other.settings.keys()).collect();
        for key in keys {
            let (a, b) = (self.settings.get(key), other.settings.get(key));
            if a != b {
                let shown = |v: Option<&String>| v.map_or("(not set)".to_string(), |v| v.clone());
                let name = Param::from_key(key).map_or_else(|| key.clone(), |p| p.flag());
                out.push(format!("{name} {} against {}", shown(a), shown(b)));
            }
        }
        if self.shard.count != other.shard.count
            || (shard_index && self.shard.index != other.shard.index)
        {
            out.push(format!("shard {} against {}", self.shard, other.shard));
        }
        out
    }
}

/// The parameters of a sweep's request that do not shape a site's result: the region's path
/// (its bytes are the data's identity, [`DataIdentity`]), the threads (the same records on any
/// number), and the shard (compared apart, [`SweepIdentity::differences`]).
pub const NOT_IDENTITY: [&str; 3] = ["currents", "threads", "shard"];

/// The settings of a sweep's identity: its request serialized, parameter by parameter (a
/// parameter added to the request is in the identity without a line here), but for
/// `NOT_IDENTITY`; the scenario file by its bytes, not its path; and the optimizers' fixed
/// budgets, which the request does not set.
pub fn identity_settings(request: &SweepRequest) -> Result<BTreeMap<String, String>, Error> {
    let value = serde_json::to_value(request)
        .map_err(|e| Error::Failed(format!("cannot write the sweep's identity: {e}")))?;
    let serde_json::Value::Object(map) = value else {
        return Err(Error::Failed("the sweep's request is not a table".into()));
    };
    let mut settings = BTreeMap::new();
    for (key, value) in map {
        if NOT_IDENTITY.contains(&key.as_str()) {
            continue;
        }
        let text = match (key.as_str(), &value, &request.model.scenario) {
            ("scenario", _, Some(path)) => {
                let name = crate::input::path(&path.display().to_string());
                let bytes = std::fs::read(path).map_err(|e| Error::io(&name, e))?;
                format!("{} bytes, CRC-32 {:08x}", bytes.len(), crc32fast::hash(&bytes))
            }
            (_, serde_json::Value::Null, _) => "default".to_string(),
            (_, serde_json::Value::String(text), _) => text.clone(),
            (_, other, _) => other.to_string(),
        };
        settings.insert(key, text);
    }
    let o = request.search.settings();
    settings.insert(
        "optimizer budgets".into(),
        format!(
            "GA population {}, {} generations; PSO {} particles, {} iterations; L-BFGS {}, BFGS \
             {}, Nelder-Mead {} iterations; polish {} iterations, step {}, tolerance {} W/kg",
            o.ga_population,
            o.ga_generations,
            o.pso_particles,
            o.pso_iterations,
            o.lbfgs_iterations,
            o.bfgs_iterations,
            o.nelder_mead_iterations,
            o.polish_iterations,
            o.polish_step,
            o.polish_tolerance
        ),
    );
    Ok(settings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_and_share_every_site_once() {
        assert_eq!(Shard::parse("3/8"), Ok(Shard { index: 3, count: 8 }));
        for bad in ["0/4", "5/4", "1/0", "x/4", "1/4/2", "14", "", "-1/4", "1/2000000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let shards: Vec<Shard> = (1..=4).map(|i| Shard { index: i, count: 4 }).collect();
        for site in 0..37 {
            assert_eq!(shards.iter().filter(|s| s.holds(site)).count(), 1);
        }
        assert!((0..5).all(|s| Shard::WHOLE.holds(s)));
    }

    #[test]
    fn differences_name_each_setting() {
        let data = DataIdentity {
            file: "a.nc".into(),
            bytes: 10,
            crc32: "0000abcd".into(),
            velocity: "speed".into(),
            grid: (2, 3),
        };
        let settings = BTreeMap::from([("vars".to_string(), "d,pg,nu".to_string())]);
        let a = SweepIdentity {
            octcd_version: "0.1.0".into(),
            data: data.clone(),
            settings,
            shard: Shard { index: 1, count: 2 },
        };
        let mut b = a.clone();
        b.data.file = "elsewhere/a.nc".into();
        b.shard.index = 2;
        assert!(a.differences(&b, false).is_empty(), "the path and the shard's index do not count");
        assert_eq!(a.differences(&b, true).len(), 1);
        b.settings.insert("vars".into(), "d".into());
        b.data.crc32 = "ffffffff".into();
        let d = a.differences(&b, false);
        assert_eq!(d.len(), 2, "{d:?}");
        assert!(d.iter().any(|l| l.starts_with("--vars d,pg,nu against d")), "{d:?}");
    }

    /// Each parameter of a sweep's request but [`NOT_IDENTITY`] is in its identity: changing
    /// any one of them makes a resume refuse the journal, naming it. The table gives each
    /// parameter another valid value; a parameter added to the request and missing here fails
    /// the test.
    #[test]
    fn every_parameter_of_the_request_is_in_the_identity() {
        use crate::request::{SweepRequest, from_value};
        use serde_json::json;
        let scenario = tempfile::NamedTempFile::new().unwrap();
        std::fs::write(scenario.path(), "[planner]\ndepth_count = 9\n").unwrap();
        let other = [
            ("site", json!([26.0, -79.0])),
            ("max_site_distance_km", json!(5.0)),
            ("step_minutes", json!(30.0)),
            ("max_gap", json!(5)),
            ("qc", json!("all")),
            ("columns", json!({"speed": "spd"})),
            ("depth_positive", json!("up")),
            ("time_units", json!("seconds since 1970-01-01")),
            ("calendar", json!("standard")),
            ("allow_moving", json!(true)),
            ("depth_from_pressure", json!(true)),
            ("water_density", json!(1020.0)),
            ("scenario", json!(scenario.path())),
            ("design", json!([21.0, 650.0, 30.0])),
            ("bounds", json!({"d": [15.0, 21.0]})),
            ("planner", json!("dp")),
            ("horizon", json!(3)),
            ("depths", json!(9)),
            ("hold_depth", json!(80.0)),
            ("generator_smoothing_kw", json!(4.0)),
            ("fill_smoothing", json!(0.04)),
            ("weight_penalty_kw", json!(0.4)),
            ("temperature_kw", json!(9.0)),
            ("band", json!([40.0, 160.0])),
            ("seabed", json!(300.0)),
            ("vars", json!("d,pg")),
            ("surrogate", json!("qp")),
            ("seed", json!(7)),
            ("population", json!(30)),
            ("generations", json!(20)),
            ("method", json!("ga")),
            ("certify", json!(true)),
            ("certify_tolerance", json!(0.02)),
            ("certify_max_boxes", json!(100)),
        ];
        let base = SweepRequest::default();
        let settings = |r: &SweepRequest| identity_settings(r).unwrap();
        let identity = |settings| SweepIdentity {
            octcd_version: "0".into(),
            data: DataIdentity {
                file: "r.nc".into(),
                bytes: 1,
                crc32: "0".into(),
                velocity: "u".into(),
                grid: (1, 1),
            },
            settings,
            shard: Shard::WHOLE,
        };
        let keys = crate::request::keys::<SweepRequest>();
        for key in keys.iter().filter(|k| !NOT_IDENTITY.contains(&k.as_str())) {
            let Some((_, value)) = other.iter().find(|(k, _)| k == key) else {
                panic!("no other value of `{key}` in the table: is it in the identity?")
            };
            let changed: SweepRequest = from_value(json!({ key.as_str(): value })).unwrap();
            let (a, b) = (identity(settings(&base)), identity(settings(&changed)));
            let differences = a.differences(&b, true);
            let flag = Param::from_key(key).map(|p| p.flag()).unwrap();
            assert!(
                differences.iter().any(|d| d.starts_with(&format!("{flag} "))),
                "{key}: {differences:?}"
            );
        }
        for key in NOT_IDENTITY {
            assert!(keys.iter().any(|k| k == key), "{key} is a parameter");
        }
    }
}
