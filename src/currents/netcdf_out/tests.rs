//! Files written to memory and read back with `netcdf-reader`.

// Checked by hand with xarray 2026.9.0 (netCDF4 and scipy engines), numpy 2.4, pandas 3.1: the
// file of the embedded field opens, its time decodes to the CSV's stamps as datetime64[ns], and
// its speeds equal the CSV's exactly (`True True True`):
//
//     python -c "import xarray as xr, pandas as pd; ds = xr.open_dataset('embedded.nc'); c = pd.read_csv('data/florida_current_synthetic.csv').pivot(index='time', columns='depth_m', values='speed_m_s'); print((ds.time.values == pd.to_datetime(c.index).tz_localize(None).values).all(), (ds.depth.values == c.columns.values).all(), (ds.speed.values == c.values).all())"
//
// (`octcd synth --out x.nc` makes the same record with unrounded speeds: `ds.speed.round(4)`
// equals the CSV.) IOOS compliance-checker 6.1 `--test=cf:1.8` passes the embedded field's
// file with and without a site, and fields of plain hours and of sub-second stamps.

use super::time::{NO_DATES_COMMENT, epoch_text};
use super::*;
use netcdf_reader::{NcAttrValue, NcAttribute, NcDimension, NcFile};

/// The file `field` makes with `about`.
fn written(field: &CurrentField, about: &NetcdfAbout) -> Vec<u8> {
    let mut bytes = Vec::new();
    field.write_netcdf(&mut bytes, about).unwrap();
    bytes
}

/// Every attribute as (name, text); all of them are text.
fn texts(attrs: &[NcAttribute]) -> Vec<(String, String)> {
    let text = |a: &NcAttribute| match &a.value {
        NcAttrValue::Chars(s) => s.clone(),
        other => panic!("attribute {} is {other:?}, not text", a.name),
    };
    attrs.iter().map(|a| (a.name.clone(), text(a))).collect()
}

fn pairs(list: &[(&str, &str)]) -> Vec<(String, String)> {
    list.iter().map(|(n, v)| (n.to_string(), v.to_string())).collect()
}

/// A variable's values, exactly as stored.
fn values(file: &NcFile, name: &str) -> Vec<f64> {
    let var = file.variable(name).unwrap();
    assert_eq!(var.dtype(), &netcdf_reader::NcType::Double, "{name} is a double");
    let mut out = vec![0.0; var.num_elements().unwrap() as usize];
    file.read_variable_into::<f64>(name, &mut out).unwrap();
    out
}

fn dimension_names(var: &netcdf_reader::NcVariable) -> Vec<&str> {
    var.dimensions().iter().map(|d| d.name.as_str()).collect()
}

/// A field of `labels` at one second or more apart, times from `times_h`.
fn field(labels: &[&str], times_h: Vec<f64>) -> CurrentField {
    let labels = labels.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let speeds = (0..labels.len() * 2).map(|i| 0.1 + 0.01 * i as f64).collect();
    CurrentField::new(labels, times_h, vec![10.0, 15.0], speeds).unwrap()
}

/// The time variable's units and values of `field`.
fn time_of(field: &CurrentField) -> (String, Vec<f64>) {
    let file = NcFile::from_vec(written(field, &NetcdfAbout::default())).unwrap();
    let units = file.variable("time").unwrap().attribute("units").unwrap().value.clone();
    (units.as_string().unwrap(), values(&file, "time"))
}

#[test]
fn the_embedded_field_is_written_whole_and_exact() {
    let field = CurrentField::embedded_default();
    let about = NetcdfAbout {
        source: "octcd synth, seed 20170901".into(),
        site: None,
        history: "octcd synth --out x.nc".into(),
    };
    let file = NcFile::from_vec(written(&field, &about)).unwrap();
    assert_eq!(file.format(), NcFormat::Classic);
    assert_eq!(
        file.dimensions().unwrap(),
        [
            NcDimension { name: "time".into(), size: 720, is_unlimited: false },
            NcDimension { name: "depth".into(), size: 79, is_unlimited: false },
        ]
    );
    assert_eq!(
        texts(file.global_attributes().unwrap()),
        pairs(&[
            ("Conventions", "CF-1.8"),
            ("title", "Ocean current speed profiles"),
            ("source", "octcd synth, seed 20170901"),
            ("history", "octcd synth --out x.nc"),
        ])
    );
    let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
    assert_eq!(names, ["time", "depth", "speed"]);

    let time = file.variable("time").unwrap();
    assert_eq!(dimension_names(time), ["time"]);
    assert_eq!(
        texts(time.attributes()),
        pairs(&[
            ("standard_name", "time"),
            ("long_name", "time"),
            ("units", "hours since 2017-09-01 00:00:00"),
            ("calendar", "proleptic_gregorian"),
            ("axis", "T"),
        ])
    );
    let depth = file.variable("depth").unwrap();
    assert_eq!(dimension_names(depth), ["depth"]);
    assert_eq!(
        texts(depth.attributes()),
        pairs(&[
            ("standard_name", "depth"),
            ("long_name", "depth of the bin below the sea surface"),
            ("units", "m"),
            ("positive", "down"),
            ("axis", "Z"),
        ])
    );
    let speed = file.variable("speed").unwrap();
    assert_eq!(dimension_names(speed), ["time", "depth"]);
    assert_eq!(
        texts(speed.attributes()),
        pairs(&[
            ("standard_name", "sea_water_speed"),
            ("long_name", "current speed"),
            ("units", "m s-1"),
        ])
    );

    // Hourly: the hours since the first stamp are whole, and the field's times exactly.
    assert_eq!(values(&file, "time"), field.times_h);
    assert_eq!(values(&file, "depth"), field.bin_depths_m);
    let speeds = values(&file, "speed");
    assert_eq!(speeds.len(), field.speed_m_s.len());
    for (i, (got, want)) in speeds.iter().zip(&field.speed_m_s).enumerate() {
        assert_eq!(got.to_bits(), want.to_bits(), "speed {i}");
    }
}

#[test]
fn a_site_makes_a_time_series_of_profiles() {
    let field = CurrentField::embedded_default();
    let about = NetcdfAbout { site: Some((26.09, -79.85)), ..Default::default() };
    let file = NcFile::from_vec(written(&field, &about)).unwrap();
    assert_eq!(
        texts(file.global_attributes().unwrap()),
        pairs(&[
            ("Conventions", "CF-1.8"),
            ("title", "Ocean current speed profiles"),
            ("featureType", "timeSeriesProfile"),
        ])
    );
    let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
    assert_eq!(names, ["lat", "lon", "time", "depth", "speed"]);
    for (name, standard_name, units, value) in
        [("lat", "latitude", "degrees_north", 26.09), ("lon", "longitude", "degrees_east", -79.85)]
    {
        let var = file.variable(name).unwrap();
        assert!(var.dimensions().is_empty(), "{name} is a scalar");
        let long_name = format!("{standard_name} of the site");
        assert_eq!(
            texts(var.attributes()),
            pairs(&[("standard_name", standard_name), ("long_name", &long_name), ("units", units)])
        );
        assert_eq!(values(&file, name), [value]);
    }
    let speed = file.variable("speed").unwrap();
    assert_eq!(speed.attribute("coordinates").unwrap().value.as_string().unwrap(), "lat lon");
    assert_eq!(values(&file, "speed"), field.speed_m_s);
}

#[test]
fn plain_hours_are_written_since_a_nominal_epoch_with_a_comment() {
    let f = field(&["420000.5", "420001", "420001.5"], vec![420_000.5, 420_001.0, 420_001.5]);
    let file = NcFile::from_vec(written(&f, &NetcdfAbout::default())).unwrap();
    let time = file.variable("time").unwrap();
    assert_eq!(
        texts(time.attributes()),
        pairs(&[
            ("standard_name", "time"),
            ("long_name", "time"),
            ("units", "hours since 1970-01-01 00:00:00"),
            ("calendar", "proleptic_gregorian"),
            ("axis", "T"),
            ("comment", NO_DATES_COMMENT),
        ])
    );
    assert_eq!(values(&file, "time"), [420_000.5, 420_001.0, 420_001.5]);
    assert_eq!(values(&file, "speed"), f.speed_m_s);
}

#[test]
fn sub_second_stamps_keep_their_fraction_in_the_epoch() {
    let s = 1.0 / 3600.0;
    let f = field(
        &["2024-03-10T12:00:00.250Z", "2024-03-10T12:00:01.250Z", "2024-03-10T12:00:02.250Z"],
        vec![0.0, s, 2.0 * s],
    );
    assert_eq!(time_of(&f), ("seconds since 2024-03-10 12:00:00.25".into(), vec![0.0, 1.0, 2.0]));
    // Steps of 1.5 s from a stamp with nanoseconds.
    let h = 1.5 / 3600.0;
    let f = field(
        &[
            "2024-03-10T12:00:00.000000001Z",
            "2024-03-10T12:00:01.500000001Z",
            "2024-03-10T12:00:03.000000001Z",
        ],
        vec![0.0, h, 2.0 * h],
    );
    assert_eq!(
        time_of(&f),
        ("milliseconds since 2024-03-10 12:00:00.000000001".into(), vec![0.0, 1500.0, 3000.0])
    );
}

#[test]
fn the_unit_is_the_coarsest_that_keeps_every_offset_whole() {
    // Ten minutes: 1/6 h is no double, 10 min is.
    let m = 10.0 / 60.0;
    let f = field(
        &["2017-09-01T00:00:00Z", "2017-09-01T00:10:00Z", "2017-09-01T00:20:00Z"],
        vec![0.0, m, 2.0 * m],
    );
    assert_eq!(time_of(&f), ("minutes since 2017-09-01 00:00:00".into(), vec![0.0, 10.0, 20.0]));
    // Offsets are taken in UTC: the epoch is the first stamp's instant.
    let f = field(
        &["2017-09-01T02:00:00+02:00", "2017-09-01T01:00:00Z", "2017-09-01T03:00:00+01:00"],
        vec![0.0, 1.0, 2.0],
    );
    assert_eq!(time_of(&f), ("hours since 2017-09-01 00:00:00".into(), vec![0.0, 1.0, 2.0]));
}

#[test]
fn epochs_are_utc_with_their_fraction() {
    assert_eq!(epoch_text(0).unwrap(), "1970-01-01 00:00:00");
    assert_eq!(epoch_text(-500_000_000).unwrap(), "1969-12-31 23:59:59.5");
    assert_eq!(epoch_text(1_504_224_000_123_000_000).unwrap(), "2017-09-01 00:00:00.123");
    // A leap second is the next second's start, as the CSV reader counts it.
    let f = field(
        &["2016-12-31T23:59:60Z", "2017-01-01T00:00:01Z", "2017-01-01T00:00:02Z"],
        vec![0.0, 1.0 / 3600.0, 2.0 / 3600.0],
    );
    assert_eq!(time_of(&f), ("seconds since 2017-01-01 00:00:00".into(), vec![0.0, 1.0, 2.0]));
}

#[test]
fn fields_it_cannot_describe_are_refused_before_a_byte_is_written() {
    let refused = |f: &CurrentField, about: &NetcdfAbout| {
        let mut bytes = Vec::new();
        let e = f.write_netcdf(&mut bytes, about).unwrap_err();
        assert!(bytes.is_empty(), "nothing written");
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{e}");
        let inner = e.get_ref().and_then(|e| e.downcast_ref::<NetcdfError>()).cloned();
        (inner.unwrap(), e.to_string())
    };
    let good = field(&["0", "1", "2"], vec![0.0, 1.0, 2.0]);

    let mut mixed = good.clone();
    mixed.time_labels[2] = "2017-09-01T00:00:00Z".into();
    let (e, text) = refused(&mixed, &NetcdfAbout::default());
    assert!(matches!(e, NetcdfError::TimeLabel { step: 2, .. }), "{e:?}");
    assert!(text.contains("`2017-09-01T00:00:00Z`") && text.contains("hours"), "{text}");
    let mut mixed = field(
        &["2017-09-01T00:00:00Z", "2017-09-01T01:00:00Z", "2017-09-01T02:00:00Z"],
        vec![0.0, 1.0, 2.0],
    );
    mixed.time_labels[1] = "1\u{1b}[31m".into();
    let (e, text) = refused(&mixed, &NetcdfAbout::default());
    assert!(matches!(e, NetcdfError::TimeLabel { step: 1, .. }), "{e:?}");
    assert!(text.contains("1\\u{1b}[31m"), "escaped: {text}");

    let mut lying = good.clone();
    lying.time_labels[2] = "3".into();
    let (e, text) = refused(&lying, &NetcdfAbout::default());
    assert!(matches!(e, NetcdfError::TimeMismatch { step: 2, .. }), "{e:?}");
    assert!(text.contains("3 h") && text.contains("2 h"), "{text}");

    for site in [(91.0, 0.0), (0.0, 361.0), (f64::NAN, 0.0), (0.0, f64::INFINITY)] {
        let about = NetcdfAbout { site: Some(site), ..Default::default() };
        assert!(matches!(refused(&good, &about).0, NetcdfError::Site { .. }));
    }

    let mut broken = good.clone();
    broken.speed_m_s.pop();
    assert!(matches!(refused(&broken, &NetcdfAbout::default()).0, NetcdfError::Field(_)));
}

/// A 2-step, 2-bin, 2 × 3 grid whose speeds count up in millimetres per second.
fn grid() -> PackedSpeedGrid {
    PackedSpeedGrid {
        time_labels: vec!["2017-09-01T00:00:00Z".into(), "2017-09-01T01:00:00Z".into()],
        times_h: vec![0.0, 1.0],
        bin_depths_m: vec![10.0, 15.0],
        lat_deg: vec![26.05, 26.09],
        lon_deg: vec![-79.84, -79.8, -79.76],
        packed_speed: (0..24).map(|i| if i == 5 { SPEED_FILL } else { 1000 + i }).collect(),
    }
}

#[test]
fn a_grid_unpacks_to_its_speeds_and_masks_its_fill() {
    let mut bytes = Vec::new();
    grid().write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap();
    let file = NcFile::from_vec(bytes).unwrap();
    assert_eq!(file.format(), NcFormat::Classic);
    let names: Vec<&str> = file.variables().unwrap().iter().map(|v| v.name()).collect();
    assert_eq!(names, ["time", "depth", "lat", "lon", "speed"]);
    let speeds = file.read_variable_unpacked_masked("speed").unwrap();
    assert_eq!(speeds.shape(), [2, 2, 2, 3]);
    for (i, v) in speeds.iter().enumerate() {
        match i {
            5 => assert!(v.is_nan(), "the fill is masked"),
            _ => assert!((v - (1.0 + 0.001 * i as f64)).abs() < 1e-12, "{i}: {v}"),
        }
    }
    assert_eq!(values(&file, "lon"), [-79.84, -79.8, -79.76]);
}

#[test]
fn grids_it_cannot_describe_are_refused_before_a_byte_is_written() {
    let refused = |g: &PackedSpeedGrid| {
        let mut bytes = Vec::new();
        let e = g.write_netcdf(&mut bytes, &NetcdfAbout::default()).unwrap_err();
        assert!(bytes.is_empty(), "nothing written");
        e.get_ref().and_then(|e| e.downcast_ref::<NetcdfError>()).cloned().unwrap()
    };
    let mut short = grid();
    short.packed_speed.pop();
    let e = refused(&short);
    assert_eq!(e, NetcdfError::GridShape { what: "packed speeds", expected: 24, got: 23 });
    let mut one_step = grid();
    one_step.times_h.pop();
    one_step.time_labels.pop();
    one_step.packed_speed.truncate(12);
    assert!(matches!(refused(&one_step), NetcdfError::GridShape { got: 1, .. }));
    let mut backwards = grid();
    backwards.lon_deg.reverse();
    assert_eq!(refused(&backwards), NetcdfError::GridAxis { what: "longitude" });
    let mut off = grid();
    off.lat_deg[1] = 91.0;
    assert_eq!(refused(&off), NetcdfError::GridAxis { what: "latitude" });
    let mut lying = grid();
    lying.times_h[1] = 2.0;
    assert!(matches!(refused(&lying), NetcdfError::TimeMismatch { step: 1, .. }));
}

#[test]
fn speeds_pack_to_the_millimetre_and_missing_ones_to_the_fill() {
    assert_eq!(PackedSpeedGrid::pack(Some(1.2345)), 1235);
    assert_eq!(PackedSpeedGrid::pack(Some(0.0004)), 0);
    assert_eq!(PackedSpeedGrid::pack(None), SPEED_FILL);
    assert_eq!(PackedSpeedGrid::pack(Some(f64::NAN)), SPEED_FILL);
    assert_eq!(PackedSpeedGrid::pack(Some(1e9)), i16::MAX);
    assert_eq!(PackedSpeedGrid::pack(Some(-1e9)), SPEED_FILL + 1, "never the fill");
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
    let field = field(&["0", "1"], vec![0.0, 1.0]);
    let e = field.write_netcdf(&mut Closed, &NetcdfAbout::default()).unwrap_err();
    assert_eq!(e.kind(), io::ErrorKind::BrokenPipe);
}

#[test]
fn the_format_is_the_smallest_classic_one_that_holds_the_file() {
    let header = HEADER_BYTES_BOUND;
    assert_eq!(column_format(720, 79, header), NcFormat::Classic);
    // The largest field a reader accepts, 10 M cells: 80 MB.
    assert_eq!(column_format(5_000_000, 2, header), NcFormat::Classic);
    // Past 2^31 - 1 bytes: 64-bit offsets.
    let cells_2gib = (1u64 << 31) / 8;
    assert_eq!(column_format((cells_2gib / 100) as usize, 98, header), NcFormat::Classic);
    assert_eq!(column_format((cells_2gib / 100) as usize, 101, header), NcFormat::Offset64);
    // speed is last, so CDF-2 holds it past 4 GiB; a time axis past 4 GiB needs CDF-5.
    assert_eq!(column_format(100_000_000, 79, header), NcFormat::Offset64);
    assert_eq!(column_format(600_000_000, 2, header), NcFormat::Cdf5);
    assert_eq!(column_format(usize::MAX, usize::MAX, u64::MAX), NcFormat::Cdf5);
}
