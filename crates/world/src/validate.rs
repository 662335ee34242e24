//! Consistency checks of a scenario, shared by every way in (TOML, env_repair
//! import, code): names resolve, types match, skills are well formed and
//! every object starts in exactly one place.

use crate::error::{names_list, ErrorKind, SourceRef, WorldError};
use crate::grounding::locate_object;
use crate::model::{InputState, Placement, RegionType, Scenario, Skill, State};
use crate::script::{Effect, Target};
use std::collections::{HashMap, HashSet};

impl Scenario {
    /// Checks the scenario; the first problem is returned, located in its file.
    pub fn validate(&self) -> Result<(), WorldError> {
        self.check_names()?;
        self.check_regions()?;
        self.check_objects()?;
        for s in &self.skills {
            self.check_skill(s)?;
        }
        for name in &self.task.initially_active {
            if self.skill(name).is_none() {
                return Err(WorldError::new(
                    ErrorKind::UnknownName,
                    format!("initially active skill `{name}` is not defined"),
                ));
            }
        }
        self.check_disturbances()?;
        if self.objects.iter().all(|o| o.initial.is_some()) {
            self.initial_state()?;
        }
        Ok(())
    }

    /// The input state the scenario starts in: every object's initial
    /// placement (poses grounded through the boxes) and the user inputs'
    /// initial values.
    pub fn initial_state(&self) -> Result<InputState, WorldError> {
        let mut state = InputState::new();
        let mut occupant: HashMap<String, &str> = HashMap::new();
        for o in &self.objects {
            let src = o.source.as_ref();
            let location = match &o.initial {
                None => {
                    return Err(WorldError::maybe_at(
                        ErrorKind::Invalid,
                        src,
                        format!("object `{}` has no initial location or pose", o.name),
                    ))
                }
                Some(Placement::Location(l)) => {
                    if !o.locations.contains(l) {
                        return Err(WorldError::maybe_at(
                            ErrorKind::UnknownRegion,
                            src,
                            format!(
                                "object `{}` starts in `{l}`, which is not one of its locations ({})",
                                o.name,
                                names_list(&o.locations)
                            ),
                        ));
                    }
                    l.clone()
                }
                Some(Placement::Pose(p)) => locate_object(self, o, p, None).map_err(|e| {
                    let kind = match e {
                        crate::grounding::GroundingProblem::Ambiguous { .. } => ErrorKind::TwoPlaces,
                        _ => ErrorKind::Invalid,
                    };
                    WorldError::maybe_at(kind, src, format!("initial pose: {e}"))
                })?,
            };
            if self.task.one_object_per_region {
                if let Some(other) = occupant.insert(location.clone(), &o.name) {
                    return Err(WorldError::maybe_at(
                        ErrorKind::TwoPlaces,
                        src,
                        format!(
                            "objects `{other}` and `{}` both start in `{location}`, but a region holds one object at a time",
                            o.name
                        ),
                    ));
                }
            }
            state.set(o.prop(&location), true);
        }
        for u in &self.user_inputs {
            state.set(u.name.clone(), u.initial);
        }
        Ok(state)
    }

    /// Names are valid and distinct. The loaders check them before reading
    /// skills and disturbances, which are read against the propositions
    /// the names make: a bad region name was blamed on the first
    /// disturbance condition that used the propositions.
    pub(crate) fn check_names(&self) -> Result<(), WorldError> {
        let mut seen: HashMap<String, &'static str> = HashMap::new();
        let mut claim = |name: &str, what: &'static str, src: Option<&SourceRef>| -> Result<(), WorldError> {
            if !is_identifier(name) {
                return Err(WorldError::maybe_at(
                    ErrorKind::Invalid,
                    src,
                    format!("`{name}` is not a valid name: use letters, digits and `_`, starting with a letter"),
                ));
            }
            match seen.insert(name.to_string(), what) {
                Some(prev) => Err(WorldError::maybe_at(
                    ErrorKind::Duplicate,
                    src,
                    format!("`{name}` names both a {prev} and a {what}"),
                )),
                None => Ok(()),
            }
        };
        // Regions are not spec variables, so they only need to be valid and distinct.
        let mut regions = HashSet::new();
        for r in &self.regions {
            if !is_identifier(&r.name) {
                return Err(WorldError::maybe_at(
                    ErrorKind::Invalid,
                    r.source.as_ref(),
                    format!("`{}` is not a valid region name: use letters, digits and `_`", r.name),
                ));
            }
            if !regions.insert(&r.name) {
                return Err(WorldError::maybe_at(
                    ErrorKind::Duplicate,
                    r.source.as_ref(),
                    format!("region `{}` is declared twice", r.name),
                ));
            }
        }
        for o in &self.objects {
            claim(&o.name, "object", o.source.as_ref())?;
        }
        // Propositions, user inputs and skills share the spec's namespace.
        for o in &self.objects {
            for l in &o.locations {
                claim(&o.prop(l), "proposition", o.source.as_ref())?;
            }
        }
        for u in &self.user_inputs {
            claim(&u.name, "user input", u.source.as_ref())?;
        }
        for s in &self.skills {
            claim(&s.name, "skill", s.source.as_ref())?;
        }
        Ok(())
    }

    fn check_regions(&self) -> Result<(), WorldError> {
        for r in &self.regions {
            for f in &r.reach {
                match self.region(f) {
                    None => {
                        return Err(WorldError::maybe_at(
                            ErrorKind::UnknownRegion,
                            r.source.as_ref(),
                            format!("`reach` names region `{f}`, which is not defined"),
                        ))
                    }
                    Some(fr) if fr.kind != RegionType::Mobile || fr.is_end_effector() => {
                        return Err(WorldError::maybe_at(
                            ErrorKind::WrongType,
                            r.source.as_ref(),
                            format!("`reach` names `{f}`, which is not a floor region"),
                        ))
                    }
                    _ => {}
                }
            }
        }
        for (i, a) in self.regions.iter().enumerate() {
            for b in &self.regions[i + 1..] {
                let (Some(ba), Some(bb)) = (a.aabb(), b.aabb()) else { continue };
                if ba.same_as(bb) {
                    return Err(WorldError::maybe_at(
                        ErrorKind::Duplicate,
                        b.source.as_ref(),
                        format!(
                            "region `{}` has the same box as region `{}`: a pose could not tell them apart",
                            b.name, a.name
                        ),
                    ));
                }
                if a.kind == b.kind && ba.overlaps(bb) {
                    return Err(WorldError::maybe_at(
                        ErrorKind::Invalid,
                        b.source.as_ref(),
                        format!(
                            "region `{}` overlaps region `{}`: a pose in both could not be grounded",
                            b.name, a.name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_objects(&self) -> Result<(), WorldError> {
        for o in &self.objects {
            for l in &o.locations {
                let Some(r) = self.region(l) else {
                    return Err(WorldError::maybe_at(
                        ErrorKind::UnknownRegion,
                        o.source.as_ref(),
                        format!("object `{}` has location `{l}`, which is not a region", o.name),
                    ));
                };
                if r.kind != o.kind {
                    return Err(WorldError::maybe_at(
                        ErrorKind::WrongType,
                        o.source.as_ref(),
                        format!("object `{}` is {}, but region `{l}` is {}", o.name, o.kind.name(), r.kind.name()),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_state(&self, skill: &Skill, state: &State, what: &str) -> Result<(), WorldError> {
        let src = skill.source.as_ref();
        if state.0.is_empty() {
            return Err(WorldError::maybe_at(ErrorKind::Invalid, src, format!("{what} is empty")));
        }
        let mut at: HashMap<&str, Vec<&str>> = HashMap::new();
        for (p, v) in &state.0 {
            let Some((o, l)) = self.locate(p) else {
                let why = if self.user_input(p).is_some() {
                    "a user input (skills are over controllable inputs)"
                } else {
                    "not an input"
                };
                return Err(WorldError::maybe_at(ErrorKind::UnknownName, src, format!("{what}: `{p}` is {why}")));
            };
            if !o.controllable() {
                return Err(WorldError::maybe_at(
                    ErrorKind::Invalid,
                    src,
                    format!("{what}: `{p}` is about uncontrollable object `{}`", o.name),
                ));
            }
            if *v {
                at.entry(&o.name).or_default().push(l);
            }
        }
        for (o, ls) in at {
            if ls.len() > 1 {
                return Err(WorldError::maybe_at(
                    ErrorKind::TwoPlaces,
                    src,
                    format!("{what} puts object `{o}` in two places at once: {}", ls.join(" and ")),
                ));
            }
        }
        Ok(())
    }

    fn check_skill(&self, s: &Skill) -> Result<(), WorldError> {
        let src = s.source.as_ref();
        let err = |m: String| Err(WorldError::maybe_at(ErrorKind::Invalid, src, m));
        if s.steps.is_empty() {
            return err(format!("skill `{}` has no steps", s.name));
        }
        if s.initial.is_empty() {
            return err(format!("skill `{}` has no initial precondition", s.name));
        }
        if s.finals.is_empty() {
            return err(format!("skill `{}` has no final postcondition", s.name));
        }
        for (i, st) in s.steps.iter().enumerate() {
            self.check_state(s, &st.pre, &format!("step {} precondition", i + 1))?;
            if st.posts.is_empty() {
                return err(format!("step {} of skill `{}` has no postcondition", i + 1, s.name));
            }
            for post in &st.posts {
                self.check_state(s, post, &format!("step {} postcondition", i + 1))?;
                self.check_move(s, i, &st.pre, post)?;
                if !s.is_pre(post) && !s.is_final(post) {
                    return err(format!(
                        "step {} of skill `{}` ends in {post}, which is neither a step's precondition nor a final postcondition",
                        i + 1,
                        s.name
                    ));
                }
            }
        }
        for init in &s.initial {
            self.check_state(s, init, "initial precondition")?;
            if !s.is_pre(init) {
                return err(format!("initial precondition {init} of skill `{}` starts no step", s.name));
            }
        }
        for f in &s.finals {
            self.check_state(s, f, "final postcondition")?;
        }
        Ok(())
    }

    /// A step moves each object only where the workspace lets it go in one
    /// step (an explicit `steps` entry between rooms that do not touch was
    /// accepted and failed at run time).
    fn check_move(&self, s: &Skill, i: usize, pre: &State, post: &State) -> Result<(), WorldError> {
        let base_at = self.robot().and_then(|b| pre.location_of(b));
        for o in self.objects.iter().filter(|o| o.controllable()) {
            let (Some(from), Some(to)) = (pre.location_of(o), post.location_of(o)) else { continue };
            if from == to {
                continue;
            }
            if let Err(why) = self.move_allowed(o, from, to, base_at) {
                let kind = match why {
                    crate::moves::MoveProblem::NotAdjacent(..) => ErrorKind::NotAdjacent,
                    // A table without `reach` (env_repair's have none) says nothing about it.
                    crate::moves::MoveProblem::OutOfReach(t, _) if t.reach.is_empty() => continue,
                    _ => ErrorKind::Invalid,
                };
                return Err(WorldError::maybe_at(
                    kind,
                    s.source.as_ref(),
                    format!("step {} of skill `{}` moves `{}` from `{from}` to `{to}`: {why}", i + 1, s.name, o.name),
                ));
            }
        }
        Ok(())
    }

    fn check_disturbances(&self) -> Result<(), WorldError> {
        for d in &self.disturbances {
            let src = d.source.as_ref();
            let unknown = |kind: ErrorKind, m: String| Err(WorldError::maybe_at(kind, src, m));
            if let Some(s) = &d.trigger.skill {
                if self.skill(s).is_none() {
                    return unknown(ErrorKind::UnknownName, format!("skill `{s}` is not defined"));
                }
            }
            if let Some(r) = &d.trigger.robot_in {
                if self.region(r).is_none() {
                    return unknown(ErrorKind::UnknownRegion, format!("region `{r}` is not defined"));
                }
                if self.robot().is_none_or(|o| !o.locations.contains(r)) {
                    return unknown(ErrorKind::WrongType, format!("the robot base cannot be in `{r}`"));
                }
            }
            if d.effects.is_empty() {
                return unknown(ErrorKind::Invalid, "a disturbance needs `move` or `set`".into());
            }
            for e in &d.effects {
                match e {
                    Effect::Move { object, to } => {
                        let Some(o) = self.object(object) else {
                            return unknown(ErrorKind::UnknownObject, format!("object `{object}` is not defined"));
                        };
                        if let Target::Region(r) = to {
                            if self.region(r).is_none() {
                                return unknown(ErrorKind::UnknownRegion, format!("region `{r}` is not defined"));
                            }
                            if !o.locations.contains(r) {
                                return unknown(
                                    ErrorKind::WrongType,
                                    format!(
                                        "object `{object}` cannot be in `{r}` (its locations: {})",
                                        names_list(&o.locations)
                                    ),
                                );
                            }
                        }
                    }
                    Effect::Set { input, .. } => {
                        if self.user_input(input).is_none() {
                            return unknown(ErrorKind::UnknownName, format!("`{input}` is not a user input"));
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

/// Names that are valid spec variables and cannot be mistaken for
/// operators or constants.
pub(crate) fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(s, "TRUE" | "FALSE" | "next")
}

#[cfg(test)]
mod tests {
    use super::is_identifier;

    #[test]
    fn identifiers_are_plain_words() {
        assert!(is_identifier("p_cup_t2"));
        assert!(!is_identifier("2x"));
        assert!(!is_identifier("a-b"));
        assert!(!is_identifier("TRUE"));
        assert!(!is_identifier(""));
    }
}
