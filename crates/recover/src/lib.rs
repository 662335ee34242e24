//! mend-recover: the recovery stages of the paper's Algorithm 1: the monitor
//! of environment safety assumptions (Formula 1), the relaxation of violated
//! assumptions (Formulas 2-4, liveness reordering), and skill repair
//! (Modify-Preconditions / Modify-Postconditions, minimisation, repair
//! constraints).

#![warn(missing_docs)]

pub mod monitor;
mod program;
pub mod relax;
pub mod repair;
pub mod sample;
pub mod track;
pub mod triplet;

pub use monitor::{Assumption, AssumptionId, Kind, Monitor, MonitorError, Observation, Scope};
pub use relax::{relax, RelaxError, RelaxOptions, Relaxation};
pub use track::{Columns, StrategyTracker, TrackError};
pub use triplet::{Controllable, ControllableSource, Triplet, TripletError};
pub mod recovery;
pub use recovery::{Recovered, Recovery, RecoveryConfig, RecoveryError, RecoveryOutcome, RecoveryTimings};
