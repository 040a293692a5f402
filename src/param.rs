//! The parameters a user gives by name, and how each surface names them (docs/cli.md,
//! "Validation rules"; docs/python.md, "Errors").
//!
//! Every setting of a request ([`crate::request`]) has one [`Param`]: its key is the request's
//! field, the Python keyword and (with dashes) the command-line flag, so that one rule can name
//! the value it refuses in the words of whoever gave it: `--max-gap` on the command line,
//! `max_gap` in Python. Messages are written once, in the command line's words; [`render`]
//! turns the flags they mention into the other surface's words.

use std::fmt;

/// Where a request came from, as its messages must name its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Surface {
    /// The `octcd` binary: `--max-gap`.
    #[default]
    CommandLine,
    /// The Python package: `max_gap`.
    Python,
}

macro_rules! params {
    ($($(#[$doc:meta])* $variant:ident => $key:literal,)*) => {
        /// A parameter of a request, by its key (docs/cli.md lists each flag, docs/python.md
        /// each keyword).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Param {
            $($(#[$doc])* $variant,)*
        }

        impl Param {
            /// Every parameter.
            pub const ALL: &'static [Param] = &[$(Param::$variant,)*];

            /// The key: the request's field, the Python keyword, the flag without its dashes
            /// and with `_` for `-`.
            pub fn key(self) -> &'static str {
                match self {
                    $(Param::$variant => $key,)*
                }
            }
        }
    };
}

params! {
    /// `--currents FILE`: the current data.
    Currents => "currents",
    /// `--site LAT,LON`: the water column of a gridded file.
    Site => "site",
    /// `--step-minutes M`: the planning step.
    StepMinutes => "step_minutes",
    /// `--max-gap STEPS`: the longest gap filled.
    MaxGap => "max_gap",
    /// `--qc FLAGS`: the quality flags kept.
    Qc => "qc",
    /// `--columns MAP`: a CSV's column names.
    Columns => "columns",
    /// `--depth-positive down|up`: a CSV's depth direction.
    DepthPositive => "depth_positive",
    /// `--time-units UNITS`: what a CSV's numeric times count.
    TimeUnits => "time_units",
    /// `--calendar standard|proleptic_gregorian`: a NetCDF time axis's missing or `none`
    /// calendar.
    Calendar => "calendar",
    /// `--allow-moving`: a moving platform read at its mean position.
    AllowMoving => "allow_moving",
    /// `--depth-from-pressure`: a dolfyn file's depth from its pressure.
    DepthFromPressure => "depth_from_pressure",
    /// `--max-site-distance-km KM`: the farthest a `--site`'s grid point may be.
    MaxSiteDistance => "max_site_distance_km",
    /// `--water-density KG_M3`: the density `--depth-from-pressure` uses.
    WaterDensity => "water_density",
    /// `--scenario FILE.toml`.
    Scenario => "scenario",
    /// `--design D,PG,NU[,CABLE]`.
    Design => "design",
    /// `--bounds NAME=LO:HI,...`.
    Bounds => "bounds",
    /// `--planner`.
    Planner => "planner",
    /// `--horizon T`.
    Horizon => "horizon",
    /// `--depths N`.
    Depths => "depths",
    /// `--hold-depth M`: the depth `--planner hold` holds, m.
    HoldDepth => "hold_depth",
    /// `--generator-smoothing-kw`.
    GeneratorSmoothingKw => "generator_smoothing_kw",
    /// `--fill-smoothing`.
    FillSmoothing => "fill_smoothing",
    /// `--weight-penalty-kw`.
    WeightPenaltyKw => "weight_penalty_kw",
    /// `--temperature-kw`.
    TemperatureKw => "temperature_kw",
    /// `--band MIN:MAX`: the operating depth band, m.
    Band => "band",
    /// `--seabed M`: the seabed's depth at the anchor, m.
    Seabed => "seabed",
    /// `--vars`: the free design variables.
    Vars => "vars",
    /// `--method`.
    Method => "method",
    /// `--surrogate soft|qp`.
    Surrogate => "surrogate",
    /// `--seed`.
    Seed => "seed",
    /// `--threads`.
    Threads => "threads",
    /// `--population`: the GA's.
    Population => "population",
    /// `--generations`: the GA's.
    Generations => "generations",
    /// `--tolerance`: the certificate's relative gap.
    Tolerance => "tolerance",
    /// `--max-boxes`: the certificate's box limit.
    MaxBoxes => "max_boxes",
    /// `--time-limit-s`: the certificate's time limit.
    TimeLimitS => "time_limit_s",
    /// `--seed-from`: the methods that seed the certificate.
    SeedFrom => "seed_from",
    /// `--span`: the sensitivity sweep's half-width.
    Span => "span",
    /// `--points`: the sensitivity sweep's points.
    Points => "points",
    /// `--certify`: the sweep's certificate at every site.
    Certify => "certify",
    /// `--certify-tolerance`.
    CertifyTolerance => "certify_tolerance",
    /// `--certify-max-boxes`.
    CertifyMaxBoxes => "certify_max_boxes",
    /// `--certify-time-limit-s`.
    CertifyTimeLimitS => "certify_time_limit_s",
    /// `--shard I/N`.
    Shard => "shard",
    /// `--skip`: the parts of the study left out.
    Skip => "skip",
    /// `--days`: a synthetic record's length.
    Days => "days",
    /// `--profile`: the synthetic site.
    Profile => "profile",
    /// `--region`: a synthetic region.
    Region => "region",
    /// `--grid ROWSxCOLS`: its size.
    Grid => "grid",
    /// `--out`: the output file or folder (the command line's only).
    Out => "out",
    /// `--figures DIR` (the command line's only).
    Figures => "figures",
}

impl Param {
    /// The parameter whose key is `key`, if any.
    pub fn from_key(key: &str) -> Option<Param> {
        Param::ALL.iter().copied().find(|p| p.key() == key)
    }

    /// The parameter whose command-line flag is `flag` (`--max-gap`), if any.
    pub fn from_flag(flag: &str) -> Option<Param> {
        let key = flag.strip_prefix("--")?;
        Param::ALL.iter().copied().find(|p| p.key().replace('_', "-") == key)
    }

    /// The command-line flag, `--max-gap`.
    pub fn flag(self) -> String {
        format!("--{}", self.key().replace('_', "-"))
    }

    /// How `surface` names it: the flag, or the keyword.
    pub fn name(self, surface: Surface) -> String {
        match surface {
            Surface::CommandLine => self.flag(),
            Surface::Python => self.key().to_string(),
        }
    }
}

impl fmt::Display for Param {
    /// As the command line names it (messages are written in its words, [`render`]).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.flag())
    }
}

/// `message`, written in the command line's words, in `surface`'s: every flag of a [`Param`]
/// it mentions (`--max-gap`, outside backquotes, which hold echoed input) becomes the surface's
/// name of it. Other text is left as it is.
pub fn render(message: &str, surface: Surface) -> String {
    if surface == Surface::CommandLine || !message.contains("--") {
        return message.to_string();
    }
    let mut out = String::with_capacity(message.len());
    let (mut quoted, mut previous) = (false, ' ');
    let mut rest = message;
    while let Some(c) = rest.chars().next() {
        if c == '`' {
            quoted = !quoted;
        }
        let word_start = !(previous.is_alphanumeric() || previous == '-');
        if !quoted && word_start && rest.starts_with("--") {
            let len = 2 + rest[2..]
                .find(|c: char| !(c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-'))
                .unwrap_or(rest.len() - 2);
            if let Some(param) = Param::from_flag(rest[..len].trim_end_matches('-')) {
                out.push_str(&param.name(surface));
                rest = &rest[param.flag().len()..];
                previous = 'x';
                continue;
            }
        }
        previous = c;
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_flags_read_back() {
        for (i, p) in Param::ALL.iter().enumerate() {
            assert!(Param::ALL[..i].iter().all(|q| q.key() != p.key()), "{p:?}");
            assert_eq!(Param::from_flag(&p.flag()), Some(*p));
            assert_eq!(Param::from_key(p.key()), Some(*p));
        }
    }

    #[test]
    fn python_names_keywords_and_leaves_the_rest() {
        let text = "--max-gap: 200 steps; use a shorter --horizon, fewer --depths or `--depths`";
        assert_eq!(
            render(text, Surface::Python),
            "max_gap: 200 steps; use a shorter horizon, fewer depths or `--depths`"
        );
        assert_eq!(render(text, Surface::CommandLine), text);
        assert_eq!(
            render("--nothing-known and x--depths", Surface::Python),
            "--nothing-known and x--depths"
        );
        assert_eq!(render("(--time-limit-s)", Surface::Python), "(time_limit_s)");
    }
}
