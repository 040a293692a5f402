//! The sweep's CF NetCDF on its (lat, lon) grid (`currents::grid_out`): files written to memory
//! and read back with `netcdf-reader`, the reader of `octcd`'s own NetCDF input, and every kind
//! of grid the file cannot describe refused before a byte is written.

use std::io;

use netcdf_reader::{NcAttrValue, NcAttribute, NcDimension, NcFile, NcFormat, NcType};
use octcd::currents::grid_out::{
    GridOutError, GridVariable, MAX_NAME_BYTES, MAX_STATUS_MEANINGS, QUANTITY_FILL, SiteGrid,
};

const MEANINGS: [&str; 5] = ["computed", "land", "too_shallow", "too_many_gaps", "not_run"];

/// Latitudes descending, as HYCOM-like files may give them, longitudes ascending.
const LATS: [f64; 3] = [27.0, 26.5, 26.0];
const LONS: [f64; 4] = [-80.0, -79.9, -79.8, -79.7];

/// Per-site P/m_t of a 3 × 4 grid: NaN where the status is not `computed`, and values that
/// only an exact double survives (a subnormal, -0, the largest double, a long fraction).
fn power_to_weight() -> Vec<f64> {
    vec![
        f64::NAN,
        0.1 + 0.2,
        -0.0,
        f64::NAN,
        5e-324,
        f64::MAX,
        1.0 / 3.0,
        f64::NAN,
        12.5,
        -1e300,
        f64::NAN,
        2.0,
    ]
}

fn status() -> Vec<u8> {
    vec![1, 0, 0, 2, 0, 0, 0, 3, 0, 0, 4, 0]
}

fn globals() -> Vec<(&'static str, String)> {
    vec![
        ("title", "octcd sweep".to_string()),
        ("history", "octcd sweep --currents region.nc".to_string()),
        ("octcd_version", "0.1.0".to_string()),
    ]
}

/// The bytes `grid` writes.
fn written(grid: &SiteGrid) -> Vec<u8> {
    let mut bytes = Vec::new();
    grid.write_netcdf(&mut bytes).unwrap();
    bytes
}

fn attribute_text(a: &NcAttribute) -> String {
    match &a.value {
        NcAttrValue::Chars(s) => s.clone(),
        other => panic!("attribute {} is {other:?}, not text", a.name),
    }
}

/// Every attribute of `attrs` but `_FillValue` and `flag_values`, as (name, text).
fn texts(attrs: &[NcAttribute]) -> Vec<(String, String)> {
    attrs
        .iter()
        .filter(|a| a.name != "_FillValue" && a.name != "flag_values")
        .map(|a| (a.name.clone(), attribute_text(a)))
        .collect()
}

fn pairs(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter().map(|(n, v)| (n.to_string(), v.to_string())).collect()
}

fn dimension_names(file: &NcFile, name: &str) -> Vec<String> {
    file.variable(name).unwrap().dimensions().iter().map(|d| d.name.clone()).collect()
}

/// A double variable's values as stored, without any masking.
fn raw(file: &NcFile, name: &str) -> Vec<f64> {
    assert_eq!(file.variable(name).unwrap().dtype(), &NcType::Double, "{name} is a double");
    file.read_variable::<f64>(name).unwrap().iter().copied().collect()
}

#[test]
fn a_grid_is_written_with_its_axes_quantities_and_status() {
    let ptw = power_to_weight();
    let depth: Vec<f64> =
        (0..12).map(|i| if i % 5 == 0 { f64::NAN } else { 100.0 + i as f64 }).collect();
    let status = status();
    let globals = globals();
    let variables = [
        GridVariable {
            name: "power_to_weight_w_per_kg",
            long_name: "P/m_t of the optimal design",
            units: "W kg-1",
            values: &ptw,
        },
        GridVariable { name: "deployment_depth_m", long_name: "depth", units: "m", values: &depth },
    ];
    let grid = SiteGrid {
        lats_deg: &LATS,
        lons_deg: &LONS,
        variables: &variables,
        status: &status,
        status_meanings: &MEANINGS,
        global: &globals,
    };
    let file = NcFile::from_vec(written(&grid)).unwrap();
    assert_eq!(file.format(), NcFormat::Classic);
    assert_eq!(
        file.dimensions().unwrap(),
        [
            NcDimension { name: "lat".into(), size: 3, is_unlimited: false },
            NcDimension { name: "lon".into(), size: 4, is_unlimited: false },
        ]
    );
    assert_eq!(
        texts(file.global_attributes().unwrap()),
        pairs(&[
            ("Conventions", "CF-1.8"),
            ("title", "octcd sweep"),
            ("history", "octcd sweep --currents region.nc"),
            ("octcd_version", "0.1.0"),
        ])
    );
    let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
    assert_eq!(names, ["lat", "lon", "power_to_weight_w_per_kg", "deployment_depth_m", "status"]);

    // Coordinate variables, in the given order (descending latitudes stay descending).
    for (name, standard_name, units, axis, values) in [
        ("lat", "latitude", "degrees_north", "Y", &LATS[..]),
        ("lon", "longitude", "degrees_east", "X", &LONS[..]),
    ] {
        assert_eq!(dimension_names(&file, name), [name]);
        let var = file.variable(name).unwrap();
        assert_eq!(
            texts(var.attributes()),
            pairs(&[
                ("standard_name", standard_name),
                ("long_name", standard_name),
                ("units", units),
                ("axis", axis),
            ])
        );
        assert!(var.attribute("_FillValue").is_none(), "a coordinate has no fill");
        assert_eq!(raw(&file, name), values);
    }

    // Quantities: NaN is stored as the fill and read back masked; the rest exactly.
    for variable in &variables {
        let var = file.variable(variable.name).unwrap();
        assert_eq!(dimension_names(&file, variable.name), ["lat", "lon"]);
        assert_eq!(
            texts(var.attributes()),
            pairs(&[("long_name", variable.long_name), ("units", variable.units)])
        );
        let fill = &var.attribute("_FillValue").unwrap().value;
        assert_eq!(fill, &NcAttrValue::Doubles(vec![9.969209968386869e36]));
        let stored = raw(&file, variable.name);
        let masked = file.read_variable_unpacked_masked(variable.name).unwrap();
        assert_eq!(masked.shape(), [3, 4]);
        for (i, ((&want, &stored), &got)) in
            variable.values.iter().zip(&stored).zip(masked.iter()).enumerate()
        {
            if want.is_nan() {
                assert_eq!(stored, QUANTITY_FILL, "{} {i}: the fill is stored", variable.name);
                assert!(got.is_nan(), "{} {i}: masked", variable.name);
            } else {
                assert_eq!(got.to_bits(), want.to_bits(), "{} {i}: {got} vs {want}", variable.name);
            }
        }
    }

    // Status: a byte with its flags, the codes as given.
    let var = file.variable("status").unwrap();
    assert_eq!(var.dtype(), &NcType::Byte);
    assert_eq!(dimension_names(&file, "status"), ["lat", "lon"]);
    assert_eq!(
        texts(var.attributes()),
        pairs(&[
            ("long_name", "status of the site in the sweep"),
            ("flag_meanings", "computed land too_shallow too_many_gaps not_run"),
        ])
    );
    assert_eq!(
        var.attribute("flag_values").unwrap().value,
        NcAttrValue::Bytes(vec![0, 1, 2, 3, 4])
    );
    let codes: Vec<i8> = file.read_variable::<i8>("status").unwrap().iter().copied().collect();
    let want: Vec<i8> = status.iter().map(|&c| c as i8).collect();
    assert_eq!(codes, want);
}

#[test]
fn a_single_site_without_quantities_is_a_grid() {
    let grid = SiteGrid {
        lats_deg: &[-90.0],
        lons_deg: &[360.0],
        variables: &[],
        status: &[0],
        status_meanings: &["land"],
        global: &[],
    };
    let file = NcFile::from_vec(written(&grid)).unwrap();
    let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
    assert_eq!(names, ["lat", "lon", "status"]);
    assert_eq!(texts(file.global_attributes().unwrap()), pairs(&[("Conventions", "CF-1.8")]));
    assert_eq!(raw(&file, "lat"), [-90.0]);
    assert_eq!(raw(&file, "lon"), [360.0]);
    let flags = &file.variable("status").unwrap().attribute("flag_values").unwrap().value;
    assert_eq!(flags, &NcAttrValue::Bytes(vec![0]));
}

#[test]
fn the_largest_status_code_and_longest_name_fit() {
    let meanings: Vec<String> = (0..MAX_STATUS_MEANINGS).map(|c| format!("reason_{c}")).collect();
    let meanings: Vec<&str> = meanings.iter().map(String::as_str).collect();
    let name = "q".repeat(MAX_NAME_BYTES);
    let values = [1.5, 2.5];
    let variables = [GridVariable { name: &name, long_name: "q", units: "1", values: &values }];
    let grid = SiteGrid {
        lats_deg: &[10.0],
        lons_deg: &[20.0, 21.0],
        variables: &variables,
        status: &[0, 127],
        status_meanings: &meanings,
        global: &[],
    };
    let file = NcFile::from_vec(written(&grid)).unwrap();
    let var = file.variable("status").unwrap();
    let flags = (0..=i8::MAX).collect::<Vec<i8>>();
    assert_eq!(var.attribute("flag_values").unwrap().value, NcAttrValue::Bytes(flags));
    assert_eq!(attribute_text(var.attribute("flag_meanings").unwrap()).split(' ').count(), 128);
    let codes: Vec<i8> = file.read_variable::<i8>("status").unwrap().iter().copied().collect();
    assert_eq!(codes, [0, 127]);
    assert_eq!(raw(&file, &name), values);
}

/// The error `grid` is refused with, after checking that nothing was written and the kind.
fn refused(grid: &SiteGrid) -> (GridOutError, String) {
    let mut bytes = Vec::new();
    let e = grid.write_netcdf(&mut bytes).unwrap_err();
    assert!(bytes.is_empty(), "nothing written for {e}");
    assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{e}");
    let inner = e.get_ref().and_then(|e| e.downcast_ref::<GridOutError>()).cloned();
    (inner.unwrap_or_else(|| panic!("{e} carries no GridOutError")), e.to_string())
}

/// A good 3 × 4 grid of one quantity, to break one part at a time.
struct Parts {
    lats: Vec<f64>,
    lons: Vec<f64>,
    name: String,
    values: Vec<f64>,
    status: Vec<u8>,
    meanings: Vec<String>,
    global: Vec<(&'static str, String)>,
}

impl Parts {
    fn good() -> Parts {
        Parts {
            lats: LATS.to_vec(),
            lons: LONS.to_vec(),
            name: "power_to_weight_w_per_kg".into(),
            values: power_to_weight(),
            status: status(),
            meanings: MEANINGS.iter().map(|m| m.to_string()).collect(),
            global: globals(),
        }
    }

    /// What writing these parts is refused with.
    fn refused(&self) -> (GridOutError, String) {
        let variables = [GridVariable {
            name: &self.name,
            long_name: "P/m_t",
            units: "W kg-1",
            values: &self.values,
        }];
        let meanings: Vec<&str> = self.meanings.iter().map(String::as_str).collect();
        refused(&SiteGrid {
            lats_deg: &self.lats,
            lons_deg: &self.lons,
            variables: &variables,
            status: &self.status,
            status_meanings: &meanings,
            global: &self.global,
        })
    }
}

/// `change` applied to good parts, and what they are then refused with.
fn refused_with(change: impl FnOnce(&mut Parts)) -> (GridOutError, String) {
    let mut parts = Parts::good();
    change(&mut parts);
    parts.refused()
}

#[test]
fn the_good_parts_are_written() {
    let parts = Parts::good();
    let variables =
        [GridVariable { name: &parts.name, long_name: "", units: "", values: &parts.values }];
    let grid = SiteGrid {
        lats_deg: &parts.lats,
        lons_deg: &parts.lons,
        variables: &variables,
        status: &parts.status,
        status_meanings: &MEANINGS,
        global: &parts.global,
    };
    assert!(!written(&grid).is_empty());
}

#[test]
fn empty_axes_are_refused() {
    let (e, text) = refused_with(|p| {
        p.lats.clear();
        p.values.clear();
        p.status.clear();
    });
    assert_eq!(e, GridOutError::EmptyAxis { axis: "latitude" });
    assert!(text.contains("latitude axis is empty"), "{text}");
    let (e, _) = refused_with(|p| p.lons.clear());
    assert_eq!(e, GridOutError::EmptyAxis { axis: "longitude" });
}

#[test]
fn coordinates_must_be_finite_on_the_globe_and_strictly_monotonic() {
    for (lats, lons, axis, index, problem) in [
        (vec![27.0, f64::NAN, 26.0], LONS.to_vec(), "latitude", 1, "finite"),
        (LATS.to_vec(), vec![-80.0, -79.9, f64::INFINITY, -79.7], "longitude", 2, "finite"),
        (vec![f64::NEG_INFINITY, 26.5, 26.0], LONS.to_vec(), "latitude", 0, "finite"),
        (vec![91.0, 26.5, 26.0], LONS.to_vec(), "latitude", 0, "-90 to 90"),
        (LATS.to_vec(), vec![-181.0, -79.9, -79.8, -79.7], "longitude", 0, "-180 to 360"),
        (LATS.to_vec(), vec![350.0, 355.0, 360.0, 360.5], "longitude", 3, "-180 to 360"),
        (vec![27.0, 26.0, 26.5], LONS.to_vec(), "latitude", 2, "monotonic"),
        (vec![26.0, 26.0, 26.5], LONS.to_vec(), "latitude", 1, "monotonic"),
        (LATS.to_vec(), vec![170.0, 175.0, -180.0, -175.0], "longitude", 2, "antimeridian"),
        (LATS.to_vec(), vec![-80.0, -79.9, -79.9, -79.7], "longitude", 2, "monotonic"),
    ] {
        let (e, text) = refused_with(|p| {
            p.lats = lats.clone();
            p.lons = lons.clone();
        });
        match e {
            GridOutError::Coordinate { axis: a, index: i, .. } => {
                assert_eq!((a, i), (axis, index), "{text}")
            }
            other => panic!("{lats:?} {lons:?}: {other:?}"),
        }
        assert!(
            text.contains(problem) && text.starts_with(&format!("{axis} {index} is")),
            "{text}"
        );
    }
}

#[test]
fn values_must_be_one_per_site() {
    let (e, text) = refused_with(|p| {
        p.status.pop();
    });
    assert_eq!(e, GridOutError::Length { what: "status".into(), got: 11, lats: 3, lons: 4 });
    assert_eq!(text, "status has 11 values, expected one per site: 3 latitudes × 4 longitudes");
    let (e, _) = refused_with(|p| p.values.push(1.0));
    assert_eq!(
        e,
        GridOutError::Length { what: "power_to_weight_w_per_kg".into(), got: 13, lats: 3, lons: 4 }
    );
    // The same count in the other layout is still one value per site.
    let (e, _) = refused_with(|p| p.lons.push(-79.6));
    assert!(matches!(e, GridOutError::Length { got: 12, lats: 3, lons: 5, .. }), "{e:?}");
}

#[test]
fn variable_names_must_be_cf_names_and_distinct() {
    let long = "q".repeat(MAX_NAME_BYTES + 1);
    for (name, problem) in [
        ("", "is empty"),
        ("2nd_design", "begin with a letter"),
        ("_hidden", "begin with a letter"),
        ("power to weight", "letters, digits and underscores"),
        ("a/b", "letters, digits and underscores"),
        ("p-m", "letters, digits and underscores"),
        ("vitesse_é", "letters, digits and underscores"),
        (long.as_str(), "256 bytes"),
    ] {
        let (e, text) = refused_with(|p| p.name = name.to_string());
        assert!(matches!(e, GridOutError::Name { kind: "variable", .. }), "{name}: {e:?}");
        assert!(text.contains(problem), "{text}");
    }
    let (e, text) = refused_with(|p| p.name = "bad\u{1b}[31m name".into());
    assert!(text.contains("bad\\u{1b}[31m name"), "escaped: {text} ({e:?})");

    for own in ["lat", "LON", "Status"] {
        let (e, text) = refused_with(|p| p.name = own.to_string());
        let taken_by = own.to_ascii_lowercase();
        assert_eq!(
            e,
            GridOutError::DuplicateName { kind: "variable", name: own.into(), taken_by },
            "{text}"
        );
    }
    // Two quantities that differ in case.
    let values = power_to_weight();
    let status = status();
    let variables = [
        GridVariable { name: "depth_m", long_name: "depth", units: "m", values: &values },
        GridVariable { name: "Depth_m", long_name: "depth", units: "m", values: &values },
    ];
    let (e, text) = refused(&SiteGrid {
        lats_deg: &LATS,
        lons_deg: &LONS,
        variables: &variables,
        status: &status,
        status_meanings: &MEANINGS,
        global: &[],
    });
    assert_eq!(
        e,
        GridOutError::DuplicateName {
            kind: "variable",
            name: "Depth_m".into(),
            taken_by: "depth_m".into()
        }
    );
    assert!(text.contains("differ other than in case"), "{text}");
}

#[test]
fn global_attribute_names_must_be_cf_names_and_not_the_writers() {
    let (e, _) = refused_with(|p| p.global.push(("Conventions", "CF-1.11".into())));
    assert!(
        matches!(&e, GridOutError::DuplicateName { kind: "global attribute", taken_by, .. } if taken_by == "Conventions"),
        "{e:?}"
    );
    let (e, _) = refused_with(|p| p.global.push(("TITLE", "again".into())));
    assert!(
        matches!(&e, GridOutError::DuplicateName { name, taken_by, .. } if name == "TITLE" && taken_by == "title"),
        "{e:?}"
    );
    let (e, text) = refused_with(|p| p.global.push(("octcd version", "0.1.0".into())));
    assert!(matches!(e, GridOutError::Name { kind: "global attribute", .. }), "{e:?}");
    assert!(text.starts_with("global attribute name `octcd version`"), "{text}");
}

#[test]
fn status_meanings_must_be_distinct_flag_words_of_a_byte() {
    let (e, text) = refused_with(|p| p.meanings.clear());
    assert_eq!(e, GridOutError::MeaningCount { count: 0 });
    assert!(text.contains("needs 1 to 128"), "{text}");
    let (e, _) =
        refused_with(|p| p.meanings = (0..=MAX_STATUS_MEANINGS).map(|c| format!("m{c}")).collect());
    assert_eq!(e, GridOutError::MeaningCount { count: 129 });

    for (meaning, problem) in [("", "empty"), ("too shallow", "no blanks"), ("a,b", "letters")] {
        let (e, text) = refused_with(|p| p.meanings[2] = meaning.to_string());
        assert!(matches!(e, GridOutError::Meaning { code: 2, .. }), "{meaning:?}: {e:?}");
        assert!(text.contains(problem), "{text}");
    }
    // CF's five marks are words.
    let mut parts = Parts::good();
    parts.meanings[4] = "not_run-yet.v2+@x".into();
    let variables =
        [GridVariable { name: &parts.name, long_name: "", units: "1", values: &parts.values }];
    let meanings: Vec<&str> = parts.meanings.iter().map(String::as_str).collect();
    let grid = SiteGrid {
        lats_deg: &parts.lats,
        lons_deg: &parts.lons,
        variables: &variables,
        status: &parts.status,
        status_meanings: &meanings,
        global: &[],
    };
    let file = NcFile::from_vec(written(&grid)).unwrap();
    let flags =
        attribute_text(file.variable("status").unwrap().attribute("flag_meanings").unwrap());
    assert!(flags.ends_with(" not_run-yet.v2+@x"), "{flags}");

    let (e, text) = refused_with(|p| p.meanings[3] = "land".into());
    assert_eq!(e, GridOutError::RepeatedMeaning { first: 1, code: 3, meaning: "land".into() });
    assert!(text.contains("1 and 3 are both `land`"), "{text}");
}

#[test]
fn a_status_past_the_meanings_names_its_site() {
    let (e, text) = refused_with(|p| p.status[6] = 5);
    assert_eq!(
        e,
        GridOutError::Status {
            code: 5,
            row: 1,
            column: 2,
            lat_deg: 26.5,
            lon_deg: -79.8,
            meanings: 5
        }
    );
    assert_eq!(
        text,
        "status 5 of the site at row 1, column 2 (26.5 °N, -79.8 °E) has no meaning: there are \
         5 (codes 0 to 4)"
    );
    let (e, _) = refused_with(|p| p.status[11] = u8::MAX);
    assert!(matches!(e, GridOutError::Status { code: 255, row: 2, column: 3, .. }), "{e:?}");
}

#[test]
fn a_value_equal_to_the_fill_is_refused_not_lost() {
    let (e, text) = refused_with(|p| p.values[9] = QUANTITY_FILL);
    assert_eq!(
        e,
        GridOutError::FillValue {
            variable: "power_to_weight_w_per_kg".into(),
            row: 2,
            column: 1,
            lat_deg: 26.0,
            lon_deg: -79.9
        }
    );
    assert!(text.contains("_FillValue") && text.contains("NaN"), "{text}");
    // Its neighbours are values like any other.
    let mut parts = Parts::good();
    parts.values[9] = f64::from_bits(QUANTITY_FILL.to_bits() + 1);
    let variables =
        [GridVariable { name: &parts.name, long_name: "", units: "1", values: &parts.values }];
    let grid = SiteGrid {
        lats_deg: &parts.lats,
        lons_deg: &parts.lons,
        variables: &variables,
        status: &parts.status,
        status_meanings: &MEANINGS,
        global: &[],
    };
    let file = NcFile::from_vec(written(&grid)).unwrap();
    let masked = file.read_variable_unpacked_masked(&parts.name).unwrap();
    assert_eq!(masked.iter().nth(9).copied(), Some(parts.values[9]));
}

#[test]
fn a_failing_sink_returns_its_own_error() {
    struct Closed;
    impl io::Write for Closed {
        fn write(&mut self, _: &[u8]) -> io::Result<usize> {
            Err(io::Error::from(io::ErrorKind::BrokenPipe))
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }
    let status = status();
    let grid = SiteGrid {
        lats_deg: &LATS,
        lons_deg: &LONS,
        variables: &[],
        status: &status,
        status_meanings: &MEANINGS,
        global: &[],
    };
    let e = grid.write_netcdf(&mut Closed).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::BrokenPipe);
}
