//! mend-recover: the recovery stages of the paper's Algorithm 1: the monitor
//! of environment safety assumptions (Formula 1), the relaxation of violated
//! assumptions (Formulas 2-4, liveness reordering), and skill repair
//! (Modify-Preconditions / Modify-Postconditions, minimisation, repair
//! constraints).

pub mod monitor;
pub mod relax;
pub mod repair;
