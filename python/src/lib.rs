//! `octcd._octcd`, the Python package's extension module (docs/python.md).
//!
//! Every function takes its keyword arguments as a dict, turned into the library's typed
//! request ([`octcd::request`], [`request`]) and validated by it, and runs the same
//! `octcd::commands::*::run` as the binary on a session opened on a current field held in
//! memory ([`field::Field`]): the defaults, the rules and the messages are the library's, each
//! parameter named by its keyword. No command-line flag is built or parsed. Reports come back
//! as typed objects ([`result::PlanResult`]) or as Python objects made by serde
//! ([`pythonize`]), never as JSON text; errors as the exceptions of `octcd.errors`
//! ([`errors`]). Long calls release the GIL and stop on Ctrl-C ([`work`]).

mod errors;
mod field;
mod planner;
mod request;
mod result;
mod search;
mod sweep;
mod work;
mod xarray;

use clap::CommandFactory;
use pyo3::prelude::*;

use octcd::model::DesignVar;

/// One row of the design table as Python takes it: (name, field, unit in ASCII, symbol,
/// label, part of the mass model, base value of the default scenario, whether a design may
/// leave it out: the variables after the paper's).
type VarRow =
    (&'static str, &'static str, &'static str, &'static str, &'static str, &'static str, f64, bool);

/// The design variables, in the order of every design vector ([`VarRow`]).
#[pyfunction]
fn design_vars() -> Vec<VarRow> {
    let constants = octcd::model::Constants::default();
    DesignVar::ALL
        .iter()
        .map(|v| {
            let base = v.base(&constants);
            (
                v.name(),
                v.field(),
                v.unit_ascii(),
                v.symbol(),
                v.label(),
                v.part(),
                base,
                v.optional(),
            )
        })
        .collect()
}

/// The long flags of every subcommand of the `octcd` binary (`sweep merge` as its own),
/// without `--help` and `--version`: the test that every flag has a Python keyword walks
/// these (docs/python.md, "Tests"). Nothing is parsed.
#[pyfunction]
fn cli_options() -> Vec<(String, Vec<String>)> {
    fn walk(prefix: &str, command: &clap::Command, out: &mut Vec<(String, Vec<String>)>) {
        for sub in command.get_subcommands() {
            let name = match prefix {
                "" => sub.get_name().to_string(),
                _ => format!("{prefix} {}", sub.get_name()),
            };
            let flags = sub
                .get_arguments()
                .filter_map(|a| a.get_long())
                .filter(|l| !matches!(*l, "help" | "version"))
                .map(|l| format!("--{l}"))
                .collect();
            out.push((name.clone(), flags));
            walk(&name, sub, out);
        }
    }
    let mut out = Vec::new();
    walk("", &octcd::cli::Cli::command(), &mut out);
    out
}

/// The extension module.
#[pymodule]
fn _octcd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<field::Field>()?;
    m.add_class::<planner::Planner>()?;
    m.add_class::<result::PlanResult>()?;
    m.add_function(wrap_pyfunction!(search::optimize, m)?)?;
    m.add_function(wrap_pyfunction!(search::certify, m)?)?;
    m.add_function(wrap_pyfunction!(search::sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(search::polish, m)?)?;
    m.add_function(wrap_pyfunction!(search::mass, m)?)?;
    m.add_function(wrap_pyfunction!(search::request_keys, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_site, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::quantities, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::statuses, m)?)?;
    m.add_function(wrap_pyfunction!(xarray::field_from_xarray, m)?)?;
    m.add_function(wrap_pyfunction!(design_vars, m)?)?;
    m.add_function(wrap_pyfunction!(cli_options, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
