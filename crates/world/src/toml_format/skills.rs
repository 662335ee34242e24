//! Skills in the scenario format: sentences (`x0 -> x2 -> x4`, `pick cup
//! from t2`, `place cup on t4`), optionally with facts that hold throughout,
//! or explicit states.

use super::Ctx;
use crate::error::{names_list, quoted, ErrorKind, SourceRef, WorldError};
use crate::model::{Primitive, RegionType, Scenario, Skill, State, Step};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSkill {
    /// A sentence, as in the short form.
    path: Option<String>,
    /// Facts that hold in every state of the skill (`"cup in ee"`).
    #[serde(default, rename = "with")]
    with_facts: Vec<String>,
    primitive: Option<String>,
    #[serde(rename = "type")]
    kind: Option<String>,
    initial: Option<Vec<String>>,
    steps: Option<Vec<String>>,
    #[serde(rename = "final")]
    finals: Option<Vec<String>>,
    #[serde(default)]
    #[allow(dead_code)]
    description: Option<String>,
}

/// One skill entry.
pub(super) fn skill(
    cx: &Ctx,
    scen: &Scenario,
    key: Spanned<String>,
    value: Spanned<toml::Value>,
) -> Result<Skill, WorldError> {
    let name = key.get_ref().clone();
    let src = cx.at(key.span(), format!("skills.{name}"));
    match value.into_inner() {
        toml::Value::String(s) => sentence(scen, &name, &src, &s, &State::new()),
        t @ toml::Value::Table(_) => {
            let raw: RawSkill = t.try_into().map_err(|e: toml::de::Error| {
                WorldError::at(ErrorKind::Syntax, &src, e.message().trim().to_string())
            })?;
            table(scen, &name, &src, raw)
        }
        _ => Err(WorldError::at(
            ErrorKind::Syntax,
            &src,
            "expected a sentence (\"x0 -> x2\", \"pick cup from t2\", \"place cup on t4\") or a table",
        )),
    }
}

fn table(scen: &Scenario, name: &str, src: &SourceRef, raw: RawSkill) -> Result<Skill, WorldError> {
    let mut with = State::new();
    for f in &raw.with_facts {
        add_facts(scen, src, &mut with, f, "with")?;
    }
    if let Some(p) = &raw.path {
        if raw.steps.is_some() || raw.initial.is_some() || raw.finals.is_some() || raw.primitive.is_some() {
            return Err(WorldError::at(
                ErrorKind::Invalid,
                src,
                "give either `path` or explicit `steps` (with `primitive`), not both",
            ));
        }
        return sentence(scen, name, src, p, &with);
    }
    let Some(steps_text) = raw.steps else {
        return Err(WorldError::at(ErrorKind::Syntax, src, "a skill table needs `path` or `steps`"));
    };
    let Some(prim) = raw.primitive.as_deref() else {
        return Err(WorldError::at(
            ErrorKind::Syntax,
            src,
            "explicit steps need `primitive = \"move_base\" | \"pick\" | \"place\"`",
        ));
    };
    let primitive = Primitive::from_name(prim).ok_or_else(|| {
        WorldError::at(ErrorKind::Syntax, src, format!("primitive `{prim}`: expected `move_base`, `pick` or `place`"))
    })?;
    let kind = match raw.kind.as_deref() {
        None => primitive.skill_type(),
        Some("mobile") => RegionType::Mobile,
        Some("manipulation") => RegionType::Manipulation,
        Some(t) => {
            return Err(WorldError::at(
                ErrorKind::Syntax,
                src,
                format!("type `{t}`: expected `mobile` or `manipulation`"),
            ))
        }
    };
    let parse_state = |text: &str, what: &str| -> Result<State, WorldError> {
        let mut s = with.clone();
        add_facts(scen, src, &mut s, text, what)?;
        Ok(s)
    };
    let mut steps = Vec::new();
    for (i, t) in steps_text.iter().enumerate() {
        let what = format!("steps[{i}]");
        let Some((pre, posts)) = t.split_once("->") else {
            return Err(WorldError::at(
                ErrorKind::Syntax,
                src,
                format!("{what} `{}`: expected `state -> state | state ...`", quoted(t, 0, 0)),
            ));
        };
        let pre = parse_state(pre, &what)?;
        let posts = posts.split('|').map(|p| parse_state(p, &what)).collect::<Result<Vec<_>, _>>()?;
        steps.push(Step { pre, posts });
    }
    let mut skill = Skill {
        name: name.into(),
        kind,
        primitive,
        initial: Vec::new(),
        steps,
        finals: Vec::new(),
        source: Some(src.clone()),
    };
    skill.initial = match raw.initial {
        Some(v) => v.iter().map(|t| parse_state(t, "initial")).collect::<Result<_, _>>()?,
        // Where the skill can start: the preconditions no step leads to.
        None => dedup(skill.steps.iter().map(|s| s.pre.clone()).filter(|p| !is_post(&skill, p)).collect()),
    };
    skill.finals = match raw.finals {
        Some(v) => v.iter().map(|t| parse_state(t, "final")).collect::<Result<_, _>>()?,
        None => dedup(skill.steps.iter().flat_map(|s| s.posts.iter()).filter(|p| !skill.is_pre(p)).cloned().collect()),
    };
    Ok(skill)
}

fn is_post(skill: &Skill, s: &State) -> bool {
    skill.steps.iter().any(|st| st.posts.contains(s))
}

fn dedup(v: Vec<State>) -> Vec<State> {
    let mut out: Vec<State> = Vec::new();
    for s in v {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Adds comma-separated facts to a state: `object in location` (the object
/// there and nowhere else), or a proposition `p_x` / `!p_x`.
fn add_facts(scen: &Scenario, src: &SourceRef, state: &mut State, text: &str, what: &str) -> Result<(), WorldError> {
    for fact in text.split(',').map(str::trim) {
        if fact.is_empty() {
            return Err(WorldError::at(
                ErrorKind::Syntax,
                src,
                format!("{what}: empty fact in `{}`", quoted(text, 0, 0)),
            ));
        }
        let words: Vec<&str> = fact.split_whitespace().collect();
        if let [obj, "in", loc] = words.as_slice() {
            let o = object(scen, src, obj)?;
            if !o.locations.iter().any(|l| l == loc) {
                return Err(unknown_location(scen, src, o, loc, what));
            }
            if let Some(prev) = o.locations.iter().find(|l| *l != loc && state.get(&o.prop(l)) == Some(true)) {
                return Err(WorldError::at(
                    ErrorKind::TwoPlaces,
                    src,
                    format!("{what}: object `{obj}` is put in two places at once: `{prev}` and `{loc}`"),
                ));
            }
            state.place(o, loc);
            continue;
        }
        let (prop, value) = match fact.strip_prefix('!') {
            Some(p) => (p.trim(), false),
            None => (fact, true),
        };
        if words.len() != 1 || scen.locate(prop).is_none() {
            return Err(WorldError::at(
                ErrorKind::UnknownName,
                src,
                format!("{what}: `{}` is neither `object in location` nor an input proposition", quoted(fact, 0, 0)),
            ));
        }
        state.set(prop, value);
    }
    Ok(())
}

fn object<'a>(scen: &'a Scenario, src: &SourceRef, name: &str) -> Result<&'a crate::model::Object, WorldError> {
    scen.object(name).ok_or_else(|| {
        let names: Vec<&str> = scen.objects.iter().map(|o| o.name.as_str()).collect();
        WorldError::at(
            ErrorKind::UnknownObject,
            src,
            format!("object `{name}` is not defined (objects: {})", names_list(&names)),
        )
    })
}

fn unknown_location(scen: &Scenario, src: &SourceRef, o: &crate::model::Object, loc: &str, what: &str) -> WorldError {
    match scen.region(loc) {
        None => WorldError::at(
            ErrorKind::UnknownRegion,
            src,
            format!(
                "{what}: region `{loc}` is not defined (regions: {})",
                names_list(&scen.regions.iter().map(|r| r.name.as_str()).collect::<Vec<_>>())
            ),
        ),
        Some(r) => WorldError::at(
            ErrorKind::WrongType,
            src,
            format!("{what}: object `{}` ({}) cannot be in `{loc}` ({})", o.name, o.kind.name(), r.kind.name()),
        ),
    }
}

/// The short forms.
fn sentence(scen: &Scenario, name: &str, src: &SourceRef, text: &str, with: &State) -> Result<Skill, WorldError> {
    let words: Vec<&str> = text.split_whitespace().collect();
    match words.as_slice() {
        ["pick", obj, "from", table] => manipulation(scen, name, src, Primitive::Pick, obj, table, with),
        ["place", obj, "on", table] => manipulation(scen, name, src, Primitive::Place, obj, table, with),
        [first, ..] if *first == "pick" || *first == "place" => Err(WorldError::at(
            ErrorKind::Syntax,
            src,
            format!("`{}`: expected `pick OBJECT from TABLE` or `place OBJECT on TABLE`", quoted(text, 0, 0)),
        )),
        _ => path(scen, name, src, text, with),
    }
}

fn robot<'a>(scen: &'a Scenario, src: &SourceRef) -> Result<&'a crate::model::Object, WorldError> {
    scen.robot().ok_or_else(|| {
        WorldError::at(
            ErrorKind::Invalid,
            src,
            "move and reach skills need exactly one controllable mobile object (the robot base)",
        )
    })
}

fn with_state(
    scen: &Scenario,
    src: &SourceRef,
    with: &State,
    moved: &crate::model::Object,
) -> Result<State, WorldError> {
    for p in with.0.keys() {
        if scen.locate(p).is_some_and(|(o, _)| o.name == moved.name) {
            return Err(WorldError::at(
                ErrorKind::Invalid,
                src,
                format!("`with` fixes `{}`, which this skill moves", moved.name),
            ));
        }
    }
    Ok(with.clone())
}

/// `r0 -> r1 -> ... -> rn`: the robot base drives through adjacent floor regions.
fn path(scen: &Scenario, name: &str, src: &SourceRef, text: &str, with: &State) -> Result<Skill, WorldError> {
    let regions: Vec<&str> = text.split("->").map(str::trim).collect();
    if regions.len() < 2 || regions.iter().any(|r| r.is_empty() || r.contains(char::is_whitespace)) {
        return Err(WorldError::at(
            ErrorKind::Syntax,
            src,
            format!(
                "`{}`: expected a path `r0 -> r1 -> ...`, `pick OBJECT from TABLE` or `place OBJECT on TABLE`",
                quoted(text, 0, 0)
            ),
        ));
    }
    let base = robot(scen, src)?;
    let with = with_state(scen, src, with, base)?;
    for (i, r) in regions.iter().enumerate() {
        if !base.locations.iter().any(|l| l == r) {
            return Err(unknown_location(scen, src, base, r, "path"));
        }
        if regions[..i].contains(r) {
            return Err(WorldError::at(
                ErrorKind::Invalid,
                src,
                format!("path `{}` visits `{r}` twice", quoted(text, at(text, r), r.len())),
            ));
        }
        if i > 0 {
            let prev = regions[i - 1];
            let (Some(a), Some(b)) = (scen.region(prev).and_then(|x| x.aabb()), scen.region(r).and_then(|x| x.aabb()))
            else {
                continue;
            };
            if !a.adjacent(b) {
                return Err(WorldError::at(
                    ErrorKind::NotAdjacent,
                    src,
                    format!(
                        "path `{}`: regions `{prev}` and `{r}` are not adjacent (their boxes share no face)",
                        quoted(text, at(text, r), r.len())
                    ),
                ));
            }
        }
    }
    let states: Vec<State> = regions
        .iter()
        .map(|r| {
            let mut s = with.clone();
            s.place(base, r);
            s
        })
        .collect();
    let steps = states.windows(2).map(|w| Step { pre: w[0].clone(), posts: vec![w[1].clone()] }).collect();
    Ok(Skill {
        name: name.into(),
        kind: RegionType::Mobile,
        primitive: Primitive::MoveBase,
        initial: vec![states[0].clone()],
        steps,
        finals: states.last().cloned().into_iter().collect(),
        source: Some(src.clone()),
    })
}

/// Byte offset of `part` (a slice of `text`) in `text`, for quoting.
fn at(text: &str, part: &str) -> usize {
    (part.as_ptr() as usize).saturating_sub(text.as_ptr() as usize).min(text.len())
}

/// `pick OBJ from TABLE` / `place OBJ on TABLE`, from every floor region the
/// table is reachable from.
fn manipulation(
    scen: &Scenario,
    name: &str,
    src: &SourceRef,
    primitive: Primitive,
    obj: &str,
    table: &str,
    with: &State,
) -> Result<Skill, WorldError> {
    let o = object(scen, src, obj)?;
    if !o.controllable() || o.kind != RegionType::Manipulation {
        return Err(WorldError::at(
            ErrorKind::WrongType,
            src,
            format!(
                "`{obj}` is {} {}: only controllable manipulation objects are picked and placed",
                o.category.name(),
                o.kind.name()
            ),
        ));
    }
    let Some(region) = scen.region(table) else {
        return Err(unknown_location(scen, src, o, table, "table"));
    };
    if region.kind != RegionType::Manipulation || region.is_end_effector() {
        return Err(WorldError::at(ErrorKind::WrongType, src, format!("`{table}` is not a table")));
    }
    let Some(ee) = o.locations.iter().find(|l| scen.region(l).is_some_and(|r| r.is_end_effector())) else {
        return Err(WorldError::at(ErrorKind::Invalid, src, format!("object `{obj}` cannot be held (grasp = false)")));
    };
    if !o.locations.iter().any(|l| l == table) {
        return Err(unknown_location(scen, src, o, table, "table"));
    }
    let with = with_state(scen, src, with, o)?;
    let (from, to) = if primitive == Primitive::Pick { (table, ee.as_str()) } else { (ee.as_str(), table) };
    let mut bases: Vec<Option<&str>> = Vec::new();
    match scen.robot() {
        Some(_) if region.reach.is_empty() => {
            return Err(WorldError::at(
                ErrorKind::Invalid,
                src,
                format!("table `{table}` has no `reach`: say from which floor regions the arm reaches it"),
            ))
        }
        Some(_) => bases.extend(region.reach.iter().map(|r| Some(r.as_str()))),
        None => bases.push(None),
    }
    let mut skill = Skill {
        name: name.into(),
        kind: RegionType::Manipulation,
        primitive,
        initial: Vec::new(),
        steps: Vec::new(),
        finals: Vec::new(),
        source: Some(src.clone()),
    };
    for b in bases {
        let mut pre = with.clone();
        if let (Some(b), Some(robot)) = (b, scen.robot()) {
            if with.0.keys().any(|p| scen.locate(p).is_some_and(|(x, _)| x.name == robot.name)) {
                return Err(WorldError::at(ErrorKind::Invalid, src, "`with` may not fix the base of a pick or place"));
            }
            pre.place(robot, b);
        }
        let mut post = pre.clone();
        pre.place(o, from);
        post.place(o, to);
        skill.initial.push(pre.clone());
        skill.steps.push(Step { pre, posts: vec![post.clone()] });
        skill.finals.push(post);
    }
    Ok(skill)
}

#[cfg(test)]
mod tests {
    use crate::model::{Primitive, State};
    use mend_test_support::scenarios::{CORRIDOR, CORRIDOR_WITH_DESK, FOUR_ROOMS};

    /// The corridor with a drive carrying the cup, a pick and a branching
    /// drive.
    fn scen_text() -> String {
        format!(
            r#"{CORRIDOR}[skills]
go = {{ path = "a -> b -> c", with = ["cup in ee"] }}
pick = "pick cup from shelf"
[task]
goals = ["p_base_c"]
"#
        )
    }

    fn st(facts: &[(String, bool)]) -> State {
        State(facts.iter().cloned().collect())
    }

    /// The base in region `at` of a, b, c.
    fn base(at: &str) -> Vec<(String, bool)> {
        ["a", "b", "c"].iter().map(|r| (format!("p_base_{r}"), *r == at)).collect()
    }

    fn cup(at: &str) -> [(String, bool); 2] {
        [("p_cup_shelf".to_string(), at == "shelf"), ("p_cup_ee".to_string(), at == "ee")]
    }

    #[test]
    fn a_path_with_facts_holds_them_in_every_state() {
        let s = crate::parse_scenario("s.toml", &scen_text()).unwrap();
        let go = s.skill("go").unwrap();
        assert_eq!(go.primitive, Primitive::MoveBase);
        let with_cup = |at: &str| {
            let mut v = base(at);
            v.extend(cup("ee"));
            st(&v)
        };
        assert_eq!(go.initial, vec![with_cup("a")]);
        assert_eq!(go.steps.len(), 2);
        assert_eq!(go.steps[1].pre, with_cup("b"));
        assert_eq!(go.steps[1].posts, vec![with_cup("c")]);
        assert_eq!(go.finals, vec![with_cup("c")]);
    }

    #[test]
    fn pick_works_from_every_region_that_reaches_the_table() {
        let s = crate::parse_scenario("s.toml", &scen_text()).unwrap();
        let pick = s.skill("pick").unwrap();
        assert_eq!(pick.steps.len(), 2);
        let state = |at: &str, c: &str| {
            let mut v = base(at);
            v.extend(cup(c));
            st(&v)
        };
        assert_eq!(pick.initial, vec![state("a", "shelf"), state("b", "shelf")]);
        assert_eq!(pick.finals, vec![state("a", "ee"), state("b", "ee")]);
        assert_eq!(pick.steps[1].posts, vec![state("b", "ee")]);
    }

    /// Four rooms `d c` above `a b` and a branching drive from `a` to `c`.
    fn hop_text(steps: &str) -> String {
        format!(
            "{FOUR_ROOMS}[skills]\nhop = {{ primitive = \"move_base\", steps = [{steps}] }}\n[task]\ngoals = [\"p_base_c\"]\none_object_per_region = false\n"
        )
    }

    #[test]
    fn explicit_steps_default_their_initial_and_final_states() {
        let text =
            hop_text(r#""base in a -> base in b | base in d", "base in b -> base in c", "base in d -> base in c""#);
        let s = crate::parse_scenario("s.toml", &text).unwrap();
        let hop = s.skill("hop").unwrap();
        let base = |at: &str| st(&["a", "b", "c", "d"].map(|r| (format!("p_base_{r}"), r == at)));
        assert_eq!(hop.initial, vec![base("a")]);
        assert_eq!(hop.finals, vec![base("c")]);
        assert_eq!(hop.steps[0].posts.len(), 2);
    }

    #[test]
    fn an_explicit_step_between_rooms_that_do_not_touch_is_refused() {
        // `a` and `c` meet at a corner only.
        let e = crate::parse_scenario("s.toml", &hop_text(r#""base in a -> base in b | base in c""#)).unwrap_err();
        assert_eq!(e.kind, crate::ErrorKind::NotAdjacent);
        assert_eq!(
            e.to_string(),
            "s.toml:10: skills.hop: step 1 of skill `hop` moves `base` from `a` to `c`: regions `a` and `c` are not adjacent (their boxes share no face)"
        );
    }

    #[test]
    fn an_explicit_pick_goes_through_the_hand_from_where_the_arm_reaches() {
        let text = |steps: &str, initial: &str| {
            format!(
                "{CORRIDOR_WITH_DESK}[skills]\ngrab = {{ primitive = \"pick\", steps = [{steps}]{initial} }}\n[task]\ngoals = [\"p_cup_desk\"]\n"
            )
        };
        let e = crate::parse_scenario("s.toml", &text(r#""base in b, cup in shelf -> base in b, cup in desk""#, ""))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.toml:11: skills.grab: step 1 of skill `grab` moves `cup` from `shelf` to `desk`: a table object only goes into the end effector or out of it"
        );
        let e = crate::parse_scenario("s.toml", &text(r#""base in c, cup in shelf -> base in c, cup in ee""#, ""))
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "s.toml:11: skills.grab: step 1 of skill `grab` moves `cup` from `shelf` to `ee`: the arm does not reach table `shelf` from `c` (its `reach`: a, b)"
        );
        crate::parse_scenario("s.toml", &text(r#""base in b, cup in shelf -> base in b, cup in ee""#, ""))
            .expect("a pick from b");
    }
}
