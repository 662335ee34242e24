//! Importing env_repair's input folders unchanged: `files.json` names the
//! locations, objects, user inputs, skills, `spec.json` and `opts.json`.

use crate::error::{line_of, names_list, ErrorKind, SourceRef, WorldError};
use crate::geometry::Aabb;
use crate::model::{
    Category, GroundingSettings, Object, Placement, Primitive, Region, RegionType, RepairSettings, Scenario, Shape,
    Skill, State, Step, Task, UserFormula, UserInput,
};
use crate::script::SimSettings;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

/// A JSON object with its keys in file order: env_repair's declaration order
/// is the order of its `[INPUT]` section.
struct Ordered<V>(Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Ordered<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V2<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for V2<V> {
            type Value = Ordered<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a JSON object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = m.next_entry::<String, V>()? {
                    out.push((k, v));
                }
                Ok(Ordered(out))
            }
        }
        d.deserialize_map(V2(PhantomData))
    }
}

#[derive(Deserialize)]
struct FilesJson {
    objects: String,
    locations: String,
    user_inputs: String,
    skills: String,
    spec_json: String,
    opts: Option<String>,
}

#[derive(Deserialize)]
struct RawLocation {
    #[serde(default)]
    dims: Vec<usize>,
    #[serde(default)]
    bounds: Vec<(f64, f64)>,
    #[serde(rename = "type")]
    kind: String,
    #[serde(default)]
    is_robot_location: bool,
}

#[derive(Deserialize)]
struct RawObject {
    #[serde(rename = "type")]
    kind: String,
    category: String,
}

type RawState = BTreeMap<String, bool>;

#[derive(Deserialize)]
struct RawSkill {
    primitive_skill: String,
    #[serde(rename = "type")]
    kind: String,
    initial_preconditions: Vec<RawState>,
    intermediate_states: Vec<(RawState, Vec<RawState>)>,
    final_postconditions: Vec<RawState>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Lines {
    Text(String),
    List(Vec<String>),
}

impl Lines {
    fn lines(&self) -> Vec<String> {
        let v: Vec<&str> = match self {
            Lines::Text(t) => t.lines().collect(),
            Lines::List(l) => l.iter().map(String::as_str).collect(),
        };
        v.into_iter().map(str::trim).filter(|l| !l.is_empty()).map(String::from).collect()
    }
}

#[derive(Deserialize)]
struct SpecJson {
    #[serde(default)]
    env_init_true: Vec<String>,
    #[serde(default)]
    sys_init_true: Vec<String>,
    env_live: Option<Lines>,
    sys_live: Option<Lines>,
    #[serde(default)]
    user_sys: Vec<String>,
    #[serde(default)]
    user_env: Vec<String>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct OptsJson {
    mobile_repair: Option<bool>,
    switch_repair: Option<bool>,
    enforce_reactive_variables: Option<bool>,
    post_first: Option<bool>,
    n_seeds: Option<u64>,
    max_repair_cnt: Option<u32>,
}

/// A file read for the import, kept for line numbers.
struct Source {
    name: String,
    text: String,
}

impl Source {
    fn read(path: &Path) -> Result<Source, WorldError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| WorldError::new(ErrorKind::Io, format!("cannot read {name}: {e}")))?;
        Ok(Source { name, text })
    }

    fn parse<'a, T: Deserialize<'a>>(&'a self) -> Result<T, WorldError> {
        serde_json::from_str(&self.text).map_err(|e| {
            WorldError::new(ErrorKind::Syntax, format!("{} (column {})", strip_position(&e.to_string()), e.column()))
                .in_file(&self.name)
                .with_line(e.line())
        })
    }

    /// Where an entry is written: the line of the first `"key"`.
    fn at(&self, key: &str, entry: &str) -> SourceRef {
        let line = self.text.find(&format!("\"{key}\"")).map_or(1, |off| line_of(&self.text, off));
        SourceRef::new(&self.name, line, entry)
    }

    /// Where a string value is written (JSON-escaped as serde writes it).
    fn at_string(&self, value: &str, entry: &str) -> SourceRef {
        let quoted = serde_json::to_string(value).unwrap_or_default();
        let line = self.text.find(&quoted).map_or(1, |off| line_of(&self.text, off));
        SourceRef::new(&self.name, line, entry)
    }
}

/// serde_json appends " at line L column C"; the error carries those apart.
fn strip_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// Finds a file named in `files.json`. env_repair's paths are relative to
/// its `scripts/` folder (`inputs/<name>/abstraction/objects.json`), so a
/// path is tried under `base_dir` (or the working folder), then ever shorter
/// tails of it under the folder holding `files.json`: that finds a copied
/// input folder such as `tests/data/fixtures/env_repair/three_violations/`.
fn resolve(rel: &str, files_dir: &Path, base_dir: Option<&Path>) -> Result<PathBuf, WorldError> {
    let rel_path = Path::new(rel);
    let mut tried = Vec::new();
    let first = match base_dir {
        Some(b) => b.join(rel_path),
        None => rel_path.to_path_buf(),
    };
    if first.is_file() {
        return Ok(first);
    }
    tried.push(first);
    let parts: Vec<_> = rel_path.components().collect();
    for skip in 0..parts.len() {
        let mut p = files_dir.to_path_buf();
        for c in &parts[skip..] {
            p.push(c);
        }
        if p.is_file() {
            return Ok(p);
        }
        tried.push(p);
    }
    let tried: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    Err(WorldError::new(ErrorKind::Io, format!("cannot find `{rel}` (tried {})", tried.join(", "))))
}

/// Reads an env_repair input folder through its `files.json`.
pub fn import_files_json(files_json: &Path, base_dir: Option<&Path>) -> Result<Scenario, WorldError> {
    let files_src = Source::read(files_json)?;
    let files: FilesJson = files_src.parse()?;
    let dir = files_json.parent().unwrap_or(Path::new("."));
    let load = |rel: &str| -> Result<Source, WorldError> {
        resolve(rel, dir, base_dir).map_err(|e| e.in_file(&files_src.name)).and_then(|p| Source::read(&p))
    };
    let loc_src = load(&files.locations)?;
    let obj_src = load(&files.objects)?;
    let ui_src = load(&files.user_inputs)?;
    let skill_src = load(&files.skills)?;
    let spec_src = load(&files.spec_json)?;
    let opts = match &files.opts {
        Some(rel) => load(rel)?.parse::<OptsJson>()?,
        None => OptsJson::default(),
    };

    let name = dir.file_name().map_or("env_repair".to_string(), |n| n.to_string_lossy().into_owned());
    let mut scen = Scenario::new(name);
    scen.file = Some(files_src.name.clone());
    scen.regions = read_locations(&loc_src)?;
    scen.objects = read_objects(&obj_src, &scen.regions)?;
    scen.user_inputs = read_user_inputs(&ui_src)?;
    scen.skills = read_skills(&skill_src)?;
    let spec: SpecJson = spec_src.parse()?;
    scen.task = read_task(&spec_src, &spec);
    for p in &spec.env_init_true {
        set_initially_true(&mut scen, p, spec_src.at_string(p, "env_init_true"))?;
    }
    scen.repair = opts.repair_settings();
    scen.grounding = GroundingSettings::default();
    scen.simulator = SimSettings::default();
    scen.validate()?;
    Ok(scen)
}

/// `locations.json`: the regions, boxes or the end effector.
fn read_locations(src: &Source) -> Result<Vec<Region>, WorldError> {
    let locations: Ordered<RawLocation> = src.parse()?;
    let mut regions = Vec::new();
    for (name, l) in locations.0 {
        let at = src.at(&name, &format!("locations.{name}"));
        let kind = RegionType::parse(&l.kind, &at)?;
        let shape = if l.is_robot_location {
            Shape::EndEffector
        } else {
            if !l.dims.is_empty() && l.dims.iter().enumerate().any(|(i, d)| i != *d) {
                return Err(WorldError::at(
                    ErrorKind::Invalid,
                    &at,
                    format!("dims {:?}: only boxes over the leading dimensions (0, 1, 2) are supported", l.dims),
                ));
            }
            Shape::Box(Aabb::new(l.bounds).map_err(|m| WorldError::at(ErrorKind::Invalid, &at, m))?)
        };
        regions.push(Region { name, kind, shape, reach: Vec::new(), source: Some(at) });
    }
    Ok(regions)
}

/// `objects.json`: the objects, with no initial place yet.
fn read_objects(src: &Source, regions: &[Region]) -> Result<Vec<Object>, WorldError> {
    let objects: Ordered<RawObject> = src.parse()?;
    let mut out = Vec::new();
    for (name, o) in objects.0 {
        let at = src.at(&name, &format!("objects.{name}"));
        let kind = RegionType::parse(&o.kind, &at)?;
        let category = Category::parse(&o.category, &at)?;
        // env_repair gives every object every location of its type, the
        // end effector included.
        let locations = regions.iter().filter(|r| r.kind == kind).map(|r| r.name.clone()).collect();
        out.push(Object { name, category, kind, locations, initial: None, source: Some(at) });
    }
    Ok(out)
}

/// `user_inputs.json`: only the names matter, all start false.
fn read_user_inputs(src: &Source) -> Result<Vec<UserInput>, WorldError> {
    let user_inputs: Ordered<serde_json::Value> = src.parse()?;
    Ok(user_inputs
        .0
        .into_iter()
        .map(|(name, _)| {
            let at = src.at(&name, &format!("user_inputs.{name}"));
            UserInput { name, initial: false, description: None, source: Some(at) }
        })
        .collect())
}

/// `skills.json`: every skill with its pre- and postconditions.
fn read_skills(src: &Source) -> Result<Vec<Skill>, WorldError> {
    let skills: Ordered<RawSkill> = src.parse()?;
    let mut out = Vec::new();
    for (name, s) in skills.0 {
        let at = src.at(&name, &format!("skills.{name}"));
        let primitive = Primitive::from_name(&s.primitive_skill).ok_or_else(|| {
            WorldError::at(
                ErrorKind::Syntax,
                &at,
                format!("primitive_skill `{}`: expected movebase, pickup or dropoff", s.primitive_skill),
            )
        })?;
        let kind = RegionType::parse(&s.kind, &at)?;
        out.push(Skill {
            name,
            kind,
            primitive,
            initial: s.initial_preconditions.into_iter().map(State).collect(),
            steps: s
                .intermediate_states
                .into_iter()
                .map(|(pre, posts)| Step { pre: State(pre), posts: posts.into_iter().map(State).collect() })
                .collect(),
            finals: s.final_postconditions.into_iter().map(State).collect(),
            source: Some(at),
        });
    }
    Ok(out)
}

/// `spec.json`'s goals, user constraints and assumptions.
fn read_task(src: &Source, spec: &SpecJson) -> Task {
    let user = |text: &str, entry: &str| UserFormula {
        formula: text.to_string(),
        name: None,
        source: Some(src.at_string(text, entry)),
    };
    let lines = |l: &Option<Lines>| l.as_ref().map(Lines::lines).unwrap_or_default();
    Task {
        goals: lines(&spec.sys_live).iter().map(|t| user(t, "sys_live")).collect(),
        env_goals: lines(&spec.env_live).iter().map(|t| user(t, "env_live")).collect(),
        constraints: spec.user_sys.iter().map(|t| user(t, "user_sys")).collect(),
        assumptions: spec.user_env.iter().map(|t| user(t, "user_env")).collect(),
        initially_active: spec.sys_init_true.clone(),
        one_object_per_region: true,
    }
}

/// One `env_init_true` entry: a user input that starts true, or where an
/// object starts.
fn set_initially_true(scen: &mut Scenario, p: &str, src: SourceRef) -> Result<(), WorldError> {
    if let Some(u) = scen.user_inputs.iter_mut().find(|u| u.name == p) {
        u.initial = true;
        return Ok(());
    }
    let Some((oi, loc)) = scen
        .objects
        .iter()
        .enumerate()
        .find_map(|(i, o)| o.locations.iter().find(|l| o.prop(l) == p).map(|l| (i, l.clone())))
    else {
        let known: Vec<String> = scen.propositions().into_iter().map(|p| p.name).collect();
        return Err(WorldError::at(
            ErrorKind::UnknownName,
            &src,
            format!("`{p}` is not an input (inputs: {})", names_list(&known)),
        ));
    };
    let o = &mut scen.objects[oi];
    if let Some(Placement::Location(prev)) = &o.initial {
        return Err(WorldError::at(
            ErrorKind::TwoPlaces,
            &src,
            format!("object `{}` starts in two places: `{prev}` and `{loc}`", o.name),
        ));
    }
    o.initial = Some(Placement::Location(loc));
    Ok(())
}

impl OptsJson {
    /// The repair settings, defaults where `opts.json` says nothing.
    fn repair_settings(&self) -> RepairSettings {
        let d = RepairSettings::default();
        RepairSettings {
            mobile_repair: self.mobile_repair.unwrap_or(d.mobile_repair),
            switch_repair: self.switch_repair.unwrap_or(d.switch_repair),
            not_allowed: Vec::new(),
            // env_repair's generated spec has no [NOT_ALLOWED_REPAIR] lines;
            // its repair adds them itself.
            not_allowed_frame: false,
            enforce_reactive_variables: self.enforce_reactive_variables.unwrap_or(d.enforce_reactive_variables),
            post_first: self.post_first.unwrap_or(d.post_first),
            seed: self.n_seeds.unwrap_or(d.seed),
            max_repair_cnt: self.max_repair_cnt.unwrap_or(d.max_repair_cnt),
        }
    }
}
