//! Relaxation of violated assumptions (Formulas 2-4 of the paper).
