//! mend-sim: a deterministic kinematic simulator of a workspace and the
//! probabilistic-roadmap motion planner that decides whether a new symbolic
//! skill is physically feasible. Nothing is implemented yet: see the
//! execution-loop issue.
