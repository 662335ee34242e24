//! mend-run: the execution loop (Algorithm 1) against a `Robot` trait, the
//! JSON-lines event log and the HTML report. Nothing is implemented yet: see
//! the execution-loop issue.
