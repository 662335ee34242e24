"""The recovery stages on the paper's cases: the monitor names the violated
assumption, relaxation admits the step, repair finds the paper's skills,
and a whole recovery gives what `mend recover` gives, byte for byte."""

import json

import pytest

import mend
from conftest import DATA, EXAMPLES

EXAMPLE1 = DATA / "recover/example1.structuredslugsplus"


def step(name):
    return json.loads((DATA / "recover" / name).read_text())


@pytest.fixture(scope="module")
def factory():
    scenario = mend.Scenario.load(EXAMPLES / "factory.toml")
    return scenario, scenario.compile()


def test_the_monitor_names_the_violated_assumption():
    spec = mend.Spec.load(EXAMPLE1)
    t = step("example1_violation.json")
    violated = mend.Monitor(spec).check(t["x"], t["y"], t["x_next"])
    assert [a.text for a in violated] == ["p_obs_wlkwy -> p_obs_wlkwy'"]
    a = violated[0]
    assert (a.section, a.kind) == ("ENV_TRANS_HARD", "hard")
    assert a.line is not None and "p_obs_wlkwy -> p_obs_wlkwy'" in EXAMPLE1.read_text().splitlines()[a.line - 1]


def test_the_monitor_takes_sets_lists_and_dicts():
    spec = mend.Spec.load(EXAMPLE1)
    monitor = mend.Monitor(spec)
    t = step("example1_violation.json")
    as_dicts = [{name: True for name in part} for part in (t["x"], t["y"], t["x_next"])]
    as_sets = [set(part) for part in (t["x"], t["y"], t["x_next"])]
    texts = lambda found: [a.text for a in found]  # noqa: E731
    assert texts(monitor.check(*as_dicts)) == texts(monitor.check(*as_sets)) == texts(monitor.check(*t.values()))
    # The step before the obstacle moves is admitted.
    assert monitor.check(t["x"], t["y"], t["x"]) == []
    assert len(monitor.assumptions) > 1


def test_the_monitor_refuses_unknown_and_misplaced_names():
    monitor = mend.Monitor(mend.Spec.load(EXAMPLE1))
    with pytest.raises(ValueError, match="not declared"):
        monitor.check(["p_robot_mars"], [], [])
    with pytest.raises(ValueError, match="is an output"):
        monitor.check(["move1"], [], [])
    with pytest.raises(TypeError, match="set or list"):
        monitor.check("p_robot_assm", [], [])


def test_relaxation_admits_the_step_and_reorders_the_goals(factory):
    _, spec = factory
    t = step("factory_violation1.json")
    r = mend.relax(spec, t, rank=1)
    assert r.relaxed == ["p_stone_t0 -> p_stone_t0'"]
    assert r.rotation == 1
    assert mend.Monitor(r.spec).check(t["x"], t["y"], t["x_next"]) == []
    assert mend.Monitor(spec).check(t["x"], t["y"], t["x_next"]) != []


def test_repair_finds_place4_for_violation_1(factory):
    scenario, spec = factory
    relaxed = mend.relax(spec, step("factory_violation1.json")).spec
    assert not relaxed.is_realizable("cooperative")
    repaired = mend.repair(relaxed, scenario=scenario)
    assert [(s.name, s.path) for s in repaired.skills] == [("place4", ["block: ee -> t0"])]
    skill = repaired.skills[0]
    assert (skill.skill_type, skill.primitive, skill.derived_from) == ("manipulation", "dropoff", "place3")
    assert skill.to_dict()["name"] == "place4"
    assert repaired.spec.is_realizable("cooperative")
    assert "place4" in repaired.spec.outputs


def test_the_feasibility_callable_is_asked_and_obeyed(factory):
    scenario, spec = factory
    relaxed = mend.relax(spec, step("factory_violation1.json")).spec
    asked = []

    def planner(skill, move):
        asked.append(move["description"])
        return move["description"] != "block: ee -> t0"

    try:
        found = mend.repair(relaxed, feasible=planner, scenario=scenario)
        paths = [s.path for s in found.skills]
    except mend.Unrecoverable:
        paths = []
    assert "block: ee -> t0" in asked
    assert ["block: ee -> t0"] not in paths


def test_an_exception_in_the_feasibility_callable_reaches_the_caller(factory):
    scenario, spec = factory
    relaxed = mend.relax(spec, step("factory_violation1.json")).spec

    def broken(skill, move):
        raise RuntimeError("the planner is down")

    with pytest.raises(RuntimeError, match="the planner is down"):
        mend.repair(relaxed, feasible=broken, scenario=scenario)


def test_recovery_of_violation_1_is_byte_identical_to_the_cli(cli, factory, tmp_path):
    scenario, _ = factory
    spec_file = tmp_path / "factory.structuredslugsplus"
    cli("compile", EXAMPLES / "factory.toml", "-o", spec_file)
    triplet = DATA / "recover/factory_violation1.json"
    cli_strategy, cli_spec = tmp_path / "s.json", tmp_path / "next.structuredslugsplus"
    cli("recover", spec_file, "--triplet", triplet, "--scenario", EXAMPLES / "factory.toml",
        "--strategy-out", cli_strategy, "-o", cli_spec)

    r = mend.recover(mend.Spec.load(spec_file), step("factory_violation1.json"), scenario=scenario)
    assert r.outcome == "repaired"
    assert [s.name for s in r.new_skills] == ["place4"]
    assert [a.text for a in r.violated] == ["p_stone_t0 -> p_stone_t0'"]
    assert r.strategy.to_slugs_json() == cli_strategy.read_text()
    assert r.spec.to_string("structuredslugsplus") == cli_spec.read_text()
    assert set(r.timings) == {"monitor", "relax", "realizability", "repair", "resynthesis", "verify", "total"}
    assert r.timings["total"] > 0


def test_violations_1_2_3_in_sequence(factory):
    scenario, spec = factory
    names = []
    for n in (1, 2, 3):
        r = mend.recover(spec, step(f"factory_violation{n}.json"), scenario=scenario)
        names.append([s.name for s in r.new_skills])
        spec = r.spec
    assert names == [["place4"], ["move3"], ["move4", "move5"]]


def test_a_step_that_violates_nothing_is_refused():
    spec = mend.Spec.load(EXAMPLE1)
    t = step("example1_violation.json")
    with pytest.raises(ValueError, match="violat"):
        mend.recover(spec, (t["x"], t["y"], t["x"]))
    with pytest.raises(ValueError, match="x_next"):
        mend.recover(spec, {"x": t["x"], "y": t["y"]})


def test_an_unrecoverable_violation_raises_with_its_reason():
    scenario = mend.Scenario.load(DATA / "run/example1_unrecoverable.toml")
    spec = scenario.compile()
    x = {"p_robot_assm", "p_obs_wlkwy"}
    x_next = {"p_robot_assm", "p_obs_assm"}  # the obstacle moves into the robot's own region
    strategy = spec.synthesize("cooperative")
    y = {k for k, v in strategy[0].outputs.items() if v} or {"move1"}
    with pytest.raises(mend.Unrecoverable) as raised:
        mend.recover(spec, (x, y, x_next), scenario=scenario)
    assert raised.value.reason
    assert raised.value.reason in str(raised.value)
