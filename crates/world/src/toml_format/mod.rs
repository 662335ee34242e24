//! The scenario format (`*.toml`). `examples/factory.toml` and
//! `examples/example1.toml` show it in use; every table is optional except
//! the regions and objects a task needs. Errors name the file, the line and
//! the entry.
//!
//! ```toml
//! [scenario]                 # name (default: the file name), description
//! [regions]                  # in proposition order
//! x0 = { type = "floor", box = [[0.6, 1.6], [-0.3, 0.7]] }            # 1-3 dimensions
//! t4 = { type = "table", box = [[1.6, 2.0], [-0.8, 0.7], [0.7, 0.9]], reach = ["x0"] }
//! # `ee` (type = "end_effector", no box) is added when an object can be held.
//! [objects]                  # at = "region" and/or pose = [...] (grounded; must agree)
//! base = { category = "controllable", type = "mobile", at = "x0" }
//! cup = { category = "controllable", type = "manipulation", pose = [1.8, 0.0, 0.8] }   # grasp = true by default
//! [inputs]                   # user inputs: initial value
//! empty = true               # or { initial = true, description = "..." }
//! [skills]
//! move1 = "x0 -> x2 -> x4"   # the robot base (the controllable mobile object), adjacent floor regions
//! pick1 = "pick cup from t2" # from every region in t2's `reach`
//! place2 = "place cup on t4"
//! carry = { path = "x0 -> x2", with = ["cup in ee"] }                  # facts that hold throughout
//! hop = { primitive = "move_base", steps = ["base in x0 -> base in x1 | base in x2", "base in x1 -> base in x2"] }
//! #   explicit states: facts `object in location` or propositions `p_x` / `!p_x`, comma-separated;
//! #   a step moves the base between adjacent regions, a table object into or out of `ee`;
//! #   `initial` / `final` default to the preconditions no step reaches / the postconditions no step leaves
//! [task]                     # formulas in structuredslugs syntax over the spec's propositions
//! goals = ["empty -> p_cup_t2"]                                        # [SYS_LIVENESS]
//! env_goals = []                                                       # [ENV_LIVENESS]
//! constraints = [{ name = "Constraint 2", formula = "..." }]           # [SYS_TRANS_HARD], or plain strings
//! assumptions = ["empty & !empty' -> p_cup_t2"]                        # [ENV_TRANS_HARD], one line each
//! static = ["stone"]         # p_stone_r -> p_stone_r' for every location r
//! one_object_per_region = true
//! [repair]                   # mobile_repair, switch_repair, not_allowed = [...], not_allowed_frame, seed, ...
//! [grounding]                # ee_epsilon
//! [simulator]                # dt, base_speed, arm_duration, max_time, seed, ee_offset
//! [[disturbances]]           # when: skill, at = "start" | "during", robot_in, condition, occurrence, delay
//! when = { skill = "pick3", at = "start" }
//! move = { stone = "t3" }    # or a pose; `set = { empty = true }`; repeat = true to fire every time
//! ```

mod script;
mod skills;

use crate::error::{line_of, names_list, ErrorKind, SourceRef, WorldError};
use crate::geometry::Aabb;
use crate::grounding::locate_object;
use crate::model::{
    Category, GroundingSettings, Object, Placement, Region, RegionType, RepairSettings, Scenario, Shape, Task,
    UserFormula, UserInput,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

/// Reads a scenario file.
pub fn load_scenario(path: &Path) -> Result<Scenario, WorldError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| WorldError::new(ErrorKind::Io, format!("cannot read {file}: {e}")))?;
    parse_scenario(&file, &text)
}

type Entries<T> = BTreeMap<Spanned<String>, Spanned<T>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    #[serde(default)]
    scenario: RawMeta,
    #[serde(default)]
    regions: Entries<RawRegion>,
    #[serde(default)]
    objects: Entries<RawObject>,
    #[serde(default)]
    inputs: Entries<toml::Value>,
    #[serde(default)]
    skills: Entries<toml::Value>,
    #[serde(default)]
    task: RawTask,
    #[serde(default)]
    repair: RawRepair,
    #[serde(default)]
    grounding: RawGrounding,
    #[serde(default)]
    simulator: script::RawSim,
    #[serde(default)]
    disturbances: Vec<Spanned<script::RawDisturbance>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawMeta {
    name: Option<String>,
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRegion {
    #[serde(rename = "type")]
    kind: String,
    #[serde(rename = "box")]
    bounds: Option<Vec<(f64, f64)>>,
    #[serde(default)]
    reach: Vec<String>,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    category: String,
    #[serde(rename = "type")]
    kind: String,
    at: Option<String>,
    pose: Option<Vec<f64>>,
    /// Whether the robot can hold it (default: controllable manipulation objects).
    grasp: Option<bool>,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInput {
    #[serde(default)]
    initial: bool,
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawFormula {
    Text(String),
    Named { name: String, formula: String },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTask {
    #[serde(default)]
    goals: Vec<Spanned<RawFormula>>,
    #[serde(default)]
    env_goals: Vec<Spanned<RawFormula>>,
    #[serde(default)]
    constraints: Vec<Spanned<RawFormula>>,
    #[serde(default)]
    assumptions: Vec<Spanned<RawFormula>>,
    /// Uncontrollable objects assumed not to move: `p_o_r -> p_o_r'` per location.
    #[serde(default, rename = "static")]
    static_objects: Vec<Spanned<String>>,
    #[serde(default = "yes")]
    one_object_per_region: bool,
}

impl Default for RawTask {
    fn default() -> Self {
        RawTask {
            goals: Vec::new(),
            env_goals: Vec::new(),
            constraints: Vec::new(),
            assumptions: Vec::new(),
            static_objects: Vec::new(),
            one_object_per_region: true,
        }
    }
}

fn yes() -> bool {
    true
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawRepair {
    mobile_repair: Option<bool>,
    switch_repair: Option<bool>,
    #[serde(default)]
    not_allowed: Vec<Spanned<RawFormula>>,
    not_allowed_frame: Option<bool>,
    enforce_reactive_variables: Option<bool>,
    post_first: Option<bool>,
    seed: Option<u64>,
    max_repair_cnt: Option<u32>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawGrounding {
    ee_epsilon: Option<f64>,
}

/// Source positions of one file.
pub(crate) struct Ctx<'a> {
    pub file: &'a str,
    pub text: &'a str,
}

impl Ctx<'_> {
    pub fn at(&self, span: std::ops::Range<usize>, entry: impl Into<String>) -> SourceRef {
        SourceRef::new(self.file, line_of(self.text, span.start), entry)
    }
}

/// Entries in file order (maps sort by name).
fn in_order<T>(m: Entries<T>) -> Vec<(Spanned<String>, Spanned<T>)> {
    let mut v: Vec<_> = m.into_iter().collect();
    v.sort_by_key(|(k, _)| k.span().start);
    v
}

fn toml_error(file: &str, text: &str, e: &toml::de::Error) -> WorldError {
    let mut msg = e.message().trim().to_string();
    if msg.contains("untagged enum RawFormula") {
        msg = "expected a formula string or a table `{ name = \"...\", formula = \"...\" }`".into();
    } else if msg.contains("untagged enum RawTarget") {
        msg = "expected a region name or a pose (an array of numbers)".into();
    }
    let err = WorldError::new(ErrorKind::Syntax, msg).in_file(file);
    match e.span() {
        Some(s) => err.with_line(line_of(text, s.start)),
        None => err,
    }
}

/// Parses a scenario from text; `file` names it in errors.
pub fn parse_scenario(file: &str, text: &str) -> Result<Scenario, WorldError> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| toml_error(file, text, &e))?;
    let cx = Ctx { file, text };
    let name =
        raw.scenario.name.clone().unwrap_or_else(|| {
            Path::new(file).file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned())
        });
    let mut scen = Scenario::new(name);
    scen.description = raw.scenario.description;
    scen.file = Some(file.to_string());
    regions(&cx, raw.regions, &mut scen)?;
    objects(&cx, raw.objects, &mut scen)?;
    inputs(&cx, raw.inputs, &mut scen)?;
    scen.check_names()?;
    scen.task = task(&cx, raw.task, &scen)?;
    scen.repair = repair(&cx, raw.repair);
    if let Some(eps) = raw.grounding.ee_epsilon {
        if !(eps.is_finite() && eps > 0.0) {
            return Err(WorldError::new(ErrorKind::Invalid, "grounding.ee_epsilon must be a positive number")
                .in_file(file)
                .with_entry("grounding.ee_epsilon"));
        }
        scen.grounding = GroundingSettings { ee_epsilon: eps };
    }
    for (k, v) in in_order(raw.skills) {
        let skill = skills::skill(&cx, &scen, k, v)?;
        scen.skills.push(skill);
    }
    scen.simulator = script::sim(&cx, raw.simulator)?;
    for d in raw.disturbances {
        let d = script::disturbance(&cx, &scen, d)?;
        scen.disturbances.push(d);
    }
    scen.validate()?;
    // The user's formulas are checked where they land in the spec (syntax,
    // variables, primes per section); errors point back at their entries.
    crate::spec_gen::compile_at(&scen, &crate::model::InputState::new())?;
    Ok(scen)
}

fn regions(cx: &Ctx, raw: Entries<RawRegion>, scen: &mut Scenario) -> Result<(), WorldError> {
    for (k, v) in in_order(raw) {
        let entry = format!("regions.{}", k.get_ref());
        let src = cx.at(k.span(), &entry);
        let r = v.into_inner();
        let (kind, is_ee) = match r.kind.as_str() {
            "floor" | "mobile" => (RegionType::Mobile, false),
            "table" | "manipulation" => (RegionType::Manipulation, false),
            "end_effector" => (RegionType::Manipulation, true),
            t => {
                return Err(WorldError::at(
                    ErrorKind::Syntax,
                    &src,
                    format!("type `{t}`: expected `floor`, `table` or `end_effector`"),
                ))
            }
        };
        let shape = match (is_ee, r.bounds) {
            (true, None) => Shape::EndEffector,
            (true, Some(_)) => {
                return Err(WorldError::at(ErrorKind::Invalid, &src, "an end-effector location has no `box`"))
            }
            (false, None) => return Err(WorldError::at(ErrorKind::Syntax, &src, "missing `box = [[lo, hi], ...]`")),
            (false, Some(b)) => Shape::Box(Aabb::new(b).map_err(|m| WorldError::at(ErrorKind::Invalid, &src, m))?),
        };
        if !r.reach.is_empty() && kind != RegionType::Manipulation {
            return Err(WorldError::at(ErrorKind::Invalid, &src, "only tables have `reach`"));
        }
        scen.regions.push(Region { name: k.into_inner(), kind, shape, reach: r.reach, source: Some(src) });
    }
    Ok(())
}

fn objects(cx: &Ctx, raw: Entries<RawObject>, scen: &mut Scenario) -> Result<(), WorldError> {
    let mut needs_ee = false;
    let mut list = Vec::new();
    for (k, v) in in_order(raw) {
        let entry = format!("objects.{}", k.get_ref());
        let src = cx.at(k.span(), &entry);
        let o = v.into_inner();
        let category = Category::parse(&o.category, &src)?;
        let kind = RegionType::parse(&o.kind, &src)?;
        // The paper gives the end-effector proposition to the objects the
        // robot can move.
        let grasp = kind == RegionType::Manipulation && o.grasp.unwrap_or(category == Category::Controllable);
        if o.grasp == Some(true) && kind != RegionType::Manipulation {
            return Err(WorldError::at(ErrorKind::Invalid, &src, "only manipulation objects can be grasped"));
        }
        needs_ee |= grasp;
        list.push((k.into_inner(), src, category, kind, grasp, o.at, o.pose));
    }
    if needs_ee && !scen.regions.iter().any(|r| r.is_end_effector()) {
        if let Some(taken) = scen.region("ee") {
            // Else the end effector added here was the duplicate, with no line to show.
            return Err(WorldError::maybe_at(
                ErrorKind::Duplicate,
                taken.source.as_ref(),
                "`ee` is the name of the end effector, which objects the robot holds need: name this region otherwise, or declare the end effector with `type = \"end_effector\"`",
            ));
        }
        scen.regions.push(Region {
            name: "ee".into(),
            kind: RegionType::Manipulation,
            shape: Shape::EndEffector,
            reach: Vec::new(),
            source: None,
        });
    }
    for (name, src, category, kind, grasp, at, pose) in list {
        let locations: Vec<String> = scen
            .regions
            .iter()
            .filter(|r| r.kind == kind && (grasp || !r.is_end_effector()))
            .map(|r| r.name.clone())
            .collect();
        let mut obj = Object { name, category, kind, locations, initial: None, source: Some(src.clone()) };
        obj.initial = match (at, pose) {
            (None, None) => {
                return Err(WorldError::at(
                    ErrorKind::Invalid,
                    &src,
                    "say where it starts: `at = \"region\"` or `pose = [...]`",
                ))
            }
            (Some(a), None) => {
                if scen.region(&a).is_none() {
                    return Err(WorldError::at(
                        ErrorKind::UnknownRegion,
                        &src,
                        format!("at = \"{a}\": no such region (regions: {})", names_list(&region_names(scen))),
                    ));
                }
                Some(Placement::Location(a))
            }
            (a, Some(p)) => {
                let p = script::coordinates(&src, &format!("{}.pose", src.entry), p)?;
                let ground = locate_object(scen, &obj, &p, None).map_err(|e| {
                    let kind = match e {
                        crate::grounding::GroundingProblem::Ambiguous { .. } => ErrorKind::TwoPlaces,
                        _ => ErrorKind::Invalid,
                    };
                    WorldError::at(kind, &src, format!("pose: {e}"))
                })?;
                if let Some(a) = a {
                    if a != ground {
                        return Err(WorldError::at(
                            ErrorKind::TwoPlaces,
                            &src,
                            format!(
                                "object `{}` is in two places: at = \"{a}\" but its pose {p:?} lies in `{ground}`",
                                obj.name
                            ),
                        ));
                    }
                }
                Some(Placement::Pose(p))
            }
        };
        scen.objects.push(obj);
    }
    Ok(())
}

fn region_names(scen: &Scenario) -> Vec<String> {
    scen.regions.iter().map(|r| r.name.clone()).collect()
}

fn inputs(cx: &Ctx, raw: Entries<toml::Value>, scen: &mut Scenario) -> Result<(), WorldError> {
    for (k, v) in in_order(raw) {
        let entry = format!("inputs.{}", k.get_ref());
        let src = cx.at(k.span(), &entry);
        let (initial, description) = match v.into_inner() {
            toml::Value::Boolean(b) => (b, None),
            t @ toml::Value::Table(_) => {
                let r: RawInput = t.try_into().map_err(|e: toml::de::Error| {
                    WorldError::at(ErrorKind::Syntax, &src, e.message().trim().to_string())
                })?;
                (r.initial, r.description)
            }
            _ => {
                return Err(WorldError::at(
                    ErrorKind::Syntax,
                    &src,
                    "expected its initial value (`true`/`false`) or `{ initial = ..., description = \"...\" }`",
                ))
            }
        };
        scen.user_inputs.push(UserInput { name: k.into_inner(), initial, description, source: Some(src) });
    }
    Ok(())
}

fn formulas(cx: &Ctx, raw: Vec<Spanned<RawFormula>>, entry: &str) -> Vec<UserFormula> {
    raw.into_iter()
        .enumerate()
        .map(|(i, f)| {
            let source = Some(cx.at(f.span(), format!("{entry}[{i}]")));
            match f.into_inner() {
                RawFormula::Text(formula) => UserFormula { formula, name: None, source },
                RawFormula::Named { name, formula } => UserFormula { formula, name: Some(name), source },
            }
        })
        .collect()
}

fn task(cx: &Ctx, raw: RawTask, scen: &Scenario) -> Result<Task, WorldError> {
    let mut assumptions = formulas(cx, raw.assumptions, "task.assumptions");
    for (i, o) in raw.static_objects.into_iter().enumerate() {
        let src = cx.at(o.span(), format!("task.static[{i}]"));
        let Some(obj) = scen.object(o.get_ref()) else {
            let names: Vec<&str> = scen.objects.iter().map(|o| o.name.as_str()).collect();
            return Err(WorldError::at(
                ErrorKind::UnknownObject,
                &src,
                format!("object `{}` is not defined (objects: {})", o.get_ref(), names_list(&names)),
            ));
        };
        for l in &obj.locations {
            let p = obj.prop(l);
            assumptions.push(UserFormula {
                formula: format!("{p} -> {p}'"),
                name: Some(format!("Static obstacle: {} stays in {l}", obj.name)),
                source: Some(src.clone()),
            });
        }
    }
    if raw.goals.is_empty() {
        // A run without a goal has nothing to do and idled to its time limit.
        let line = cx.text.lines().position(|l| l.trim_start().starts_with("[task]")).map_or(1, |i| i + 1);
        return Err(WorldError::at(
            ErrorKind::Invalid,
            &SourceRef::new(cx.file, line, "task.goals"),
            "the task has no goal: give at least one in `goals = [...]` (a run without one has nothing to do)",
        ));
    }
    Ok(Task {
        goals: formulas(cx, raw.goals, "task.goals"),
        env_goals: formulas(cx, raw.env_goals, "task.env_goals"),
        constraints: formulas(cx, raw.constraints, "task.constraints"),
        assumptions,
        initially_active: Vec::new(),
        one_object_per_region: raw.one_object_per_region,
    })
}

fn repair(cx: &Ctx, raw: RawRepair) -> RepairSettings {
    let d = RepairSettings::default();
    RepairSettings {
        mobile_repair: raw.mobile_repair.unwrap_or(d.mobile_repair),
        switch_repair: raw.switch_repair.unwrap_or(d.switch_repair),
        not_allowed: formulas(cx, raw.not_allowed, "repair.not_allowed"),
        not_allowed_frame: raw.not_allowed_frame.unwrap_or(d.not_allowed_frame),
        enforce_reactive_variables: raw.enforce_reactive_variables.unwrap_or(d.enforce_reactive_variables),
        post_first: raw.post_first.unwrap_or(d.post_first),
        seed: raw.seed.unwrap_or(d.seed),
        max_repair_cnt: raw.max_repair_cnt.unwrap_or(d.max_repair_cnt),
    }
}
