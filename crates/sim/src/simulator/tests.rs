use super::disturbing::remaining;
use super::*;
use mend_test_support::scenarios::CORRIDOR_WITH_DESK;

/// The corridor with a desk, a drive along it and both arm motions.
fn scen_text() -> String {
    format!(
        r#"{CORRIDOR_WITH_DESK}[skills]
go = "a -> b -> c"
pick = "pick cup from shelf"
place = "place cup on desk"
[task]
goals = ["p_cup_desk"]
[simulator]
dt = 0.1
base_speed = 1.0
arm_duration = 1.0
ee_offset = [0.0, 0.0, 1.0]
"#
    )
}

fn sim() -> Simulator {
    let s = mend_world::parse_scenario("s.toml", &scen_text()).unwrap();
    Simulator::new(&s, SimOptions::default()).unwrap()
}

fn kinds(events: &[SimEvent]) -> Vec<&SimEventKind> {
    events.iter().map(|e| &e.kind).collect()
}

#[test]
fn a_drive_enters_each_region_and_finishes_at_the_last_centre() {
    let mut sim = sim();
    let skill = sim.scenario().skill("go").unwrap().clone();
    sim.start_skill(&skill).unwrap();
    let events = sim.run_while_busy(1000);
    let entered: Vec<&str> = events
        .iter()
        .filter_map(|e| match &e.kind {
            SimEventKind::BaseEntered { region } => Some(region.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(entered, ["b", "c"]);
    assert_eq!(sim.skill_state(), &SkillState::Finished { skill: "go".into() });
    let q = sim.base_point().unwrap();
    assert!((q[0] - 2.5).abs() < 1e-9 && (q[1] - 0.5).abs() < 1e-9, "{q:?}");
    // 2 m at 1 m/s in steps of 0.1 s.
    let t = sim.time();
    assert!((t - 2.0).abs() < 0.15, "{t}");
}

#[test]
fn the_base_never_rests_on_a_face() {
    let mut sim = sim();
    sim.start("go", Action::Drive { regions: vec!["a".into(), "b".into()] }).unwrap();
    while sim.is_running() {
        sim.step();
        assert_eq!(sim.scene.base_regions().len(), 1, "at {:?}", sim.base_point());
    }
}

#[test]
fn pick_then_place_moves_the_cup_through_the_gripper() {
    let mut sim = sim();
    sim.start("pick", Action::Pick { object: "cup".into(), from: "shelf".into() }).unwrap();
    let ev = sim.run_while_busy(100);
    assert!(kinds(&ev).contains(&&SimEventKind::Picked { object: "cup".into(), from: "shelf".into() }));
    assert_eq!(sim.held(), Some("cup"));
    assert!(sim.grounded().is_true("p_cup_ee"));
    // Not reachable from a.
    let ev = sim.start("place", Action::Place { object: "cup".into(), on: "desk".into() }).unwrap();
    assert!(matches!(&ev[1].kind, SimEventKind::SkillFailed { reason: FailReason::OutOfReach { .. }, .. }), "{ev:?}");
    sim.start("go", Action::Drive { regions: vec!["a".into(), "b".into(), "c".into()] }).unwrap();
    sim.run_while_busy(1000);
    assert!(sim.grounded().is_true("p_cup_ee"), "the cup rides along");
    sim.start("place", Action::Place { object: "cup".into(), on: "desk".into() }).unwrap();
    sim.run_while_busy(100);
    assert_eq!(sim.held(), None);
    assert_eq!(sim.grounded(), InputState::from_true(["p_base_c", "p_cup_desk"]));
    assert_eq!(sim.truth().objects["cup"], vec![2.5, 1.5, 0.65]);
}

#[test]
fn an_arm_motion_takes_its_duration() {
    let mut sim = sim();
    sim.start("pick", Action::Pick { object: "cup".into(), from: "shelf".into() }).unwrap();
    let mut n = 0;
    while sim.is_running() {
        sim.step();
        n += 1;
        assert!(n <= 10);
        if sim.is_running() {
            assert!(sim.grounded().is_true("p_cup_shelf"), "the cup stays until the grasp");
        }
    }
    assert_eq!(n, 10);
}

#[test]
fn bad_requests_are_errors_and_impossible_ones_fail() {
    let mut sim = sim();
    assert!(matches!(
        sim.start("x", Action::Drive { regions: vec!["nowhere".into()] }),
        Err(SimError::UnknownRegion(_))
    ));
    assert!(matches!(
        sim.start("x", Action::Drive { regions: vec!["shelf".into()] }),
        Err(SimError::WrongRegion { .. })
    ));
    assert!(matches!(sim.start("x", Action::Drive { regions: vec![] }), Err(SimError::Skill { .. })));
    assert!(sim.start("x", Action::Pick { object: "base".into(), from: "shelf".into() }).is_err());
    assert!(sim.start("x", Action::Pick { object: "cup".into(), from: "a".into() }).is_err());
    let ev = sim.start("x", Action::Drive { regions: vec!["b".into(), "c".into()] }).unwrap();
    assert!(
        matches!(&ev[1].kind, SimEventKind::SkillFailed { reason: FailReason::NotAtStart { actual: Some(a), .. }, .. } if a == "a"),
        "{ev:?}"
    );
    let ev = sim.start("x", Action::Place { object: "cup".into(), on: "shelf".into() }).unwrap();
    assert!(matches!(&ev[1].kind, SimEventKind::SkillFailed { reason: FailReason::NotHeld { .. }, .. }), "{ev:?}");
    assert!(!sim.is_running());
    assert_eq!(sim.time(), 0.0);
}

#[test]
fn stop_halts_the_base_where_it_is_and_a_new_start_preempts() {
    let mut sim = sim();
    sim.start("go", Action::Drive { regions: vec!["a".into(), "b".into(), "c".into()] }).unwrap();
    for _ in 0..3 {
        sim.step();
    }
    let q = sim.base_point().unwrap();
    let e = sim.stop().unwrap();
    assert_eq!(e.kind, SimEventKind::SkillStopped { skill: "go".into() });
    assert!(sim.stop().is_none());
    sim.step();
    assert_eq!(sim.base_point(), Some(q));
    sim.start("go", Action::Drive { regions: vec!["a".into(), "b".into()] }).unwrap();
    let ev = sim.start("pick", Action::Pick { object: "cup".into(), from: "shelf".into() }).unwrap();
    assert_eq!(ev[0].kind, SimEventKind::SkillStopped { skill: "go".into() });
    assert_eq!(sim.active_skill(), Some("pick"));
}

#[test]
fn the_remaining_path_starts_at_the_base() {
    let p = Polyline::new(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap();
    assert_eq!(remaining(&p, 0.5, [0.5, 0.0]), vec![[0.5, 0.0], [1.0, 0.0], [1.0, 1.0]]);
    assert_eq!(remaining(&p, 1.5, [1.0, 0.5]), vec![[1.0, 0.5], [1.0, 1.0]]);
}

#[test]
fn a_base_riding_along_a_face_is_pulled_into_its_route_region() {
    let sim = sim();
    let route = [sim.scene.floor("a").unwrap().plane];
    // On the face between a and b.
    let q = sim.inside([1.0, 0.5], &route);
    assert!(q[0] < 1.0 && 1.0 - q[0] < 1e-5, "{q:?}");
    assert_eq!(sim.scene.base_regions_at(q), ["a"]);
    assert_eq!(sim.inside([0.5, 0.5], &route), [0.5, 0.5]);
}

#[test]
fn a_user_input_set_from_outside_is_read_after_the_next_step() {
    let scen = mend_world::parse_scenario("s.toml", &format!("{}\n[inputs]\npower = false\n", scen_text())).unwrap();
    let mut sim = Simulator::new(&scen, SimOptions::default()).unwrap();
    sim.set_input("power", true).unwrap();
    assert!(!sim.poses().user_inputs["power"]);
    assert!(sim.grounded().is_true("power"));
    sim.step();
    assert!(sim.poses().user_inputs["power"]);
    assert!(matches!(sim.set_input("stop", true), Err(SimError::UnknownInput(_))));
}

const AROUND: &str = r#"
[regions]
a = { type = "floor", box = [[0.0, 1.0], [0.0, 1.0]] }
b = { type = "floor", box = [[1.0, 2.0], [0.0, 1.0]] }
d = { type = "floor", box = [[1.0, 2.0], [1.0, 2.0]] }
e = { type = "floor", box = [[2.0, 3.0], [0.0, 1.0]] }
[objects]
base = { category = "controllable", type = "mobile", pose = [0.5, 0.5] }
cone = { category = "uncontrollable", type = "mobile", at = "e" }
[skills]
go = "a -> b"
[task]
goals = ["p_base_b"]
[[disturbances]]
name = "the cone moves next to the path"
when = { skill = "go", robot_in = "a" }
move = { cone = "d" }
"#;

#[test]
fn an_obstacle_moving_onto_the_path_beside_the_route_makes_it_replan() {
    let scen = mend_world::parse_scenario("r.toml", AROUND).unwrap();
    let mut sim = Simulator::new(&scen, SimOptions::default()).unwrap();
    sim.start("go", Action::Drive { regions: vec!["a".into(), "b".into()] }).unwrap();
    // A path that grazes d's lower face, which the cone is about to take.
    let grazing = Polyline::new(vec![[0.5, 0.5], [1.2, 1.0], [1.5, 0.5]]).unwrap();
    let Some(Task { motion: Motion::Drive { path, .. }, .. }) = sim.task.as_mut() else { panic!("not driving") };
    *path = grazing;
    let ev = sim.step();
    assert!(kinds(&ev).contains(&&SimEventKind::Replanned { skill: "go".into() }), "{ev:?}");
    let d = sim.scene.floor("d").unwrap().plane;
    let new = sim.planned_path().unwrap();
    assert!(new.segments().all(|(p, q)| !d.touches_segment(p, q)), "{new:?}");
    sim.run_while_busy(1000);
    assert_eq!(sim.skill_state(), &SkillState::Finished { skill: "go".into() });
    assert_eq!(sim.grounded(), InputState::from_true(["p_base_b", "p_cone_d"]));
}

#[test]
fn a_hung_skill_runs_and_never_moves_and_the_next_execution_does() {
    let s = mend_world::parse_scenario("s.toml", &scen_text()).unwrap();
    let faults = vec![crate::sensing::Fault::HangSkill { skill: "go".into(), occurrence: 1 }];
    let mut sim = Simulator::new(&s, SimOptions { faults, ..SimOptions::default() }).unwrap();
    let go = s.skill("go").unwrap().clone();
    sim.start_skill(&go).unwrap();
    let start = sim.base_point();
    sim.run_while_busy(100);
    assert!(sim.is_running(), "still running after 10 s");
    assert_eq!(sim.base_point(), start);
    assert!(matches!(sim.skill_state(), SkillState::Running { skill } if skill == "go"));
    sim.start_skill(&go).unwrap();
    sim.run_while_busy(1000);
    assert!(matches!(sim.skill_state(), SkillState::Finished { .. }));
    assert_eq!(sim.base_region(), Some("c"));
    let bad = vec![crate::sensing::Fault::HangSkill { skill: "go".into(), occurrence: 0 }];
    assert!(Simulator::new(&s, SimOptions { faults: bad, ..SimOptions::default() }).is_err());
}
