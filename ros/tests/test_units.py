"""The node's and the fake robot's logic without ROS: the mapping parser,
the condition formulas, the fake world's trigger semantics and driving, the
event publisher."""

import json
import os

import pytest
from conftest import EXAMPLES, PKG

pytest.importorskip("yaml", reason="PyYAML is not installed (Debian: python3-yaml)")

from mend_ros import mapping  # noqa: E402
from mend_ros.condition import Condition, ConditionError  # noqa: E402
from mend_ros.events import EventPublisher  # noqa: E402
from mend_ros.fake_world import World  # noqa: E402
from mend_ros.geometry import Box, shared_face  # noqa: E402
from mend_ros.scenario_info import ScenarioInfo  # noqa: E402

EX1 = os.path.join(EXAMPLES, "example1.toml")
FACTORY = os.path.join(EXAMPLES, "factory.toml")


# --- mapping ---------------------------------------------------------------

def test_the_shipped_mappings_fit_their_scenarios():
    for name, scen in (("example1", EX1), ("factory", FACTORY)):
        m = mapping.load(os.path.join(PKG, "config", f"{name}.yaml"))
        m.check(ScenarioInfo.from_toml(scen))
        assert m.rate == 10.0 and m.ready_timeout == 5.0


def test_the_base_and_the_end_effector_are_live_sources_the_rest_keep_their_value():
    m = mapping.load(os.path.join(PKG, "config", "factory.yaml"))
    m.check(ScenarioInfo.from_toml(FACTORY))
    assert m.objects["base"].max_age == m.read_timeout
    assert m.ee.max_age == m.read_timeout
    assert m.objects["cone"].max_age is None
    assert m.user_inputs["empty"].max_age is None


@pytest.mark.parametrize(
    "text, message",
    [
        ("objects: {robot: {tpoic: /x}}", "objects.robot.tpoic: unknown key"),
        ("objects: {robot: {topic: /x, tf: y}}", "objects.robot: exactly one of"),
        ("objects: {robot: {topic: /x, type: geometry_msgs/Twist}}", "`geometry_msgs/Twist` is not one of"),
        ("user_inputs: {go: {tf: frame}}", "user_inputs.go.tf: unknown key"),
        ("rate: -1", "rate: a number above 0"),
        ("rate: true", "rate: a number above 0"),
        ("actions: {fly: /fly}", "actions.fly: unknown primitive"),
        ("objects: {robot: {topic: 'a b'}}", "objects.robot.topic: a ROS name"),
        ("planer: /p", "planer: unknown key"),
        ("[1, 2]", "a YAML mapping of keys"),
        ("objects: {robot: {topic: /x, max_age: 0}}", "objects.robot.max_age: a number above 0"),
    ],
)
def test_mapping_errors_name_the_key(text, message):
    with pytest.raises(mapping.MappingError) as e:
        mapping.parse(text, "m.yaml")
    assert message in str(e.value)
    assert str(e.value).startswith("m.yaml: ")


def test_a_mapping_missing_what_the_scenario_needs_says_all_of_it():
    m = mapping.parse("objects: {base: /b, ghost: /g}\nactions: {move_base: /move_base}", "m.yaml")
    with pytest.raises(mapping.MappingError) as e:
        m.check(ScenarioInfo.from_toml(FACTORY))
    text = str(e.value)
    for part in ("`cup`", "`cone`", "objects.ghost: the scenario has no object", "user input `empty`",
                 "ee: the scenario has an end effector", "actions.pick", "actions.place"):
        assert part in text, part


def test_a_mapping_for_another_scenario_is_refused():
    m = mapping.load(os.path.join(PKG, "config", "example1.yaml"))
    with pytest.raises(mapping.MappingError, match="the mapping is for `example1`, the scenario is `factory`"):
        m.check(ScenarioInfo.from_toml(FACTORY))


def test_scenario_info_from_mend_matches_the_toml():
    mend = pytest.importorskip("mend", reason="the mend Python package is not installed")
    for path in (EX1, FACTORY):
        a, b = ScenarioInfo.from_mend(mend.Scenario.load(path)), ScenarioInfo.from_toml(path)
        assert (a.name, a.objects, a.inputs, a.robot, a.has_ee) == (b.name, b.objects, b.inputs, b.robot, b.has_ee)
        assert {n: (r.mins, r.maxs) for n, r in a.regions.items()} == {n: (r.mins, r.maxs) for n, r in
                                                                       b.regions.items()}


# --- conditions ------------------------------------------------------------

def test_conditions_follow_structuredslugs_precedence():
    c = Condition("!empty & p_cup_t4")
    assert c.holds({"p_cup_t4"}) and not c.holds({"p_cup_t4", "empty"})
    # `->` binds looser than `|`, `<->` loosest.
    assert Condition("a | b -> c").holds({"c"}) and not Condition("a | b -> c").holds({"b"})
    assert Condition("a -> b <-> c").holds({"c"})  # (a -> b) <-> c, with a false: TRUE <-> TRUE
    assert Condition("!(a & b)").holds({"a"})
    assert Condition("TRUE & !FALSE").holds(set())
    for bad in ("a &", "a b", "(a", "a & nope'"):
        with pytest.raises(ConditionError):
            Condition(bad)
    with pytest.raises(ConditionError, match="unknown proposition"):
        Condition("a & typo", known={"a"})


# --- the fake world ----------------------------------------------------------

def run(world, seconds):
    for _ in range(int(round(seconds / world.dt))):
        world.step()


def test_a_disturbance_with_a_delay_fires_that_long_after_its_condition_starts_holding_and_repeats():
    w = World(FACTORY)
    assert w.inputs == {"empty": True} and "p_cup_t2" in w.true_props()
    run(w, 2.9)
    assert w.inputs["empty"] is True
    run(w, 0.2)
    assert w.inputs["empty"] is False and [n for _, n in w.fired] == ["the user fills the cup in t2"]
    # Emptied (by hand) a step later with the cup still in t2: the condition
    # starts holding anew, so it fires again (repeat). Emptied before any step
    # had seen it full, it would not: a rising edge is seen at a step's start.
    w.step()
    w.inputs["empty"] = True
    run(w, 3.2)
    assert w.inputs["empty"] is False and len(w.fired) == 2


def test_at_start_fires_only_on_the_first_step_of_the_skill_and_once():
    w = World(FACTORY)
    w.announce_skill("pick3")
    w.start_arm(True, "block", "t1")
    w.step()
    assert "p_stone_t3" in w.true_props(), "Violation 1 fires as pick3 starts"
    w.objects["stone"] = w.regions["t0"].box.centre()
    w.announce_skill("pick3")  # started again: the disturbance has no `repeat`
    run(w, 0.5)
    assert "p_stone_t0" in w.true_props()


def test_occurrence_counts_each_execution_of_the_skill():
    w = World(FACTORY)
    v3 = next(d for d in w.disturbances if d.name.startswith("Violation 3"))
    w.held = "cup"  # the cup in hand, so that moving does not trip the other triggers
    w.announce_skill("move2")
    w.step()
    assert v3.count == 1 and "p_cone_x3" in w.true_props(), "the first move2 from x4 does not fire it"
    w.announce_skill("")
    w.step()
    w.announce_skill("move2")
    w.step()
    assert v3.count == 2 and "p_cone_x2" in w.true_props(), "the second one does"


def test_a_drive_stays_in_the_route_regions_and_never_rests_on_a_face():
    w = World(FACTORY)
    w.objects["cone"] = [10.0, 10.0]  # out of the way
    seen = []
    for region in ("x3", "x0", "x1", "x4"):  # x4 -> x3 -> x0 -> x1 -> x4
        m = w.start_drive(w.regions[region].box.centre()[:2])
        while m.state == "active":
            w.step()
            here = w.base_regions()
            assert len(here) == 1, f"on a face at {w.objects['base']}: {here}"
            seen.append(here[0])
        assert m.state == "succeeded"
    compact = [r for i, r in enumerate(seen) if i == 0 or seen[i - 1] != r]
    assert compact == ["x4", "x3", "x0", "x1", "x4"], compact


def test_a_drive_into_a_region_an_obstacle_moves_into_is_blocked():
    w = World(EX1)
    w.announce_skill("move1")
    m = w.start_drive(w.regions["aisle"].box.centre()[:2])
    w.step()  # the disturbance: obs -> aisle
    assert m.state == "aborted" and "aisle" in m.message
    m = w.start_drive(w.regions["wlkwy"].box.centre()[:2])
    run(w, 0.5)
    assert m.state == "active"


def test_the_arm_picks_and_places_in_arm_duration_and_refuses_what_it_cannot_do():
    w = World(FACTORY)
    assert w.start_arm(True, "cup", "t4").state == "aborted"  # not there, and out of reach
    m = w.start_arm(True, "block", "t1")
    run(w, 1.9)
    assert m.state == "active" and w.held is None
    run(w, 0.2)
    assert m.state == "succeeded" and w.held == "block" and "p_block_ee" in w.true_props()
    m = w.start_arm(False, "block", "t0")
    run(w, 2.1)
    assert m.state == "aborted" and "t0 is occupied by stone" in m.message
    m = w.start_arm(False, "block", "t3")
    run(w, 2.1)
    assert m.state == "succeeded" and w.held is None and "p_block_t3" in w.true_props()


# --- geometry ------------------------------------------------------------------

def test_shared_faces():
    a, b, c = Box([0, 0], [2, 2]), Box([2, 1], [4, 2]), Box([5, 0], [6, 1])
    assert shared_face(a, b) == [2.0, 1.5]
    assert shared_face(a, c) is None
    assert Box.from_pairs([[0, 1], [2, 3]]).centre() == [0.5, 2.5]
    with pytest.raises(ValueError):
        Box([1], [0])


# --- events ------------------------------------------------------------------

def test_events_become_topics():
    out = []
    p = EventPublisher(lambda topic, text: out.append((topic, text)))
    viol = {"t": 0.5, "event": "violation", "x": ["p_robot_assm", "p_obs_wlkwy"], "y": ["move1"],
            "x_next": ["p_robot_assm", "p_obs_aisle"], "interrupted": "move1",
            "violated": [{"section": "ENV_TRANS_HARD", "line": 39, "text": "p_obs_wlkwy -> p_obs_wlkwy'"}]}
    for ev in (
        {"t": 0.3, "event": "skill_started", "skill": "move1", "primitive": "move_base", "path": ["assm"]},
        {"t": 0.4, "event": "skill_failed", "skill": "move1", "reason": "blocked"},
        viol,
        {"t": 0.5, "event": "relaxation", "relaxed": ["f"], "ms": 0.1},
        {"t": 0.5, "event": "realizability", "realizable": False, "ms": 2.0},
        {"t": 0.5, "event": "repair", "new_skills": [{"name": "move2", "path": ["robot: assm -> wlkwy"]}], "ms": 3},
        {"t": 0.5, "event": "recovery_timings", "relax_ms": 0.1, "repair_ms": 3.0},
        {"t": 7.0, "event": "run_finished", "status": "ok", "cycles": 1},
    ):
        if ev["event"] == "skill_started":
            p.executing(ev["skill"])  # the robot's execute, a reading before
        p.on_event(ev)
    by = {}
    for topic, text in out:
        by.setdefault(topic, []).append(text)
    assert len(by["events"]) == 8 and json.loads(by["events"][2]) == viol
    assert by["skill"] == ["move1", "", ""]
    v = json.loads(by["violation"][0])
    assert v["skill"] == "move1" and v["violated"][0]["text"] == "p_obs_wlkwy -> p_obs_wlkwy'"
    assert json.loads(by["new_skills"][0])["all"] == ["move2"]
    rec = json.loads(by["recovery"][0])
    assert rec["outcome"] == "repaired" and rec["new_skills"] == ["move2"] and rec["realizable"] is False
    assert rec["timings"] == {"relax_ms": 0.1, "repair_ms": 3.0}


def test_every_pose_type_gives_its_position_and_the_stamped_ones_their_frame():
    gm = pytest.importorskip("geometry_msgs.msg", reason="geometry_msgs is not installed (python3-geometry-msgs)")
    from mend_ros.ros_robot import _frame_of, _position

    p = gm.Point(1.0, 2.0, 3.0)
    msgs = {
        "geometry_msgs/Point": p,
        "geometry_msgs/PointStamped": gm.PointStamped(point=p),
        "geometry_msgs/Pose": gm.Pose(position=p),
        "geometry_msgs/PoseStamped": gm.PoseStamped(pose=gm.Pose(position=p)),
    }
    assert set(msgs) == mapping.POSE_TYPES
    for typ, msg in msgs.items():
        assert _position(msg, typ) == [1.0, 2.0, 3.0], typ
        if typ.endswith("Stamped"):
            msg.header.frame_id = "/map"
            assert _frame_of(msg, typ) == "map"
        else:
            assert _frame_of(msg, typ) is None
