//! The abstraction of Section II-B: regions, objects, user inputs and skills,
//! the task, and the settings later stages read (repair, grounding, the
//! simulator and its disturbance script).

use crate::error::{ErrorKind, SourceRef, WorldError};
use crate::geometry::Aabb;
use crate::script::{Disturbance, SimSettings};

mod state;
pub use state::{InputState, State};

/// Where objects of a region's type can be: the floor (mobile) or a table
/// (manipulation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RegionType {
    /// On the floor: the robot base and what moves on the floor.
    Mobile,
    /// On tables and in the end effector: what the arm handles.
    Manipulation,
}

impl RegionType {
    /// The type as both input formats write it.
    pub fn name(self) -> &'static str {
        match self {
            RegionType::Mobile => "mobile",
            RegionType::Manipulation => "manipulation",
        }
    }
}

/// How a location is grounded.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A box in the workspace.
    Box(Aabb),
    /// A location attached to the robot (the end effector `ee`): an object is
    /// there when it is within epsilon of the end effector's pose.
    EndEffector,
}

#[derive(Clone, Debug, PartialEq)]
/// A named location: a box of a type, or the end effector.
pub struct Region {
    /// The name, part of the propositions `p_<object>_<name>`.
    pub name: String,
    /// Which objects can be in it.
    pub kind: RegionType,
    /// How it is grounded.
    pub shape: Shape,
    /// For a table: the floor regions from which the arm reaches it (pick
    /// and place skills start and end with the base in one of them).
    pub reach: Vec<String>,
    /// Where it was written.
    pub source: Option<SourceRef>,
}

impl Region {
    /// The box, unless this is the end effector.
    pub fn aabb(&self) -> Option<&Aabb> {
        match &self.shape {
            Shape::Box(b) => Some(b),
            Shape::EndEffector => None,
        }
    }

    /// Whether this is the end effector.
    pub fn is_end_effector(&self) -> bool {
        matches!(self.shape, Shape::EndEffector)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// Whether the robot decides where an object is.
pub enum Category {
    /// The robot can change where it is (its base, what it carries).
    Controllable,
    /// The robot cannot (obstacles others move).
    Uncontrollable,
}

impl Category {
    /// The category as both input formats write it.
    pub fn name(self) -> &'static str {
        match self {
            Category::Controllable => "controllable",
            Category::Uncontrollable => "uncontrollable",
        }
    }

    /// Reads a category as both input formats write it.
    pub(crate) fn parse(s: &str, src: &SourceRef) -> Result<Category, WorldError> {
        match s {
            "controllable" => Ok(Category::Controllable),
            "uncontrollable" => Ok(Category::Uncontrollable),
            c => Err(WorldError::at(
                ErrorKind::Syntax,
                src,
                format!("category `{c}`: expected `controllable` or `uncontrollable`"),
            )),
        }
    }
}

impl RegionType {
    /// Reads an object, location or skill type as both input formats write it.
    pub(crate) fn parse(s: &str, src: &SourceRef) -> Result<RegionType, WorldError> {
        match s {
            "mobile" => Ok(RegionType::Mobile),
            "manipulation" => Ok(RegionType::Manipulation),
            t => {
                Err(WorldError::at(ErrorKind::Syntax, src, format!("type `{t}`: expected `mobile` or `manipulation`")))
            }
        }
    }
}

/// Which regions an object lives in: mobile objects on the floor,
/// manipulation objects on tables (and in the end effector).
pub type ObjectType = RegionType;

/// Where an object starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// In a named location.
    Location(String),
    /// At a pose, grounded through the regions' boxes.
    Pose(Vec<f64>),
}

#[derive(Clone, Debug, PartialEq)]
/// Something whose location the abstraction tracks: the robot base, an
/// obstacle, an object the arm handles.
pub struct Object {
    /// The name, part of its propositions `p_<name>_<location>`.
    pub name: String,
    /// Whether the robot moves it.
    pub category: Category,
    /// Which regions it lives in.
    pub kind: ObjectType,
    /// The locations this object can be in, in proposition order.
    pub locations: Vec<String>,
    /// Where it starts (else the scenario's initial state is not known).
    pub initial: Option<Placement>,
    /// Where it was written.
    pub source: Option<SourceRef>,
}

impl Object {
    /// Whether the robot moves it.
    pub fn controllable(&self) -> bool {
        self.category == Category::Controllable
    }

    /// The proposition `p_<object>_<location>`.
    pub fn prop(&self, location: &str) -> String {
        prop_name(&self.name, location)
    }
}

/// The proposition `p_<object>_<location>`: the object is in the location.
pub fn prop_name(object: &str, location: &str) -> String {
    format!("p_{object}_{location}")
}

/// A Boolean set from outside (a keyboard, a sensor), e.g. `empty`.
#[derive(Clone, Debug, PartialEq)]
pub struct UserInput {
    /// The name, also its proposition.
    pub name: String,
    /// Its value in the initial state.
    pub initial: bool,
    /// What it means, for people.
    pub description: Option<String>,
    /// Where it was written.
    pub source: Option<SourceRef>,
}

/// Which frame axioms a skill is subject to.
pub type SkillType = RegionType;

/// What the runtime executes for a skill.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// Drive the base (a mobile skill).
    MoveBase,
    /// Pick an object up with the arm.
    Pick,
    /// Put the held object down.
    Place,
}

impl Primitive {
    /// mend's name for it.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::MoveBase => "move_base",
            Primitive::Pick => "pick",
            Primitive::Place => "place",
        }
    }

    /// From mend's names or env_repair's (`movebase`, `pickup`, `dropoff`).
    pub fn from_name(s: &str) -> Option<Primitive> {
        match s {
            "move_base" | "movebase" | "move" => Some(Primitive::MoveBase),
            "pick" | "pickup" => Some(Primitive::Pick),
            "place" | "dropoff" => Some(Primitive::Place),
            _ => None,
        }
    }

    /// The frame axioms of skills that execute it: mobile for moving the base,
    /// manipulation for the arm.
    pub fn skill_type(self) -> SkillType {
        match self {
            Primitive::MoveBase => RegionType::Mobile,
            Primitive::Pick | Primitive::Place => RegionType::Manipulation,
        }
    }
}

/// One intermediate state of a skill and its possible postconditions.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Step {
    /// The state the robot is in during the step.
    pub pre: State,
    /// Where the step may lead (more than one: the outcome is not certain).
    pub posts: Vec<State>,
}

#[derive(Clone, Debug, PartialEq, Eq)]
/// A skill: what the robot can do, as the symbolic states it goes through
/// (Section II-B's initial preconditions, intermediate states and final
/// postconditions) and the primitive that carries it out.
pub struct Skill {
    /// The name, also its output proposition.
    pub name: String,
    /// Which frame axioms apply (the symbols it may change).
    pub kind: SkillType,
    /// What the runtime executes.
    pub primitive: Primitive,
    /// The initial preconditions: where the skill may start.
    pub initial: Vec<State>,
    /// The intermediate states and their successors.
    pub steps: Vec<Step>,
    /// The final postconditions: where the skill ends.
    pub finals: Vec<State>,
    /// Where it was written.
    pub source: Option<SourceRef>,
}

impl Skill {
    /// Whether `s` is the precondition of one of the skill's steps.
    pub fn is_pre(&self, s: &State) -> bool {
        self.steps.iter().any(|st| st.pre == *s)
    }

    /// Whether `s` is one of the skill's final postconditions.
    pub fn is_final(&self, s: &State) -> bool {
        self.finals.contains(s)
    }
}

/// A formula written by the user, one line of the spec.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UserFormula {
    /// structuredslugs syntax over the spec's propositions.
    pub formula: String,
    /// A name for reports ("Constraint 2", "Assumption 1: stone static").
    pub name: Option<String>,
    /// Where it was written.
    pub source: Option<SourceRef>,
}

impl UserFormula {
    /// An unnamed formula built by a program.
    pub fn new(formula: impl Into<String>) -> Self {
        UserFormula { formula: formula.into(), name: None, source: None }
    }
}

/// The task and the user's constraints and assumptions.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Task {
    /// `[SYS_LIVENESS]`.
    pub goals: Vec<UserFormula>,
    /// `[ENV_LIVENESS]`.
    pub env_goals: Vec<UserFormula>,
    /// User safety constraints, `[SYS_TRANS_HARD]`.
    pub constraints: Vec<UserFormula>,
    /// User environment assumptions, `[ENV_TRANS_HARD]`, one line each so a
    /// violated one can be named.
    pub assumptions: Vec<UserFormula>,
    /// Skills active in the initial state (normally none).
    pub initially_active: Vec<String>,
    /// Constraint 1 of the paper: a region holds at most one object.
    pub one_object_per_region: bool,
}

/// What repair may change, and env_repair's options.
#[derive(Clone, Debug, PartialEq)]
pub struct RepairSettings {
    /// New skills change mobile symbols only (else manipulation symbols only).
    pub mobile_repair: bool,
    /// Flip `mobile_repair` after every failed repair round.
    pub switch_repair: bool,
    /// Extra `[NOT_ALLOWED_REPAIR]` lines.
    pub not_allowed: Vec<UserFormula>,
    /// Also write the "other type must not change" line into
    /// `[NOT_ALLOWED_REPAIR]` (env_repair adds it at repair time; its
    /// generated spec files do not have it).
    pub not_allowed_frame: bool,
    /// Make the skill outputs reactive in the repaired spec (env_repair's
    /// `enforce_reactive_variables`).
    pub enforce_reactive_variables: bool,
    /// Start repair with Modify-Postconditions (env_repair's `post_first`).
    pub post_first: bool,
    /// Seed of repair's random choices (env_repair's `n_seeds`).
    pub seed: u64,
    /// Modifications per repair attempt (env_repair's `max_repair_cnt`).
    pub max_repair_cnt: u32,
}

impl Default for RepairSettings {
    fn default() -> Self {
        RepairSettings {
            mobile_repair: true,
            switch_repair: true,
            not_allowed: Vec::new(),
            not_allowed_frame: true,
            enforce_reactive_variables: true,
            post_first: false,
            seed: 42,
            max_repair_cnt: 40,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
/// How poses are mapped to input states.
pub struct GroundingSettings {
    /// An object is in the end effector when it is closer than this to it.
    pub ee_epsilon: f64,
}

impl Default for GroundingSettings {
    fn default() -> Self {
        GroundingSettings { ee_epsilon: 0.05 }
    }
}

/// Everything a robotics user knows about a setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// The name, for reports (an env_repair folder's name when imported).
    pub name: String,
    /// What the scenario is about, for people.
    pub description: Option<String>,
    /// The file it was read from, for messages.
    pub file: Option<String>,
    /// Regions in declaration order.
    pub regions: Vec<Region>,
    /// Objects in declaration order (it fixes the propositions' order).
    pub objects: Vec<Object>,
    /// User inputs in declaration order.
    pub user_inputs: Vec<UserInput>,
    /// Skills in declaration order.
    pub skills: Vec<Skill>,
    /// The task.
    pub task: Task,
    /// What repair may change.
    pub repair: RepairSettings,
    /// How poses are grounded.
    pub grounding: GroundingSettings,
    /// The simulator's settings.
    pub simulator: SimSettings,
    /// What the simulator does behind the robot's back.
    pub disturbances: Vec<Disturbance>,
}

/// One input proposition and what it stands for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Prop {
    /// The proposition's name.
    pub name: String,
    /// `Some((object, location))` for `p_<object>_<location>`, `None` for a user input.
    pub at: Option<(String, String)>,
    /// Whether the robot decides its value (an object it moves).
    pub controllable: bool,
    /// The object's type (user inputs: none).
    pub kind: Option<ObjectType>,
}

impl Scenario {
    /// An empty scenario to fill in from code.
    pub fn new(name: impl Into<String>) -> Self {
        Scenario {
            name: name.into(),
            description: None,
            file: None,
            regions: Vec::new(),
            objects: Vec::new(),
            user_inputs: Vec::new(),
            skills: Vec::new(),
            task: Task { one_object_per_region: true, ..Task::default() },
            repair: RepairSettings::default(),
            grounding: GroundingSettings::default(),
            simulator: SimSettings::default(),
            disturbances: Vec::new(),
        }
    }

    /// The region with this name.
    pub fn region(&self, name: &str) -> Option<&Region> {
        self.regions.iter().find(|r| r.name == name)
    }

    /// The object with this name.
    pub fn object(&self, name: &str) -> Option<&Object> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// The skill with this name.
    pub fn skill(&self, name: &str) -> Option<&Skill> {
        self.skills.iter().find(|s| s.name == name)
    }

    /// The user input with this name.
    pub fn user_input(&self, name: &str) -> Option<&UserInput> {
        self.user_inputs.iter().find(|u| u.name == name)
    }

    /// The robot base: the only controllable mobile object, if there is one.
    pub fn robot(&self) -> Option<&Object> {
        let mut it = self.objects.iter().filter(|o| o.controllable() && o.kind == RegionType::Mobile);
        match (it.next(), it.next()) {
            (Some(o), None) => Some(o),
            _ => None,
        }
    }

    /// The input propositions in `[INPUT]` order: the mobile objects'
    /// locations, then the manipulation objects', each group in object
    /// order, then the user inputs. Objects that share regions are declared
    /// next to each other because the BDD variable order starts from the
    /// declaration order, and one-object-per-region constraints between
    /// objects declared far apart make the factory's transition relation
    /// 100 times larger.
    pub fn propositions(&self) -> Vec<Prop> {
        let mut out = Vec::new();
        let mobile = self.objects.iter().filter(|o| o.kind == RegionType::Mobile);
        let manipulation = self.objects.iter().filter(|o| o.kind == RegionType::Manipulation);
        for o in mobile.chain(manipulation) {
            for l in &o.locations {
                out.push(Prop {
                    name: o.prop(l),
                    at: Some((o.name.clone(), l.clone())),
                    controllable: o.controllable(),
                    kind: Some(o.kind),
                });
            }
        }
        for u in &self.user_inputs {
            out.push(Prop { name: u.name.clone(), at: None, controllable: false, kind: None });
        }
        out
    }

    /// Which object and location a proposition names.
    pub fn locate(&self, prop: &str) -> Option<(&Object, &str)> {
        // Matched piecewise against `p_<object>_<location>` rather than by
        // spelling every proposition: grounding asks this per input per step.
        let rest = prop.strip_prefix("p_")?;
        self.objects.iter().find_map(|o| {
            let location = rest.strip_prefix(o.name.as_str())?.strip_prefix('_')?;
            o.locations.iter().find(|l| l.as_str() == location).map(|l| (o, l.as_str()))
        })
    }

    /// A disturbance condition (a formula over the current inputs) parsed
    /// as an `[ENV_INIT]` line of a spec declaring the scenario's
    /// propositions, which checks both the syntax and the variables. The
    /// scenario loader and the simulator both read conditions through this,
    /// so they accept the same formulas.
    pub fn condition_spec(&self, formula: &str) -> Result<mend_logic::Spec, String> {
        if formula.contains('\n') || formula.trim().is_empty() {
            return Err("a condition must be one non-empty line".into());
        }
        let mut text = String::from("[INPUT]\n");
        for p in self.propositions() {
            text.push_str(&p.name);
            text.push('\n');
        }
        text.push_str("\n[ENV_INIT]\n");
        text.push_str(formula.trim());
        text.push('\n');
        mend_logic::parse_str("condition", &text, mend_logic::Format::StructuredSlugs).map_err(|e| e.message)
    }
}

#[cfg(test)]
mod tests;
