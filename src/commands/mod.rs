//! One file per command of the `octcd` binary (docs/cli.md), each a `run` that takes the
//! command's validated request ([`crate::request`]) and, for the commands that plan, the
//! session made from it ([`crate::session::Session`]), and returns the command's report
//! ([`crate::report`]). The binary and the Python package only build requests, call these and
//! show the reports.
//!
//! ```no_run
//! use octcd::request::PlanRequest;
//! use octcd::session::Session;
//! let request = PlanRequest::default();
//! request.validate().unwrap();
//! let session = Session::open(&request.read, &request.model).unwrap();
//! println!("{}", octcd::commands::plan::run(&session, &request).unwrap().human());
//! ```

pub mod certify;
pub mod currents;
pub mod mass;
pub mod optimize;
pub mod plan;
pub mod reproduce;
pub mod sensitivity;
pub mod site;
pub mod sweep;
pub mod synth;
