//! Shared by the paper-case tests: the scenarios, their controllable
//! inputs, and a feasibility hook that stands in for the motion planner.

#![allow(dead_code)]

use mend_logic::Spec;
use mend_recover::repair::{Feasibility, NewSkill, Step};
use mend_recover::{Controllable, Triplet};
use mend_test_support::{data, example};
use mend_world::Scenario;

/// A structuredslugsplus spec under `tests/data/`.
pub fn load(rel: &str) -> Spec {
    let text = std::fs::read_to_string(data(rel)).expect("test data");
    mend_logic::parse_str(rel, &text, mend_logic::Format::StructuredSlugsPlus).expect("parses")
}

pub const FIXTURE: &str = "fixtures/env_repair/three_violations/spec.structuredslugsplus";
pub const EXAMPLE1: &str = "recover/example1.structuredslugsplus";

pub struct World {
    pub scenario: Scenario,
    pub spec: Spec,
}

pub fn world(name: &str) -> World {
    let scenario = mend_world::load_scenario(&example(format!("{name}.toml"))).expect("scenario loads");
    let spec = mend_world::compile(&scenario).expect("scenario compiles").spec;
    World { scenario, spec }
}

pub fn controllable(w: &World, spec: &Spec) -> Controllable {
    let names: Vec<String> = w.scenario.propositions().into_iter().filter(|p| p.controllable).map(|p| p.name).collect();
    Controllable::from_names(&spec.vars, &names).expect("scenario names are spec inputs")
}

pub fn triplet(spec: &Spec, file: &str) -> Triplet {
    let text = std::fs::read_to_string(data(format!("recover/{file}"))).expect("test data");
    Triplet::from_json(&spec.vars, &text).expect("triplet")
}

/// What a motion planner would answer, from the scenario's geometry: the
/// base moves between touching floor regions; the arm moves an object
/// between the end effector and a table reachable from where the base
/// stands (never table to table, never through the base moving).
pub struct Reach<'a>(pub &'a Scenario);

/// The workspace's own rule (`Scenario::step_possible`, as mend-run uses it).
impl Feasibility for Reach<'_> {
    fn feasible(&mut self, _: &NewSkill, step: &Step) -> bool {
        self.0.step_possible(&step.pre.0, &step.post.0)
    }
}
