//! A record of current profiles held in memory (`octcd.CurrentField`): read from a file, from
//! NetCDF bytes or from numpy arrays by the readers of the command line, with the reading
//! parameters of [`CurrentsRequest`] checked when it is made. Each session resamples it with
//! its scenario's band, as the command line reads a file, and the last resampling is kept.

use std::path::PathBuf;
use std::sync::Mutex;

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use octcd::currents::{CurrentsError, Loaded, Provenance, RawRecord};
use octcd::error::Error;
use octcd::field::{Band, Clock, Profiles, Resample};
use octcd::param::Param;
use octcd::request::CurrentsRequest;
use octcd::session::Session;

use crate::errors::{internal, py_err, readable};
use crate::request::{request, scenario_readable};
use crate::work::quick;

/// A record of current profiles, as read, and the planning step to put it on.
#[pyclass(frozen, module = "octcd._octcd")]
pub struct Field {
    /// The profiles as read.
    pub raw: RawRecord,
    /// `step_minutes` and `max_gap` (the band is each session's).
    pub resample: Resample,
    /// The last resampling and what it asked for.
    last: Mutex<Option<(Resample, Loaded)>>,
}

impl Field {
    pub(crate) fn new(raw: RawRecord, resample: Resample) -> Field {
        Field { raw, resample: Resample { band: None, ..resample }, last: Mutex::new(None) }
    }

    /// The record on the planning step with `band` required.
    pub fn loaded(&self, band: Option<Band>) -> Result<Loaded, CurrentsError> {
        let how = Resample { band, ..self.resample };
        let mut last = self.last.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((asked, loaded)) = last.as_ref()
            && *asked == how
        {
            return Ok(loaded.clone());
        }
        let loaded = self.raw.regularize(&how)?;
        *last = Some((how, loaded.clone()));
        Ok(loaded)
    }

    /// What [`Session::open_with`] reads the data with: this record with the session's band.
    pub fn loader(&self) -> impl FnOnce(Option<Band>) -> Result<(Loaded, String), Error> + '_ {
        move |band| Ok((self.loaded(band)?, self.raw.name.clone()))
    }

    /// The reading parameters `read` gives, checked.
    pub(crate) fn reading(read: Option<&Bound<'_, PyDict>>) -> PyResult<CurrentsRequest> {
        let request: CurrentsRequest = request(read)?;
        request.validate().map_err(py_err)?;
        Ok(request)
    }
}

#[pymethods]
impl Field {
    /// A record from arrays: hours (since 1970 when `utc`), depths in m positive down, and
    /// speeds in m/s of shape (times, depths), NaN where missing; `read` holds `step_minutes`
    /// and `max_gap`.
    #[staticmethod]
    #[pyo3(signature = (name, times_h, utc, depths_m, speed_m_s, read=None))]
    fn from_arrays(
        py: Python<'_>,
        name: String,
        times_h: PyReadonlyArray1<'_, f64>,
        utc: bool,
        depths_m: PyReadonlyArray1<'_, f64>,
        speed_m_s: PyReadonlyArray2<'_, f64>,
        read: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Field> {
        let request = Field::reading(read)?;
        let r = &request.read;
        for (given, param) in [
            (r.currents.is_some(), Param::Currents),
            (r.site.is_some(), Param::Site),
            (r.qc.is_some(), Param::Qc),
            (r.columns.is_some(), Param::Columns),
        ] {
            if given {
                return Err(py_err(Error::input(param, "applies to files only, not to arrays")));
            }
        }
        let (steps, bins) = (times_h.len(), depths_m.len());
        let shape = speed_m_s.shape();
        if shape != [steps, bins] {
            return Err(py_err(Error::usage(format_args!(
                "{name}: speeds of shape ({}, {}) for {steps} times and {bins} depths: they \
                 must be (times, depths)",
                shape[0], shape[1]
            ))));
        }
        // Row-major arrays are read in place; others (Fortran order, strided views) element by
        // element, in their logical order.
        let vector = |a: &PyReadonlyArray1<'_, f64>| match a.as_slice() {
            Ok(s) => s.to_vec(),
            Err(_) => a.as_array().iter().copied().collect(),
        };
        let speeds = match (speed_m_s.is_c_contiguous(), speed_m_s.as_slice()) {
            (true, Ok(s)) => s.to_vec(),
            _ => speed_m_s.as_array().iter().copied().collect(),
        };
        let (times, depths) = (vector(&times_h), vector(&depths_m));
        let clock = if utc { Clock::Utc } else { Clock::Hours };
        let profiles = py
            .detach(|| Profiles::new(clock, times, depths, speeds))
            .map_err(|e| py_err(Error::Data(format!("{name}: {e}"))))?;
        let provenance = Provenance { format: "numpy arrays".into(), ..Provenance::default() };
        let name = octcd::input::escape(&name);
        Ok(Field::new(RawRecord { name, profiles, provenance }, request.read.resample()))
    }

    /// Reads the file `read["currents"]` as `octcd currents` does, with the reading parameters
    /// of `read`.
    #[staticmethod]
    fn read(py: Python<'_>, read: &Bound<'_, PyDict>) -> PyResult<Field> {
        let request = Field::reading(Some(read))?;
        let path: PathBuf = request.read.currents.clone().unwrap_or_default();
        readable(&path)?;
        let raw = quick(py, || octcd::session::read_raw(&request.read))?;
        Ok(Field::new(raw, request.read.resample()))
    }

    /// The embedded 30 days of synthetic Florida Current, as the command line reads it without
    /// `--currents`.
    #[staticmethod]
    fn default(py: Python<'_>) -> PyResult<Field> {
        let request = CurrentsRequest::default();
        let raw = quick(py, || octcd::session::read_raw(&request.read))?;
        Ok(Field::new(raw, request.read.resample()))
    }

    /// The record's name, as reports and messages give it.
    #[getter]
    fn name(&self) -> String {
        self.raw.name.clone()
    }

    /// The profiles as read: (hours, whether they count from 1970 UTC, depths in m, speeds in
    /// m/s of shape (times, depths) with NaN where missing).
    #[allow(clippy::type_complexity)]
    fn profiles<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        bool,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
    )> {
        let p = &self.raw.profiles;
        let speeds = PyArray1::from_slice(py, &p.speed_m_s)
            .reshape([p.times_h.len(), p.bin_depths_m.len()])?;
        Ok((
            PyArray1::from_slice(py, &p.times_h),
            p.clock == Clock::Utc,
            PyArray1::from_slice(py, &p.bin_depths_m),
            speeds,
        ))
    }

    /// What the reader found (format, variables, conventions, site), as a dict.
    fn provenance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.raw.provenance).map_err(internal)
    }

    /// The field as the planners see it, with the band of the scenario `scenario` (default
    /// the paper's): (hours from the start, the start in hours on the record's clock, depths
    /// in m, speeds of shape (steps, depths), what the resampling did).
    #[allow(clippy::type_complexity)]
    #[pyo3(signature = (scenario=None))]
    fn planning<'py>(
        &self,
        py: Python<'py>,
        scenario: Option<PathBuf>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        f64,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyAny>,
    )> {
        let model = octcd::request::ModelRequest { scenario, ..Default::default() };
        scenario_readable(&model.scenario)?;
        let loaded = quick(py, || {
            let c = Session::prepare(&model)?.scenario.constants;
            let band = Band { min_depth_m: c.min_depth_m, max_depth_m: c.max_depth_m };
            Ok(self.loaded(Some(band))?)
        })?;
        let f = &loaded.field;
        let speeds =
            PyArray1::from_slice(py, &f.speed_m_s).reshape([f.steps(), f.bin_depths_m.len()])?;
        Ok((
            PyArray1::from_slice(py, &f.times_h),
            loaded.resampling.start_h,
            PyArray1::from_slice(py, &f.bin_depths_m),
            speeds,
            pythonize::pythonize(py, &loaded.resampling).map_err(internal)?,
        ))
    }
}
