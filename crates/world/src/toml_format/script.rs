//! `[simulator]` and `[[disturbances]]` of the scenario format.

use super::Ctx;
use crate::error::{ErrorKind, WorldError};
use crate::model::Scenario;
use crate::script::{Disturbance, Effect, SimSettings, Target, Trigger};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSim {
    dt: Option<f64>,
    base_speed: Option<f64>,
    arm_duration: Option<f64>,
    max_time: Option<f64>,
    seed: Option<u64>,
    ee_offset: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDisturbance {
    name: Option<String>,
    when: RawTrigger,
    /// `{ object = "region" }` or `{ object = [x, y, z] }`.
    #[serde(default, rename = "move")]
    moves: BTreeMap<String, RawTarget>,
    /// `{ input = true }`.
    #[serde(default)]
    set: BTreeMap<String, bool>,
    #[serde(default)]
    repeat: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrigger {
    skill: Option<String>,
    /// `"start"` or `"during"` (default).
    at: Option<String>,
    robot_in: Option<String>,
    condition: Option<String>,
    occurrence: Option<u32>,
    delay: Option<f64>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum RawTarget {
    Region(String),
    Pose(Vec<f64>),
}

pub(super) fn sim(file: &str, raw: RawSim) -> Result<SimSettings, WorldError> {
    let d = SimSettings::default();
    let positive = |v: Option<f64>, default: f64, name: &str| -> Result<f64, WorldError> {
        match v {
            None => Ok(default),
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(_) => Err(WorldError::new(ErrorKind::Invalid, "must be a positive number")
                .in_file(file)
                .with_entry(format!("simulator.{name}"))),
        }
    };
    Ok(SimSettings {
        dt: positive(raw.dt, d.dt, "dt")?,
        base_speed: positive(raw.base_speed, d.base_speed, "base_speed")?,
        arm_duration: positive(raw.arm_duration, d.arm_duration, "arm_duration")?,
        max_time: positive(raw.max_time, d.max_time, "max_time")?,
        seed: raw.seed.unwrap_or(d.seed),
        ee_offset: raw.ee_offset.unwrap_or(d.ee_offset),
    })
}

pub(super) fn disturbance(cx: &Ctx, scen: &Scenario, raw: Spanned<RawDisturbance>) -> Result<Disturbance, WorldError> {
    let span = raw.span();
    let raw = raw.into_inner();
    let name = raw.name.clone().unwrap_or_else(|| format!("disturbance at line {}", cx.at(span.clone(), "").line));
    let src = cx.at(span, format!("disturbances.{name}"));
    let w = raw.when;
    let at_start = match w.at.as_deref() {
        None | Some("during") => false,
        Some("start") => true,
        Some(a) => {
            return Err(WorldError::at(
                ErrorKind::Syntax,
                &src,
                format!("when.at = \"{a}\": expected \"start\" or \"during\""),
            ))
        }
    };
    if w.skill.is_none() && w.robot_in.is_none() && w.condition.is_none() {
        return Err(WorldError::at(ErrorKind::Invalid, &src, "`when` needs `skill`, `robot_in` or `condition`"));
    }
    if at_start && w.skill.is_none() {
        return Err(WorldError::at(ErrorKind::Invalid, &src, "`at = \"start\"` needs `skill`"));
    }
    if let Some(c) = &w.condition {
        check_condition(scen, c)
            .map_err(|m| WorldError::at(ErrorKind::Formula, &src, format!("when.condition `{c}`: {m}")))?;
    }
    let delay = match w.delay {
        None => 0.0,
        Some(d) if d.is_finite() && d >= 0.0 => d,
        Some(_) => return Err(WorldError::at(ErrorKind::Invalid, &src, "when.delay must be a number of seconds >= 0")),
    };
    let occurrence = w.occurrence.unwrap_or(1);
    if occurrence == 0 {
        return Err(WorldError::at(ErrorKind::Invalid, &src, "when.occurrence counts from 1"));
    }
    let mut effects: Vec<Effect> = raw
        .moves
        .into_iter()
        .map(|(object, to)| Effect::Move {
            object,
            to: match to {
                RawTarget::Region(r) => Target::Region(r),
                RawTarget::Pose(p) => Target::Pose(p),
            },
        })
        .collect();
    effects.extend(raw.set.into_iter().map(|(input, value)| Effect::Set { input, value }));
    Ok(Disturbance {
        name,
        trigger: Trigger { skill: w.skill, at_start, robot_in: w.robot_in, condition: w.condition, occurrence, delay },
        effects,
        repeat: raw.repeat,
        source: Some(src),
    })
}

fn check_condition(scen: &Scenario, formula: &str) -> Result<(), String> {
    scen.condition_spec(formula).map(|_| ())
}
