//! The report of a hand-built run of the paper's factory scenario, with its
//! three violations and their repairs, checked as XML.

use super::*;
use crate::events::{EventKind as K, NewSkillRecord, ViolatedAssumption};
use mend_world::{Aabb, Region, RegionType, Shape};

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn factory() -> Scenario {
    mend_world::load(&mend_test_support::example("factory.toml"), None).unwrap()
}

fn skill(name: &str, primitive: &str, path: &[&str], object: Option<&str>, target: Option<&str>) -> K {
    K::SkillStarted {
        skill: name.into(),
        primitive: primitive.into(),
        path: s(path),
        object: object.map(Into::into),
        target: target.map(Into::into),
    }
}

fn pose(object: &str, x: f64, y: f64, region: &str) -> K {
    K::Pose { object: object.into(), position: vec![x, y], region: Some(region.into()) }
}

fn new_skill(name: &str, primitive: &str, path: &[&str]) -> NewSkillRecord {
    NewSkillRecord {
        name: name.into(),
        skill_type: if primitive == "move_base" { "mobile" } else { "manipulation" }.into(),
        primitive: primitive.into(),
        path: s(path),
        derived_from: None,
        definition: None,
    }
}

fn violation(x: &[&str], y: &str, x_next: &[&str], line: u32, text: &str, name: &str) -> K {
    K::Violation {
        x: s(x),
        y: s(&[y]),
        x_next: s(x_next),
        violated: vec![ViolatedAssumption {
            section: "ENV_TRANS_HARD".into(),
            line: Some(line),
            text: text.into(),
            name: Some(name.into()),
        }],
        interrupted: Some(y.into()),
    }
}

/// The stages of one recovery, all at run time `t`.
fn recovery(t: f64, skills: Vec<NewSkillRecord>, repair_ms: f64, spec: &str) -> Vec<Event> {
    vec![
        Event::new(t, K::Relaxation { relaxed: s(&["relaxed"]), ms: 0.4 }),
        Event::new(t, K::Realizability { realizable: false, ms: 2.0 }),
        Event::new(t, K::Repair { new_skills: skills, ms: repair_ms }),
        Event::new(t, K::Resynthesis { ms: 30.0, nodes: 120 }),
        Event::new(
            t,
            K::RecoveryTimings {
                relax_ms: Some(0.4),
                realizability_ms: Some(2.0),
                repair_ms: Some(repair_ms),
                resynthesis_ms: Some(30.0),
                verify_ms: Some(1.5),
            },
        ),
        Event::new(t, K::SpecWritten { path: spec.into() }),
    ]
}

/// The paper's run: Violation 1 (stone t0 -> t3 as pick3 starts), 2 (the
/// cup becomes empty in x2 during move2), 3 (cone x3 -> x2 during move2).
pub(crate) fn factory_run() -> Vec<Event> {
    let start = ["p_base_x4", "p_cone_x3", "p_cup_t2", "p_block_t1", "p_stone_t0"];
    let v2_before = ["p_base_x2", "p_cone_x3", "p_cup_ee", "p_block_t0", "p_stone_t3"];
    let v3_before = ["p_base_x4", "p_cone_x3", "p_cup_ee", "p_block_t0", "p_stone_t3"];
    let mut e = vec![
        Event::new(
            0.0,
            K::RunStarted {
                scenario: "factory".into(),
                scenario_file: Some("examples/factory.toml".into()),
                spec: "factory.structuredslugsplus".into(),
                seed: 1,
                format: crate::LOG_FORMAT,
                scenario_hash: None,
            },
        ),
        Event::new(
            0.1,
            K::StepObserved { step: 1, inputs: s(&[&start[..], &["empty"]].concat()), outputs: vec![], node: Some(0) },
        ),
        Event::new(0.1, pose("base", -0.95, -0.05, "x4")),
        Event::new(
            3.1,
            K::Disturbance { name: "the user fills the cup in t2".into(), effects: s(&["set empty = false"]) },
        ),
        Event::new(3.2, skill("pick3", "pick", &[], Some("block"), Some("t1"))),
        Event::new(3.3, K::Disturbance { name: "Violation 1".into(), effects: s(&["move stone -> t3"]) }),
        Event::new(
            3.3,
            violation(
                &start,
                "pick3",
                &["p_base_x4", "p_cone_x3", "p_cup_t2", "p_block_t1", "p_stone_t3"],
                57,
                "p_stone_t0 -> p_stone_t0'",
                "Assumption 1: the uncontrollable obstacles are static",
            ),
        ),
    ];
    e.extend(recovery(3.3, vec![new_skill("place4", "place", &["block: ee -> t0"])], 160.0, "run/factory.r1.slugs"));
    e.extend([
        Event::new(3.4, skill("pick3", "pick", &[], Some("block"), Some("t1"))),
        Event::new(5.4, K::SkillFinished { skill: "pick3".into() }),
        Event::new(5.5, skill("place4", "place", &[], Some("block"), Some("t0"))),
        Event::new(7.5, K::SkillFinished { skill: "place4".into() }),
        Event::new(7.6, skill("pick1", "pick", &[], Some("cup"), Some("t2"))),
        Event::new(9.6, K::SkillFinished { skill: "pick1".into() }),
        Event::new(9.7, skill("move2", "move_base", &["x4", "x2", "x0"], None, None)),
        Event::new(11.5, pose("base", -0.4, -0.05, "x2")),
        Event::new(13.2, pose("base", 0.1, -0.05, "x2")),
        Event::new(
            13.2,
            violation(
                &v2_before,
                "move2",
                &["p_base_x2", "p_cone_x3", "p_cup_ee", "p_block_t0", "p_stone_t3", "empty"],
                61,
                "!empty & empty' -> p_cup_t4",
                "Assumption 2: the cup is emptied only in t4",
            ),
        ),
    ]);
    let v2 = vec![
        new_skill("move3", "move_base", &["base: x2 -> x1"]),
        new_skill("move4", "move_base", &["base: x1 -> x4"]),
    ];
    e.extend(recovery(13.2, v2, 10_700.0, "run/factory.r2.slugs"));
    e.extend([
        Event::new(13.3, skill("move3", "move_base", &["x2", "x1"], None, None)),
        Event::new(15.0, pose("base", 0.1, 0.44, "x1")),
        Event::new(15.0, K::SkillFinished { skill: "move3".into() }),
        Event::new(15.1, skill("move4", "move_base", &["x1", "x4"], None, None)),
        Event::new(18.5, pose("base", -0.95, 0.44, "x4")),
        Event::new(20.0, pose("base", -0.95, -0.05, "x4")),
        Event::new(20.0, K::SkillFinished { skill: "move4".into() }),
        Event::new(20.1, skill("place1", "place", &[], Some("cup"), Some("t2"))),
        Event::new(22.1, K::SkillFinished { skill: "place1".into() }),
        Event::new(25.0, skill("pick1", "pick", &[], Some("cup"), Some("t2"))),
        Event::new(27.0, K::SkillFinished { skill: "pick1".into() }),
        Event::new(27.1, skill("move2", "move_base", &["x4", "x2", "x0"], None, None)),
        Event::new(27.3, pose("cone", 0.12, -0.08, "x2")),
        Event::new(
            27.3,
            violation(
                &v3_before,
                "move2",
                &["p_base_x4", "p_cone_x2", "p_cup_ee", "p_block_t0", "p_stone_t3"],
                52,
                "p_cone_x3 -> p_cone_x3'",
                "Assumption 1: the uncontrollable obstacles are static",
            ),
        ),
    ]);
    let v3 = vec![
        new_skill("move5", "move_base", &["base: x4 -> x1 -> x0"]),
        new_skill("move6", "move_base", &["base: x0 -> x3"]),
        new_skill("move7", "move_base", &["base: x3 -> x4"]),
    ];
    e.extend(recovery(27.3, v3, 95_000.0, "run/factory.r3.slugs"));
    e.extend([
        Event::new(27.4, skill("move5", "move_base", &["x4", "x1", "x0"], None, None)),
        Event::new(29.0, pose("base", -0.95, 0.44, "x4")),
        Event::new(31.0, pose("base", 0.1, 0.44, "x1")),
        Event::new(33.0, pose("base", 1.1, 0.2, "x0")),
        Event::new(33.0, K::SkillFinished { skill: "move5".into() }),
        Event::new(33.1, skill("place2", "place", &[], Some("cup"), Some("t4"))),
        Event::new(35.1, K::SkillFinished { skill: "place2".into() }),
        Event::new(
            35.2,
            K::StepObserved {
                step: 351,
                inputs: s(&["p_base_x0", "p_cone_x2", "p_cup_t4", "p_block_t0", "p_stone_t3"]),
                outputs: vec![],
                node: Some(40),
            },
        ),
        Event::new(40.0, K::RunFinished { status: "ok".into(), cycles: 1 }),
    ]);
    e
}

/// The page as XML (it declares `<!DOCTYPE html>`, a DTD to roxmltree).
fn xml(html: &str) -> Result<roxmltree::Document<'_>, roxmltree::Error> {
    let opts = roxmltree::ParsingOptions { allow_dtd: true, ..roxmltree::ParsingOptions::default() };
    roxmltree::Document::parse_with_options(html, opts)
}

fn has_class(n: &roxmltree::Node, class: &str) -> bool {
    n.attribute("class").is_some_and(|c| c.split(' ').any(|w| w == class))
}

fn text_of(n: roxmltree::Node) -> String {
    n.descendants().filter(|d| d.is_text()).filter_map(|d| d.text()).collect()
}

fn badge_number(n: roxmltree::Node) -> String {
    n.children().find(|c| c.has_tag_name("text")).map(text_of).unwrap_or_default()
}

#[test]
fn the_factory_report_shows_workspace_arrows_timeline_and_timings() {
    let scen = factory();
    let html = render_report(&scen, &factory_run());
    let doc = xml(&html).unwrap_or_else(|e| panic!("not well-formed: {e}"));
    let svg = |class: &str| {
        doc.descendants()
            .find(|n| n.has_tag_name("svg") && has_class(n, class))
            .unwrap_or_else(|| panic!("no <svg class={class}>"))
    };
    let ws = svg("workspace");

    // Every region of the scenario with a box, as a rectangle and a label.
    let rects: Vec<_> = ws
        .descendants()
        .filter(|n| n.has_tag_name("rect") && (has_class(n, "floor") || has_class(n, "table")))
        .collect();
    let boxed: Vec<_> = scen.regions.iter().filter(|r| r.aabb().is_some()).collect();
    assert_eq!(rects.len(), boxed.len());
    assert_eq!(rects.iter().filter(|n| has_class(n, "table")).count(), 5);
    let labels: Vec<String> = ws.descendants().filter(|n| has_class(n, "region-label")).map(text_of).collect();
    for r in &boxed {
        assert!(labels.contains(&r.name), "{} missing from {labels:?}", r.name);
    }

    // Violations 1 and 3 move an obstacle (red dashed arrows); Violation 2
    // changes `empty` (a red dashed ring at the robot), numbered 1..3.
    let vio = ws.descendants().find(|n| has_class(n, "violations")).unwrap();
    let lines: Vec<_> = vio.descendants().filter(|n| n.has_tag_name("line") && has_class(n, "violation")).collect();
    assert_eq!(lines.len(), 2);
    assert!(lines.iter().all(|l| l.attribute("marker-end") == Some("url(#arrow-red)")));
    assert_eq!(vio.descendants().filter(|n| n.has_tag_name("circle") && has_class(n, "violation")).count(), 1);
    let red: Vec<String> = vio.descendants().filter(|n| has_class(n, "badge-red")).map(badge_number).collect();
    assert_eq!(red, ["1", "2", "3"]);
    assert!(text_of(lines[0]).contains("stone: t0 -> t3"), "{}", text_of(lines[0]));
    assert!(text_of(lines[1]).contains("cone: x3 -> x2"));

    // Six new skills as blue arrows, numbered 1..6, along region centres:
    // move5 goes x4 -> x1 -> x0 (three points).
    let blue = ws.descendants().find(|n| has_class(n, "new-skills")).unwrap();
    let arrows: Vec<_> = blue.descendants().filter(|n| n.has_tag_name("polyline")).collect();
    assert_eq!(arrows.len(), 6);
    let move5 = arrows.iter().find(|a| text_of(**a).contains("move5")).unwrap();
    assert_eq!(move5.attribute("points").map(|p| p.split(' ').count()), Some(3));
    let numbers: Vec<String> = blue.descendants().filter(|n| has_class(n, "badge-blue")).map(badge_number).collect();
    assert_eq!(numbers, ["1", "2", "3", "4", "5", "6"]);

    // The robot's path through its pose samples, and every object drawn.
    let path = ws.descendants().find(|n| has_class(n, "robot-path")).unwrap();
    assert!(path.attribute("points").unwrap().split(' ').count() >= 8);
    let objects: Vec<String> = ws.descendants().filter(|n| has_class(n, "object-label")).map(text_of).collect();
    assert_eq!(objects, ["base", "cup", "block", "stone", "cone"]);
    // Where the last observed state puts them: the cup on t4, the stone on t3.
    let at = |object: &str| {
        let g = ws.descendants().find(|n| has_class(n, "object") && text_of(*n).starts_with(object)).unwrap();
        let c = g.children().find(|c| c.has_tag_name("circle")).unwrap();
        (c.attribute("cx").unwrap().parse::<f64>().unwrap(), c.attribute("cy").unwrap().parse::<f64>().unwrap())
    };
    let inside = |p: (f64, f64), region: &str| {
        let r = rects.iter().find(|r| text_of(**r).starts_with(&format!("{region} "))).unwrap();
        let num = |a: &str| r.attribute(a).unwrap().parse::<f64>().unwrap();
        p.0 >= num("x") && p.0 <= num("x") + num("width") && p.1 >= num("y") && p.1 <= num("y") + num("height")
    };
    assert!(inside(at("cup"), "t4"), "cup at {:?}", at("cup"));
    assert!(inside(at("stone"), "t3"));
    assert!(inside(at("block"), "t0"));

    // The timeline: 12 skill bars, the interrupted ones marked failed.
    let tl = svg("timeline");
    let bars: Vec<_> = tl.descendants().filter(|n| has_class(n, "skill")).collect();
    assert_eq!(bars.len(), 12);
    assert_eq!(bars.iter().filter(|n| has_class(n, "failed")).count(), 3);
    assert_eq!(tl.descendants().filter(|n| has_class(n, "recovery")).count(), 3);
    assert_eq!(tl.descendants().filter(|n| has_class(n, "disturbance")).count(), 2);

    // The stage-times table: one row per recovery.
    let table = doc.descendants().find(|n| n.has_tag_name("table") && has_class(n, "recoveries")).unwrap();
    let rows: Vec<_> = table.descendants().filter(|n| n.has_tag_name("tr")).collect();
    assert_eq!(rows.len(), 4, "header and three recoveries");
    let row3: Vec<String> = rows[3].children().filter(|n| n.has_tag_name("td")).map(text_of).collect();
    assert_eq!(row3[0], "3");
    assert_eq!(row3[5], "95.0 s", "repair time: {row3:?}");
    assert!(row3[9].contains("move5, move6, move7"), "{row3:?}");

    // Self-contained.
    for bad in ["http:", "https:", "src=", "href=", "<script", "<link", "@import", "url(http"] {
        assert!(!html.contains(bad), "{bad}");
    }
}

#[test]
fn user_text_is_escaped() {
    let mut events = factory_run();
    events.insert(
        3,
        Event::new(
            1.0,
            K::Disturbance { name: "<script>alert('x')</script> & \"q\"".into(), effects: s(&["a < b", "\u{1}"]) },
        ),
    );
    if let K::Violation { violated, .. } = &mut events[7].kind {
        violated[0].text = "a -> <b>'".into();
    }
    let html = render_report(&factory(), &events);
    xml(&html).unwrap();
    assert!(!html.contains("<script"));
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;q&quot;"));
    assert!(html.contains("a -&gt; &lt;b&gt;&#39;"));
}

#[test]
fn one_dimensional_workspaces_and_empty_logs_still_render() {
    let mut scen = Scenario::new("corridor");
    for (name, lo, hi) in [("a", 0.0, 1.0), ("b", 1.0, 2.0)] {
        scen.regions.push(Region {
            name: name.into(),
            kind: RegionType::Mobile,
            shape: Shape::Box(Aabb::new(vec![(lo, hi)]).unwrap()),
            reach: vec![],
            source: None,
        });
    }
    let events = vec![
        Event::new(0.0, K::Pose { object: "robot".into(), position: vec![0.5], region: None }),
        Event::new(1.0, K::Pose { object: "robot".into(), position: vec![1.5], region: None }),
    ];
    for ev in [events, vec![]] {
        let html = render_report(&scen, &ev);
        let doc = xml(&html).unwrap();
        let rects = doc.descendants().filter(|n| has_class(n, "floor")).count();
        assert_eq!(rects, 2);
        assert!(html.contains("no run_finished event"));
        assert!(html.contains("No violation"));
    }
}

/// `tests/data/run/factory.jsonl` (which `mend replay` is tested on) is this
/// run; `MEND_BLESS=1` rewrites it after a change of the run above.
#[test]
fn the_logged_factory_run_is_the_hand_built_one() {
    let path = &mend_test_support::data("run/factory.jsonl");
    if std::env::var_os("MEND_BLESS").is_some() {
        let mut log = crate::EventLog::create(path).unwrap();
        for e in factory_run() {
            log.write(&e).unwrap();
        }
    }
    let got = crate::read_log(path).unwrap();
    assert_eq!(got.events, factory_run());
    assert_eq!(got.truncated, None);
}

#[test]
fn a_recovery_cut_off_by_a_crash_and_done_again_is_reported_once() {
    let run = factory_run();
    let first = run.iter().position(|e| matches!(e.kind, K::Violation { .. })).unwrap();
    let resumed = Event::new(run[first].t, K::Resumed { step: 2, recoveries: 0, cycles: 0, spec: None });
    let events = [&run[..=first], &[resumed], &run[first..]].concat();
    let whole = model::Model::new(&factory(), &run);
    let model = model::Model::new(&factory(), &events);
    assert_eq!(model.recoveries.len(), whole.recoveries.len());
    assert_eq!(model.violations.len(), whole.violations.len());
    assert_eq!(model.recoveries[0].new_skills, whole.recoveries[0].new_skills);
}
