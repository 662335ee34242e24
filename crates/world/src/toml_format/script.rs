//! `[simulator]` and `[[disturbances]]` of the scenario format.

use super::Ctx;
use crate::error::{ErrorKind, SourceRef, WorldError};
use crate::model::Scenario;
use crate::script::{Disturbance, Effect, SimSettings, Target, Trigger};
use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSim {
    dt: Option<Spanned<f64>>,
    base_speed: Option<Spanned<f64>>,
    arm_duration: Option<Spanned<f64>>,
    max_time: Option<Spanned<f64>>,
    seed: Option<u64>,
    ee_offset: Option<Spanned<Vec<f64>>>,
}

/// The ranges the simulator's settings must lie in: outside them a run
/// never ends (`dt = 1e-320` took forever while the log grew 2 MB/s) or
/// means nothing.
const SIM_RANGES: [(&str, f64, f64); 4] =
    [("dt", 1e-3, 10.0), ("base_speed", 1e-6, 100.0), ("arm_duration", 1e-6, 3600.0), ("max_time", 1e-3, 1e7)];

/// Most steps a run may take (`max_time / dt`).
const MAX_STEPS: f64 = 1e7;

/// Longest delay of a disturbance, seconds: the longest run (`max_time`).
const MAX_DELAY: f64 = 1e7;

/// Largest coordinate of a pose or an offset, metres.
pub(super) const MAX_COORDINATE: f64 = 1e6;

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

pub(super) fn sim(cx: &Ctx, raw: RawSim) -> Result<SimSettings, WorldError> {
    let d = SimSettings::default();
    let value = |v: Option<Spanned<f64>>, default: f64, name: &str| -> Result<f64, WorldError> {
        let Some(v) = v else { return Ok(default) };
        let (_, lo, hi) = SIM_RANGES.iter().find(|(n, ..)| *n == name).copied().unwrap_or((name, 0.0, f64::MAX));
        let span = v.span();
        let x = v.into_inner();
        if x.is_finite() && (lo..=hi).contains(&x) {
            return Ok(x);
        }
        let msg = format!("simulator.{name} = {x}: expected a number from {lo} to {hi}");
        Err(WorldError::at(ErrorKind::Invalid, &cx.at(span, format!("simulator.{name}")), msg))
    };
    let max_time_span = raw.max_time.as_ref().map(|m| m.span());
    let s = SimSettings {
        dt: value(raw.dt, d.dt, "dt")?,
        base_speed: value(raw.base_speed, d.base_speed, "base_speed")?,
        arm_duration: value(raw.arm_duration, d.arm_duration, "arm_duration")?,
        max_time: value(raw.max_time, d.max_time, "max_time")?,
        seed: raw.seed.unwrap_or(d.seed),
        ee_offset: match raw.ee_offset {
            None => d.ee_offset,
            Some(o) => {
                let src = cx.at(o.span(), "simulator.ee_offset");
                coordinates(&src, "simulator.ee_offset", o.into_inner())?
            }
        },
    };
    if s.max_time / s.dt > MAX_STEPS {
        let msg = format!("max_time / dt = {:e} steps: at most {MAX_STEPS:e}", s.max_time / s.dt);
        let src = cx.at(max_time_span.unwrap_or(0..0), "simulator.max_time");
        return Err(WorldError::at(ErrorKind::Invalid, &src, msg));
    }
    Ok(s)
}

/// A pose or an offset: finite coordinates no larger than
/// [`MAX_COORDINATE`] (a NaN pose was accepted and failed only at run time).
pub(super) fn coordinates(src: &SourceRef, entry: &str, xs: Vec<f64>) -> Result<Vec<f64>, WorldError> {
    if xs.iter().all(|x| x.is_finite() && x.abs() <= MAX_COORDINATE) {
        return Ok(xs);
    }
    let msg =
        format!("{entry} = {xs:?}: every coordinate must be a finite number of metres (at most {MAX_COORDINATE:e})");
    Err(WorldError::at(ErrorKind::Invalid, src, msg))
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
        check_condition(scen, c).map_err(|m| {
            WorldError::at(ErrorKind::Formula, &src, format!("when.condition `{}`: {m}", crate::error::quoted(c, 0, 0)))
        })?;
    }
    let delay = match w.delay {
        None => 0.0,
        Some(d) if d.is_finite() && (0.0..=MAX_DELAY).contains(&d) => d,
        Some(d) => {
            let shown = if d.abs() > MAX_DELAY { format!("{d:e}") } else { d.to_string() };
            let msg = format!("when.delay = {shown}: expected a number of seconds from 0 to {MAX_DELAY:e}");
            return Err(WorldError::at(ErrorKind::Invalid, &src, msg));
        }
    };
    let occurrence = w.occurrence.unwrap_or(1);
    if occurrence == 0 {
        return Err(WorldError::at(ErrorKind::Invalid, &src, "when.occurrence counts from 1"));
    }
    let mut effects = Vec::with_capacity(raw.moves.len() + raw.set.len());
    for (object, to) in raw.moves {
        let to = match to {
            RawTarget::Region(r) => Target::Region(r),
            RawTarget::Pose(p) => Target::Pose(coordinates(&src, &format!("move.{object}"), p)?),
        };
        effects.push(Effect::Move { object, to });
    }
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
