//! The wire types of the JSON-lines protocol (described in the parent
//! module): the commands mend sends and the replies and readings it
//! accepts, as serde types, and the spelling-out of a skill as an
//! `execute` command.

use mend_sim::Action;
use mend_world::{Poses, Skill, State};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// A command as sent: its fields, then the `id` a reply may echo so that
/// it can be matched to its command (`{"cmd": "read", "id": 7}`).
#[derive(Serialize)]
pub(super) struct Numbered<'a, 'b> {
    #[serde(flatten)]
    pub(super) command: &'b Command<'a>,
    pub(super) id: u64,
}

/// A command, serialized with its `cmd` tag first.
#[derive(Serialize)]
#[serde(tag = "cmd", rename_all = "snake_case")]
pub(super) enum Command<'a> {
    Read,
    Execute {
        skill: &'a str,
        primitive: &'static str,
        #[serde(skip_serializing_if = "Option::is_none")]
        regions: Option<Vec<String>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        object: Option<String>,
        #[serde(skip_serializing_if = "Option::is_none")]
        from: Option<String>,
        #[serde(skip_serializing_if = "Option::is_none")]
        on: Option<String>,
        definition: Definition<'a>,
    },
    Stop,
    Feasible {
        object: &'a str,
        from: &'a str,
        to: &'a str,
        pre: Vec<&'a str>,
        post: Vec<&'a str>,
    },
    Bye {
        status: &'a str,
    },
}

#[derive(Serialize)]
pub(super) struct Definition<'a> {
    pub(super) initial: Vec<Vec<&'a str>>,
    pub(super) steps: Vec<StepDef<'a>>,
    pub(super) finals: Vec<Vec<&'a str>>,
}

#[derive(Serialize)]
pub(super) struct StepDef<'a> {
    pub(super) pre: Vec<&'a str>,
    pub(super) posts: Vec<Vec<&'a str>>,
}

pub(super) fn execute_command<'a>(skill: &'a Skill, action: &Action) -> Command<'a> {
    let (mut regions, mut object, mut from, mut on) = (None, None, None, None);
    match action {
        Action::Drive { regions: r } => regions = Some(r.clone()),
        Action::Pick { object: o, from: f } => (object, from) = (Some(o.clone()), Some(f.clone())),
        Action::Place { object: o, on: t } => (object, on) = (Some(o.clone()), Some(t.clone())),
    }
    Command::Execute {
        skill: &skill.name,
        // What this execution does: one leg of a skill that picks and
        // then places is a place.
        primitive: action.primitive().name(),
        regions,
        object,
        from,
        on,
        definition: Definition {
            initial: skill.initial.iter().map(true_props).collect(),
            steps: skill
                .steps
                .iter()
                .map(|s| StepDef { pre: true_props(&s.pre), posts: s.posts.iter().map(true_props).collect() })
                .collect(),
            finals: skill.finals.iter().map(true_props).collect(),
        },
    }
}

pub(super) fn true_props(s: &State) -> Vec<&str> {
    s.0.iter().filter(|(_, v)| **v).map(|(k, _)| k.as_str()).collect()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Ack {
    pub(super) ok: bool,
    #[serde(default)]
    pub(super) error: Option<String>,
}

/// The answer to `feasible`: `{"ok": false, ...}` from a robot that does
/// not implement the query means it cannot tell.
pub(super) fn feasible_reply(value: &Value) -> Result<Option<bool>, String> {
    if let Some(answer) = value.get("feasible") {
        if let Some(extra) = value.as_object().and_then(|o| o.keys().find(|k| *k != "feasible")) {
            return Err(format!("unknown field `{extra}`"));
        }
        return Option::<bool>::deserialize(answer).map_err(|e| format!("`feasible`: {e}"));
    }
    if value.get("ok").is_some() {
        let _: Ack = parse(value)?;
        return Ok(None);
    }
    Err("no field `feasible`".into())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ReadingMsg {
    pub(super) time: f64,
    #[serde(default)]
    pub(super) poses: Option<Poses>,
    #[serde(default)]
    pub(super) inputs: Option<Vec<String>>,
    pub(super) skill: SkillReport,
    #[serde(default)]
    pub(super) events: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct SkillReport {
    #[serde(default)]
    pub(super) name: Option<String>,
    pub(super) status: Reported,
    #[serde(default)]
    pub(super) reason: Option<String>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(super) enum Reported {
    Idle,
    Running,
    Finished,
    Failed,
}

impl Reported {
    pub(super) fn name(self) -> &'static str {
        match self {
            Reported::Idle => "idle",
            Reported::Running => "running",
            Reported::Finished => "finished",
            Reported::Failed => "failed",
        }
    }
}

/// What kind of reply a line is, from its fields alone (`None` for a line
/// that is none of them, which the parser of the expected reply reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ReplyKind {
    Reading,
    Feasible,
    Ack { ok: bool },
}

impl ReplyKind {
    pub(super) fn of(value: &Value) -> Option<ReplyKind> {
        let object = value.as_object()?;
        if object.contains_key("time") {
            Some(ReplyKind::Reading)
        } else if object.contains_key("feasible") {
            Some(ReplyKind::Feasible)
        } else {
            object.get("ok").and_then(Value::as_bool).map(|ok| ReplyKind::Ack { ok })
        }
    }

    pub(super) fn name(self) -> &'static str {
        match self {
            ReplyKind::Reading => "a reading",
            ReplyKind::Feasible => "a feasibility answer",
            ReplyKind::Ack { ok: true } => "an {\"ok\": true}",
            ReplyKind::Ack { ok: false } => "an {\"ok\": false}",
        }
    }
}

/// What a command's reply may be: `{"ok": false, ...}` answers every
/// command (a robot that cannot read, or does not implement `feasible`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Expect {
    Reading,
    Feasible,
    Ack,
}

impl Expect {
    /// Whether a line of `kind` can answer the command; a line of another
    /// kind is a late or repeated reply to an earlier one.
    pub(super) fn fits(self, kind: Option<ReplyKind>) -> bool {
        match (self, kind) {
            (_, None) | (_, Some(ReplyKind::Ack { ok: false })) => true,
            (Expect::Reading, Some(k)) => k == ReplyKind::Reading,
            (Expect::Feasible, Some(k)) => k == ReplyKind::Feasible,
            (Expect::Ack, Some(k)) => matches!(k, ReplyKind::Ack { .. }),
        }
    }
}

pub(super) fn parse<T: serde::de::DeserializeOwned>(value: &Value) -> Result<T, String> {
    T::deserialize(value).map_err(|e| e.to_string())
}
