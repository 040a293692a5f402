//! # octcd: control co-design of buoyancy-controlled ocean current turbines
//!
//! A tethered ocean current turbine changes depth each step by pumping its buoyancy tanks,
//! chasing the fastest water while paying pumping energy. Its geometry (rotor diameter,
//! generator rating, tank volume) and the path it flies must be chosen together: a nested
//! problem. The model as implemented is the repository's `docs/model.md` (cited by section,
//! "docs/model.md §n"); the command line, its JSON fields, exit statuses, limits and validation
//! rules are in `docs/cli.md`.
//!
//! The data flow, one module per stage, dependencies pointing towards the model:
//!
//! 1. [`field`]: the validated current field v(z, t) ([`field::CurrentField`], one constructor
//!    that checks it whatever its source) and the profiles every reader hands over, resampled
//!    onto the planning step ([`field::regularize`]). [`currents`] is the I/O layer above it:
//!    the readers of a NetCDF file (CF conventions, one water column, also from the arrays a
//!    host hands over) or a long CSV (or the embedded synthetic Florida Current, made by
//!    [`synth`]) and the writers of fields and grids; [`input`] bounds the reads and the echoes
//!    of input in errors.
//! 2. [`cells`]: the field on the planning depth grid ([`cells::SpeedGrid`]), then, for one
//!    design, what each depth-time cell generates and whether the turbine can hold it
//!    ([`cells::Cells`]).
//! 3. The inner loop, every planner behind [`plan::Planner`]: the exact ones
//!    ([`plan::DpPlanner`], full-horizon DP; [`plan::MpcPlanner`], receding-horizon MPC;
//!    [`plan::evaluate`] gives a path's exact value P(upsilon)), the convex relaxation in
//!    [`relax`] (Clarabel: an LP bound and a smoothed QP with its design gradient) and the soft
//!    DP in [`soft`] (a log-sum-exp over paths with its gradient at the cost of a few DPs),
//!    smoothed by the kernels of [`smoothing`]. The exact planners (module `dp`) and the
//!    [`plan::Deadline`] that stops any planner (module `deadline`) sit below the relaxation
//!    and the soft DP, which use them; [`plan`] sits above all of them and names them.
//! 4. The outer loop in [`codesign`]: P(upsilon)/m_t(upsilon) as an argmin problem over the
//!    design box, the GA, PSO, Nelder-Mead, L-BFGS and BFGS on exact or smoothed objectives, and
//!    the branch-and-bound certificate ([`codesign::certify`]).
//! 5. [`study`] runs the paper's study, [`sweep`] the co-design of every water column of a
//!    region (one site at a time, in parallel, resumable and in shards); [`figures`] draws
//!    figures from plain data, [`plots`] the single commands' ([`output`] writes each `--out`
//!    and `--figures` as one whole set, checked before any work). [`sizing`] sizes the turbine
//!    and the scenario to the water a field describes (`octcd site`, docs/model.md §12).
//! 6. The surfaces' one core: every surface (the binary's flags in [`cli`], the Python
//!    package's keywords) builds the same typed request ([`request`], validated once, each
//!    parameter a [`param::Param`]), opens a [`session`] (the scenario with the request's
//!    overrides, the data on the planning grid, the threads and memory it may use) and runs one
//!    of the [`commands`], which returns a typed [`report`]. [`error`] keeps the causes to the
//!    top and decides the exit status; [`scenario`] reads the TOML file; [`progress`] and
//!    [`diag`](mod@diag) write to stderr without a failed write deciding the outcome.
//!
//! [`model`] (constants, the design vector and the mass model), [`limits`] (what a request may
//! ask), [`names`] (the words of every choice) and [`input`] are used by all of them.
//!
//! ```
//! use octcd::{cells::{Cells, SpeedGrid}, field::CurrentField, model::Constants, plan};
//!
//! let constants = Constants::default();
//! let field = CurrentField::embedded_default();
//! let grid = SpeedGrid::new(&field, &constants, 17).unwrap();
//! let design = constants.base_design();
//! let cells = Cells::new(&grid, &constants, &design);
//! let path = plan::PlannerKind::Mpc { horizon_steps: 2 }.planner().plan(&cells).unwrap();
//! let summary = plan::evaluate(&cells, &path);
//! let power_to_weight = summary.mean_net_power_kw / constants.mass(&design).total_kg;
//! assert!(power_to_weight > 0.0);
//! ```
#![warn(missing_docs)]

pub mod cells;
pub mod cli;
pub mod codesign;
pub mod commands;
pub mod currents;
mod deadline;
pub mod diag;
mod dp;
pub mod error;
pub mod field;
pub mod figures;
pub mod input;
pub mod limits;
pub mod model;
pub mod names;
pub mod output;
pub mod param;
pub mod plan;
pub mod plots;
pub mod progress;
pub mod relax;
pub mod report;
pub mod request;
pub mod scenario;
pub mod session;
pub mod sizing;
pub mod smoothing;
pub mod soft;
pub mod study;
pub mod sweep;
pub mod synth;
