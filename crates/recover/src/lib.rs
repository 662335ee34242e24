//! mend-recover: the recovery stages of the paper's Algorithm 1.
//!
//! Will own the monitor of environment safety assumptions (Formula 1), the
//! relaxation of violated assumptions (Formulas 2-4, liveness reordering),
//! skill repair (Modify-Preconditions / Modify-Postconditions, minimisation,
//! repair constraints) and `Recovery`, which chains relax -> repair -> resynthesis.
//! Nothing is implemented yet: see the monitor/relaxation and repair issues.
