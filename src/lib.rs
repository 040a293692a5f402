//! # octcd: control co-design of buoyancy-controlled ocean current turbines
//!
//! A tethered ocean current turbine changes depth each step by pumping its buoyancy tanks,
//! chasing the fastest water while paying pumping energy. Its geometry (rotor diameter,
//! generator rating, tank volume) and the path it flies must be chosen together: a nested
//! problem. The model is `shared/MODEL.md` of the project; sections are cited as "MODEL §n".
//!
//! The data flow, one module per stage, dependencies pointing towards the model:
//!
//! 1. [`currents`]: a current field v(z, t) from a long CSV (or the embedded synthetic Florida
//!    Current, made by [`synth`]).
//! 2. [`cells`]: the field on the planning depth grid ([`cells::SpeedGrid`]), then, for one
//!    design, what each depth-time cell generates and whether the turbine can hold it
//!    ([`cells::Cells`]).
//! 3. [`plan`]: the inner loop. Exact planners (full-horizon DP, receding-horizon MPC) choose a
//!    path through the cells; [`plan::evaluate`] gives its exact value P(upsilon).
//! 4. [`model`]: constants, the design vector and the mass model, so P(upsilon)/m_t(upsilon)
//!    is the power-to-weight ratio the outer loop maximizes.
//!
//! ```
//! use octcd::{cells::{Cells, SpeedGrid}, currents::CurrentField, model::Constants, plan};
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
pub mod codesign;
pub mod commands;
pub mod currents;
pub mod error;
pub mod figures;
pub mod input;
pub mod limits;
pub mod model;
pub mod output;
pub mod plan;
pub mod relax;
pub mod report;
pub mod scenario;
pub mod smoothing;
pub mod soft;
pub mod study;
pub mod synth;
