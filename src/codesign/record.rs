//! What a run of an optimizer leaves behind: the snapshots an argmin observer takes after each
//! iteration ([`Recorder`]) and the convergence history made of them ([`HistoryPoint`]).

use std::sync::{Arc, Mutex};
use std::time::Instant;

use argmin::core::observers::Observe;
use argmin::core::{Error, State};
use nalgebra::DVector;
use serde::Serialize;

use super::Counter;

/// What an optimizer had reached after some iteration.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// Inner solves spent so far.
    pub evaluations: usize,
    /// Wall-clock time since the run started, s.
    pub wall_s: f64,
    /// Best cost so far (exact or smoothed, as the method's objective).
    pub best_cost: f64,
    /// Normalized coordinates of the best point so far.
    pub best_coords: DVector<f64>,
}

/// An argmin observer that records a [`Snapshot`] after initialization and every iteration:
/// the history behind the convergence figure.
pub struct Recorder<I> {
    counter: Counter,
    started: Instant,
    snapshots: Arc<Mutex<Vec<Snapshot>>>,
    coords_of: fn(&I) -> Option<DVector<f64>>,
}

impl<I> Recorder<I> {
    /// Records against `counter` and the clock of a run `started` then, reading the best point
    /// of a state with `coords_of`; the snapshots land in the returned shared vector.
    pub fn new(
        counter: Counter,
        started: Instant,
        coords_of: fn(&I) -> Option<DVector<f64>>,
    ) -> (Self, Arc<Mutex<Vec<Snapshot>>>) {
        let snapshots = Arc::new(Mutex::new(Vec::new()));
        (Recorder { counter, started, snapshots: snapshots.clone(), coords_of }, snapshots)
    }

    fn record(&self, state: &I)
    where
        I: State<Float = f64>,
    {
        let Some(best_coords) = (self.coords_of)(state) else { return };
        let snapshot = Snapshot {
            evaluations: self.counter.get(),
            wall_s: self.started.elapsed().as_secs_f64(),
            best_cost: state.get_best_cost(),
            best_coords,
        };
        if let Ok(mut s) = self.snapshots.lock() {
            s.push(snapshot);
        }
    }
}

impl<I: State<Float = f64>> Observe<I> for Recorder<I> {
    fn observe_init(
        &mut self,
        _name: &str,
        state: &I,
        _kv: &argmin::core::KV,
    ) -> Result<(), Error> {
        self.record(state);
        Ok(())
    }

    fn observe_iter(&mut self, state: &I, _kv: &argmin::core::KV) -> Result<(), Error> {
        self.record(state);
        Ok(())
    }
}

/// One point of a convergence history (docs/cli.md `history`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistoryPoint {
    /// Inner solves spent.
    pub evaluations: usize,
    /// Wall-clock time since the run started, s.
    pub wall_s: f64,
    /// Best exact P/m_t found with that many, kW/kg.
    pub best_power_to_weight_kw_per_kg: f64,
}
