//! The monitor of environment safety assumptions (Formula 1 of the paper).
