//! The outer loop (docs/model.md §8): maximize P(upsilon) / m_t(upsilon) over the design box, for any
//! subset of (d, Pg, nu), with argmin's executor driving every optimizer.
//!
//! Optimizers work in *normalized coordinates*: each free variable x in [lo, hi] (0.1–1.1 x base,
//! docs/model.md §2) is u = (x - lo) / (hi - lo) in [0, 1]. How each method keeps to the box:
//! - the GA and PSO draw and clamp their populations in [0, 1];
//! - Nelder-Mead evaluates the objective at the projection clamp(u, 0, 1), so a simplex that
//!   leaves the box sees the value on its face and an optimum can sit exactly on a bound; the
//!   reported design is the projected point;
//! - L-BFGS and BFGS (unconstrained) work in y with u = (1 + sin y) / 2, so every y is inside
//!   the box and u = 1 (or 0) is a regular stationary point of the transformed problem.
//!
//! Costs are minimized, so every objective returns -P/m_t in W/kg (kW/kg x 1000, which keeps
//! argmin's absolute tolerances meaningful).

pub mod certify;
mod exact;
pub mod ga;
pub mod methods;
mod record;
mod sensitivity;
pub mod smoothed;
mod space;

pub use crate::model::DesignVar;
pub use exact::{Counter, ExactObjective, ExactPoint, cost_of, power_to_weight_of};
pub use record::{HistoryPoint, Recorder, Snapshot};
pub use sensitivity::{SensitivityPoint, sensitivity, sensitivity_designs};
pub use space::{DesignSpace, VarSet};
