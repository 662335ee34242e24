//! The simulator on the paper's scenarios: Example 1 (a move and the
//! obstacle that breaks it), the factory of Section V driven through the
//! paper's skill sequence with its three violations, and the sensing and
//! fault options.

use mend_sim::{Action, Applied, FailReason, Fault, Noise, SimEvent, SimEventKind, SimOptions, Simulator, SkillState};
use mend_world::{inverse_ground, InputState, Scenario};

fn scenario(name: &str) -> Scenario {
    mend_world::load(&mend_test_support::example(name), None).unwrap()
}

fn sim(scen: &Scenario) -> Simulator {
    Simulator::new(scen, SimOptions::default()).unwrap()
}

/// What the runtime sees: the reading, inverse-grounded.
fn observed(sim: &Simulator) -> InputState {
    inverse_ground(sim.scenario(), sim.poses()).unwrap()
}

fn state(trues: &[&str]) -> InputState {
    InputState::from_true(trues.iter().copied())
}

/// Starts a scenario skill and steps until it is over, recording what the
/// runtime would observe after every step.
fn run_skill(sim: &mut Simulator, skill: &str) -> (Vec<SimEvent>, Vec<InputState>) {
    let s = sim.scenario().skill(skill).unwrap().clone();
    let mut events = sim.start_skill(&s).unwrap();
    let (ev, seen) = run(sim);
    events.extend(ev);
    (events, seen)
}

fn run_action(sim: &mut Simulator, skill: &str, action: Action) -> (Vec<SimEvent>, Vec<InputState>) {
    let mut events = sim.start(skill, action).unwrap();
    let (ev, seen) = run(sim);
    events.extend(ev);
    (events, seen)
}

fn run(sim: &mut Simulator) -> (Vec<SimEvent>, Vec<InputState>) {
    let mut events = Vec::new();
    let mut seen = Vec::new();
    for _ in 0..10_000 {
        if !sim.is_running() {
            break;
        }
        events.extend(sim.step());
        seen.push(observed(sim));
    }
    assert!(!sim.is_running(), "the skill did not end");
    (events, seen)
}

/// Steps until the observed state satisfies `until`.
fn wait(sim: &mut Simulator, until: impl Fn(&InputState) -> bool) -> Vec<SimEvent> {
    let mut events = Vec::new();
    for _ in 0..2_000 {
        if until(&observed(sim)) {
            return events;
        }
        events.extend(sim.step());
    }
    panic!("waited in vain at t = {}", sim.time());
}

/// Consecutive duplicates removed.
fn changes(seen: &[InputState]) -> Vec<InputState> {
    let mut out: Vec<InputState> = Vec::new();
    for s in seen {
        if out.last() != Some(s) {
            out.push(s.clone());
        }
    }
    out
}

fn fired(events: &[SimEvent]) -> Vec<&str> {
    events
        .iter()
        .filter_map(|e| match &e.kind {
            SimEventKind::DisturbanceFired { name, .. } => Some(name.as_str()),
            _ => None,
        })
        .collect()
}

fn failure(events: &[SimEvent]) -> Option<&FailReason> {
    events.iter().find_map(|e| match &e.kind {
        SimEventKind::SkillFailed { reason, .. } => Some(reason),
        _ => None,
    })
}

#[test]
fn example1_move1_drives_from_assm_through_aisle_to_load() {
    let mut scen = scenario("example1.toml");
    scen.disturbances.clear();
    let mut sim = sim(&scen);
    assert_eq!(observed(&sim), state(&["p_robot_assm", "p_obs_wlkwy"]));
    let (events, seen) = run_skill(&mut sim, "move1");
    assert_eq!(sim.skill_state(), &SkillState::Finished { skill: "move1".into() });
    assert_eq!(
        changes(&seen),
        vec![
            state(&["p_robot_assm", "p_obs_wlkwy"]),
            state(&["p_robot_aisle", "p_obs_wlkwy"]),
            state(&["p_robot_load", "p_obs_wlkwy"]),
        ]
    );
    let entered: Vec<&SimEventKind> =
        events.iter().map(|e| &e.kind).filter(|k| matches!(k, SimEventKind::BaseEntered { .. })).collect();
    assert_eq!(
        entered,
        [&SimEventKind::BaseEntered { region: "aisle".into() }, &SimEventKind::BaseEntered { region: "load".into() }]
    );
    // Driven at base_speed: the time taken is the path's length over it.
    let q = sim.base_point().unwrap();
    assert!((q[0] - 1.0).abs() < 1e-9 && (q[1] - 1.0).abs() < 1e-9, "ends at load's centre, {q:?}");
}

#[test]
fn example1_the_obstacle_moves_into_the_aisle_while_the_robot_is_in_assm() {
    let scen = scenario("example1.toml");
    let mut sim = sim(&scen);
    let before = observed(&sim);
    let s = scen.skill("move1").unwrap().clone();
    sim.start_skill(&s).unwrap();
    let events = sim.step();
    let after = observed(&sim);
    // The triplet of the paper's Example 1.
    assert_eq!(before, state(&["p_robot_assm", "p_obs_wlkwy"]));
    assert_eq!(after, state(&["p_robot_assm", "p_obs_aisle"]));
    let Some(SimEventKind::DisturbanceFired { effects, index: 0, .. }) =
        events.iter().map(|e| &e.kind).find(|k| matches!(k, SimEventKind::DisturbanceFired { .. }))
    else {
        panic!("{events:?}")
    };
    assert_eq!(effects, &[Applied::Moved { object: "obs".into(), pose: vec![3.0, 1.5], region: Some("aisle".into()) }]);
    // move1 goes through the aisle, which the obstacle now holds.
    assert!(matches!(failure(&events), Some(FailReason::Blocked { .. })), "{events:?}");
    // The repaired skill of the paper, assm -> wlkwy -> load, gets there.
    let (events, seen) =
        run_action(&mut sim, "move2", Action::Drive { regions: vec!["assm".into(), "wlkwy".into(), "load".into()] });
    assert!(failure(&events).is_none(), "{events:?}");
    assert_eq!(
        changes(&seen),
        vec![
            state(&["p_robot_assm", "p_obs_aisle"]),
            state(&["p_robot_wlkwy", "p_obs_aisle"]),
            state(&["p_robot_load", "p_obs_aisle"]),
        ]
    );
    assert!(fired(&events).is_empty(), "the disturbance fires once");
}

/// The objects' places in the factory: base, cup, block, stone, cone, empty.
fn factory_state(base: &str, cup: &str, block: &str, stone: &str, cone: &str, empty: bool) -> InputState {
    let mut s = state(&[]);
    for (o, l) in [("base", base), ("cup", cup), ("block", block), ("stone", stone), ("cone", cone)] {
        s.set(format!("p_{o}_{l}"), true);
    }
    s.set("empty", empty);
    s
}

/// Drives the factory through the paper's run (Section V): the behaviour,
/// then the three violations and the skills their repairs added. Returns
/// every event.
fn factory_run(options: SimOptions) -> Vec<SimEvent> {
    let scen = scenario("factory.toml");
    let mut sim = Simulator::new(&scen, options).unwrap();
    let mut log = Vec::new();
    assert_eq!(observed(&sim), factory_state("x4", "t2", "t1", "t0", "x3", true));

    // The user fills the cup in t2, 3 s after the start.
    let ev = wait(&mut sim, |s| !s.is_true("empty"));
    assert_eq!(fired(&ev), ["the user fills the cup in t2"]);
    assert!((sim.time() - 3.1).abs() < 1e-6, "{}", sim.time());
    log.extend(ev);

    // Violation 1: the stone goes from t0 to t3 as pick3 starts.
    let before = observed(&sim);
    let s = scen.skill("pick3").unwrap().clone();
    log.extend(sim.start_skill(&s).unwrap());
    let ev = sim.step();
    assert_eq!(fired(&ev), ["Violation 1: the stone is moved from t0 to t3 as pick3 starts"]);
    assert_eq!(before, factory_state("x4", "t2", "t1", "t0", "x3", false));
    assert_eq!(observed(&sim), factory_state("x4", "t2", "t1", "t3", "x3", false));
    log.extend(ev);
    log.extend(sim.stop());
    // The new strategy: pick3 again, then place4 (block: ee -> t0); place3
    // has become impossible.
    let (ev, _) = run_skill(&mut sim, "pick3");
    assert!(fired(&ev).is_empty(), "Violation 1 fires once");
    assert_eq!(sim.held(), Some("block"));
    log.extend(ev);
    let (ev, _) = run_skill(&mut sim, "place3");
    assert_eq!(failure(&ev), Some(&FailReason::Occupied { region: "t3".into(), by: "stone".into() }));
    log.extend(ev);
    let (ev, _) = run_action(&mut sim, "place4", Action::Place { object: "block".into(), on: "t0".into() });
    log.extend(ev);
    assert_eq!(observed(&sim), factory_state("x4", "t2", "t0", "t3", "x3", false));

    // Violation 2: pick1, move2; in x2 the cup becomes empty.
    let (ev, _) = run_skill(&mut sim, "pick1");
    log.extend(ev);
    let s = scen.skill("move2").unwrap().clone();
    log.extend(sim.start_skill(&s).unwrap());
    let mut last = observed(&sim);
    let (before, after, names) = loop {
        let ev = sim.step();
        let now = observed(&sim);
        let names: Vec<String> = fired(&ev).into_iter().map(String::from).collect();
        log.extend(ev);
        if !names.is_empty() {
            break (last, now, names);
        }
        last = now;
        assert!(sim.is_running(), "move2 ended without Violation 2");
    };
    // The base entered x2 in a step of its own, before the cup became empty.
    assert_eq!(before, factory_state("x2", "ee", "t0", "t3", "x3", false));
    assert_eq!(after, factory_state("x2", "ee", "t0", "t3", "x3", true));
    assert_eq!(names, ["Violation 2: the cup becomes empty while the base is in x2 during move2"]);
    log.extend(sim.stop());
    // The repair's move3 (x2 -> x1) and move4 (x1 -> x4), then place1.
    let (ev, seen) = run_action(&mut sim, "move3", Action::Drive { regions: vec!["x2".into(), "x1".into()] });
    assert_eq!(changes(&seen).last(), Some(&factory_state("x1", "ee", "t0", "t3", "x3", true)));
    log.extend(ev);
    let (ev, _) = run_action(&mut sim, "move4", Action::Drive { regions: vec!["x1".into(), "x4".into()] });
    log.extend(ev);
    let (ev, _) = run_skill(&mut sim, "place1");
    log.extend(ev);
    assert_eq!(observed(&sim), factory_state("x4", "t2", "t0", "t3", "x3", true));
    // The cup is back in t2 and empty: the user fills it again.
    let ev = wait(&mut sim, |s| !s.is_true("empty"));
    assert_eq!(fired(&ev), ["the user fills the cup in t2"]);
    log.extend(ev);

    // Violation 3: pick1, move2 again; still in x4, the cone goes to x2.
    let (ev, _) = run_skill(&mut sim, "pick1");
    log.extend(ev);
    let before = observed(&sim);
    let s = scen.skill("move2").unwrap().clone();
    log.extend(sim.start_skill(&s).unwrap());
    let ev = sim.step();
    assert_eq!(fired(&ev), ["Violation 3: the cone is moved from x3 to x2 while the base is still in x4 during move2"]);
    assert_eq!(before, factory_state("x4", "ee", "t0", "t3", "x3", false));
    assert_eq!(observed(&sim), factory_state("x4", "ee", "t0", "t3", "x2", false));
    // move2 crosses x2, so the simulator stops it itself.
    assert!(matches!(failure(&ev), Some(FailReason::Blocked { .. })), "{ev:?}");
    log.extend(ev);
    // move5 (x4 -> x1 -> x0), place2; the user empties the cup in t4.
    let (ev, seen) =
        run_action(&mut sim, "move5", Action::Drive { regions: vec!["x4".into(), "x1".into(), "x0".into()] });
    assert!(failure(&ev).is_none(), "{ev:?}");
    assert!(seen.iter().all(|s| !s.is_true("p_base_x2")), "move5 keeps out of x2");
    log.extend(ev);
    let (ev, _) = run_skill(&mut sim, "place2");
    log.extend(ev);
    let ev = wait(&mut sim, |s| s.is_true("empty"));
    assert_eq!(fired(&ev), ["the user empties the cup in t4"]);
    log.extend(ev);
    // pick2; move1 is blocked by the cone; move6 (x0 -> x3), move7 (x3 -> x4), place1.
    let (ev, _) = run_skill(&mut sim, "pick2");
    log.extend(ev);
    let (ev, _) = run_skill(&mut sim, "move1");
    assert!(matches!(failure(&ev), Some(FailReason::NoPath { .. })), "{ev:?}");
    assert_eq!(observed(&sim), factory_state("x0", "ee", "t0", "t3", "x2", true), "a failed start moves nothing");
    log.extend(ev);
    for (name, route) in [("move6", ["x0", "x3"]), ("move7", ["x3", "x4"])] {
        let (ev, _) = run_action(&mut sim, name, Action::Drive { regions: route.map(String::from).to_vec() });
        assert!(failure(&ev).is_none(), "{name}: {ev:?}");
        log.extend(ev);
    }
    let (ev, _) = run_skill(&mut sim, "place1");
    log.extend(ev);
    assert_eq!(observed(&sim), factory_state("x4", "t2", "t0", "t3", "x2", true));
    log
}

#[test]
fn factory_the_papers_run_with_its_three_violations() {
    let log = factory_run(SimOptions::default());
    let names = fired(&log);
    assert_eq!(names.iter().filter(|n| n.starts_with("Violation")).count(), 3, "{names:?}");
    let picked: Vec<(&str, &str)> = log
        .iter()
        .filter_map(|e| match &e.kind {
            SimEventKind::Picked { object, from } => Some((object.as_str(), from.as_str())),
            _ => None,
        })
        .collect();
    assert_eq!(picked, [("block", "t1"), ("cup", "t2"), ("cup", "t2"), ("cup", "t4")]);
    let placed: Vec<(&str, &str)> = log
        .iter()
        .filter_map(|e| match &e.kind {
            SimEventKind::Placed { object, on } => Some((object.as_str(), on.as_str())),
            _ => None,
        })
        .collect();
    assert_eq!(placed, [("block", "t0"), ("cup", "t2"), ("cup", "t4"), ("cup", "t2")]);
    assert!(log.windows(2).all(|w| w[0].time <= w[1].time + 1e-9), "events in time order");
}

#[test]
fn two_runs_give_identical_event_logs() {
    assert_eq!(factory_run(SimOptions::default()), factory_run(SimOptions::default()));
}

#[test]
fn a_held_cup_rides_with_the_base_and_the_cup_goes_t2_ee_t4() {
    let mut scen = scenario("factory.toml");
    scen.disturbances.clear();
    let mut sim = sim(&scen);
    let (ev, _) = run_skill(&mut sim, "pick3");
    log_ok(&ev);
    let (ev, _) = run_skill(&mut sim, "place3");
    log_ok(&ev);
    let (_, seen) = run_skill(&mut sim, "pick1");
    assert_eq!(
        changes(&seen),
        vec![factory_state("x4", "t2", "t3", "t0", "x3", true), factory_state("x4", "ee", "t3", "t0", "x3", true)]
    );
    let (_, seen) = run_skill(&mut sim, "move2");
    assert!(seen.iter().all(|s| s.is_true("p_cup_ee")), "inverse grounding keeps the cup in ee throughout");
    let (_, seen) = run_skill(&mut sim, "place2");
    assert_eq!(changes(&seen).last(), Some(&factory_state("x0", "t4", "t3", "t0", "x3", true)));
    let t4 = sim.truth().objects["cup"].clone();
    assert!((t4[0] - 1.79).abs() < 1e-9 && (t4[2] - 0.785).abs() < 1e-9, "{t4:?}");
    // Picking what is not there fails; so does picking with a full gripper.
    let (ev, _) = run_skill(&mut sim, "pick1");
    assert!(matches!(failure(&ev), Some(FailReason::OutOfReach { .. })), "{ev:?}");
    let opts = SimOptions { check_reach: false, ..SimOptions::default() };
    let mut sim2 = Simulator::new(&scen, opts).unwrap();
    let (ev, _) = run_action(&mut sim2, "p", Action::Pick { object: "cup".into(), from: "t4".into() });
    assert_eq!(failure(&ev), Some(&FailReason::NotThere { object: "cup".into(), region: "t4".into() }));
    run_skill(&mut sim2, "pick3");
    let (ev, _) = run_skill(&mut sim2, "pick1");
    assert_eq!(failure(&ev), Some(&FailReason::GripperFull { holding: "block".into() }));
}

fn log_ok(events: &[SimEvent]) {
    assert!(failure(events).is_none(), "{events:?}");
}

#[test]
fn noise_is_seeded_and_bounded_and_off_by_default() {
    let scen = scenario("factory.toml");
    let plain = sim(&scen);
    assert_eq!(plain.poses(), &plain.truth());
    let noisy = |seed| {
        let o = SimOptions { seed: Some(seed), noise: Noise::Uniform { half_width: 0.004 }, ..SimOptions::default() };
        let mut s = Simulator::new(&scen, o).unwrap();
        let mut readings = vec![s.poses().clone()];
        for _ in 0..5 {
            s.step();
            readings.push(s.poses().clone());
        }
        (s, readings)
    };
    let (s1, r1) = noisy(5);
    let (_, r2) = noisy(5);
    let (_, r3) = noisy(6);
    assert_eq!(r1, r2);
    assert_ne!(r1, r3);
    let truth = s1.truth();
    for r in &r1 {
        assert_ne!(r.objects, truth.objects);
        for (name, p) in &r.objects {
            let t = &truth.objects[name];
            assert!(p.iter().zip(t).all(|(a, b)| (a - b).abs() <= 0.004), "{name}: {p:?} vs {t:?}");
        }
        // Millimetres of noise do not move anything across a region's boundary here.
        assert_eq!(inverse_ground(&scen, r).unwrap(), s1.grounded());
    }
    let gauss = SimOptions { noise: Noise::Gaussian { sigma: f64::NAN }, ..SimOptions::default() };
    assert!(Simulator::new(&scen, gauss).is_err());
}

#[test]
fn dropouts_leave_readings_out_for_a_step() {
    let scen = scenario("factory.toml");
    let all = SimOptions { dropout: 1.0, ..SimOptions::default() };
    let s = Simulator::new(&scen, all).unwrap();
    assert!(s.poses().objects.is_empty());
    assert_eq!(s.missing().len(), scen.objects.len());
    assert!(inverse_ground(&scen, s.poses()).is_err());

    let faults = vec![
        Fault::DropReading { reading: "cone".into(), at: 0.5 },
        Fault::FlickerInput { input: "empty".into(), at: 0.3 },
    ];
    let mut s = Simulator::new(&scen, SimOptions { faults, ..SimOptions::default() }).unwrap();
    let mut cone_missing = Vec::new();
    let mut flickered = Vec::new();
    for k in 1..=10 {
        s.step();
        if !s.poses().objects.contains_key("cone") {
            cone_missing.push(k);
            assert_eq!(s.missing(), ["cone"]);
        }
        if s.poses().user_inputs["empty"] != s.truth().user_inputs["empty"] {
            flickered.push(k);
        }
    }
    assert_eq!(cone_missing, [5]);
    assert_eq!(flickered, [3]);
    assert!(s.truth().user_inputs["empty"], "a flicker is in the reading only");
    let bad =
        SimOptions { faults: vec![Fault::FlickerInput { input: "full".into(), at: 0.0 }], ..SimOptions::default() };
    assert!(Simulator::new(&scen, bad).is_err());
}

#[test]
fn an_injected_fault_stops_the_base_half_way() {
    let mut scen = scenario("example1.toml");
    scen.disturbances.clear();
    let faults = vec![Fault::FailSkill { skill: "move1".into(), occurrence: 1, fraction: 0.5 }];
    let mut s = Simulator::new(&scen, SimOptions { faults, ..SimOptions::default() }).unwrap();
    let start = s.base_point().unwrap();
    let m = scen.skill("move1").unwrap().clone();
    s.start_skill(&m).unwrap();
    let length = s.planned_path().unwrap().length();
    let (ev, _) = run(&mut s);
    assert_eq!(failure(&ev), Some(&FailReason::Injected { fraction: 0.5 }));
    let q = s.base_point().unwrap();
    let travelled = s.truth().objects["robot"].clone();
    assert_eq!(travelled, q.to_vec());
    let crow = ((q[0] - start[0]).powi(2) + (q[1] - start[1]).powi(2)).sqrt();
    assert!(crow <= length / 2.0 + 1e-9 && crow > 0.0, "{crow} of {length}");
    s.step();
    assert_eq!(s.base_point(), Some(q), "stopped for good");
    // The second execution is not affected.
    let here = s.base_region().unwrap().to_string();
    assert_eq!(here, "aisle");
    let (ev, seen) = run_action(&mut s, "move1", Action::Drive { regions: vec![here, "load".into()] });
    assert!(failure(&ev).is_none(), "{ev:?}");
    assert!(seen.last().unwrap().is_true("p_robot_load"));
}

#[test]
fn a_skill_created_at_run_time_is_derived_from_its_transitions() {
    let scen = scenario("factory.toml");
    let mut s = sim(&scen);
    let base = scen.object("base").unwrap();
    let block = scen.object("block").unwrap();
    // place4 of Violation 1: block: ee -> t0, the base in x4.
    let (mut pre, mut post) = (mend_world::State::new(), mend_world::State::new());
    pre.place(base, "x4");
    post.place(base, "x4");
    pre.place(block, "ee");
    post.place(block, "t0");
    let a = Action::from_transitions(&scen, "place4", mend_world::Primitive::Place, &[(&pre, &post)], &s.grounded())
        .unwrap();
    assert_eq!(a, Action::Place { object: "block".into(), on: "t0".into() });
    // move3 + move4 of Violation 2 as one new skill: x2 -> x1 -> x4.
    let at = |r| {
        let mut st = mend_world::State::new();
        st.place(base, r);
        st
    };
    let (x2, x1, x4) = (at("x2"), at("x1"), at("x4"));
    let mut here = InputState::new();
    here.set("p_base_x2", true);
    let a = Action::from_transitions(&scen, "move3", mend_world::Primitive::MoveBase, &[(&x1, &x4), (&x2, &x1)], &here)
        .unwrap();
    assert_eq!(a, Action::Drive { regions: vec!["x2".into(), "x1".into(), "x4".into()] });
    // And a scenario skill from where the base is.
    let a = s.action_for(scen.skill("move2").unwrap()).unwrap();
    assert_eq!(a, Action::Drive { regions: vec!["x4".into(), "x2".into(), "x0".into()] });
    assert!(s.start("x", Action::Drive { regions: vec!["x4".into(), "t0".into()] }).is_err());
}

#[test]
fn repairs_feasibility_hook_uses_the_obstacles_of_the_moment() {
    let scen = scenario("factory.toml");
    let mut s = sim(&scen);
    let c = s.transition_checker().unwrap();
    assert!(c.check("x4", "x2").unwrap().feasible);
    assert!(!c.check("x4", "x3").unwrap().feasible, "the cone is in x3");
    assert!(!c.check("x4", "x0").unwrap().feasible, "x4 and x0 do not touch");
    // After Violation 3 the cone is in x2; the paper's move5..move7 are feasible.
    let m = scen.skill("move2").unwrap().clone();
    s.start_skill(&m).unwrap();
    s.step();
    s.stop();
    s.start_skill(&m).unwrap();
    let ev = s.step();
    assert_eq!(fired(&ev).len(), 1, "{ev:?}");
    let c = s.transition_checker().unwrap();
    for (a, b) in [("x4", "x1"), ("x1", "x0"), ("x0", "x3"), ("x3", "x4")] {
        let f = c.check(a, b).unwrap();
        assert!(f.feasible, "{a} -> {b}: {f:?}");
    }
    assert!(!c.check("x4", "x2").unwrap().feasible);
    assert!(c.check("x4", "t0").is_err(), "a table is not a floor region");
}

#[test]
fn events_serialize_for_the_event_log() {
    let scen = scenario("example1.toml");
    let mut s = sim(&scen);
    let m = scen.skill("move1").unwrap().clone();
    let mut events = s.start_skill(&m).unwrap();
    events.extend(s.step());
    let lines: Vec<String> = events.iter().map(|e| serde_json::to_string(e).unwrap()).collect();
    assert!(
        lines[0].starts_with(r#"{"time":0.0,"event":"skill_started","skill":"move1","action":{"primitive":"drive","#),
        "{}",
        lines[0]
    );
    assert!(lines.iter().any(|l| l.contains(r#""event":"disturbance_fired""#) && l.contains(r#""effect":"moved""#)));
    assert!(lines.iter().any(|l| l.contains(r#""reason":{"reason":"blocked""#)), "{lines:?}");
}

/// A 3 x 2 grid of unit cells with path skills that turn corners.
fn turning_grid() -> Scenario {
    let text = r#"
[scenario]
name = "turns"
[regions]
c0_0 = { type = "floor", box = [[0.0, 1.0], [0.0, 1.0]] }
c1_0 = { type = "floor", box = [[1.0, 2.0], [0.0, 1.0]] }
c2_0 = { type = "floor", box = [[2.0, 3.0], [0.0, 1.0]] }
c0_1 = { type = "floor", box = [[0.0, 1.0], [1.0, 2.0]] }
c1_1 = { type = "floor", box = [[1.0, 2.0], [1.0, 2.0]] }
c2_1 = { type = "floor", box = [[2.0, 3.0], [1.0, 2.0]] }
[objects]
robot = { category = "controllable", type = "mobile", at = "c0_0" }
[skills]
up_and_over = "c0_0 -> c1_0 -> c1_1 -> c2_1"
down_and_back = "c2_1 -> c2_0 -> c1_0 -> c0_0 -> c0_1"
[task]
goals = ["p_robot_c2_1", "p_robot_c0_1"]
[simulator]
dt = 0.1
base_speed = 1.0
max_time = 60.0
"#;
    mend_world::parse_scenario("turns.toml", text).unwrap()
}

#[test]
fn a_path_skill_turns_corners_through_the_shared_faces_region_by_region() {
    // Driving diagonally through the corner shared by four cells would
    // skip a region of the route: the monitor would see a step the skill
    // does not allow, a violation without a disturbance.
    for seed in 0..16 {
        let scen = turning_grid();
        let mut sim = Simulator::new(&scen, SimOptions { seed: Some(seed), ..SimOptions::default() }).unwrap();
        for (skill, route) in [
            ("up_and_over", &["c0_0", "c1_0", "c1_1", "c2_1"][..]),
            ("down_and_back", &["c2_1", "c2_0", "c1_0", "c0_0", "c0_1"][..]),
        ] {
            let (events, seen) = run_skill(&mut sim, skill);
            assert!(failure(&events).is_none(), "seed {seed}, {skill}: {events:?}");
            let visited: Vec<String> = changes(&seen).iter().map(|s| s.to_string()).collect();
            let expected: Vec<String> = route.iter().map(|r| format!("{{p_robot_{r}}}")).collect();
            assert_eq!(visited, expected, "seed {seed}, {skill}");
        }
    }
}
