//! The integration tests, in one binary: one build and one link for them all rather than one
//! per file, which made most of the time of `cargo test` on 2 cores. Each module is one area;
//! `cargo test --test suite NAME` runs the tests whose path contains NAME (e.g. `sweep::`).
//! The fuzz tests, with their counting allocator, are the binary `fuzzing`.

mod common;

mod certify;
mod cli;
mod codesign;
mod conventions;
mod csv_input;
mod default_data;
mod design_vars;
mod figures;
mod figures_map;
mod figures_readable;
mod grid_out;
mod hostile_inputs;
mod limits;
mod messages;
mod netcdf;
mod output_sets;
mod planners;
mod relax;
mod reliability;
mod reported;
mod site;
mod soft;
mod study;
mod sweep;
mod synth_region;
mod synth_stats;
