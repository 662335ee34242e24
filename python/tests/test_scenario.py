"""Scenarios: loading with positions in errors, compiling as `mend compile`
does, and grounding poses into propositions."""

import pytest

import mend
from conftest import DATA, EXAMPLES


def test_example1_reads_as_written():
    s = mend.Scenario.load(EXAMPLES / "example1.toml")
    assert s.name == "example1"
    assert s.regions["assm"] == ([4.0, 0.0], [6.0, 2.0])
    assert list(s.regions) == ["assm", "aisle", "wlkwy", "load"]
    assert s.region_types["load"] == "mobile"
    robot = next(o for o in s.objects if o["name"] == "robot")
    assert (robot["category"], robot["type"], robot["initial"]) == ("controllable", "mobile", [5.0, 1.0])
    [move1] = s.skills
    assert (move1.name, move1.skill_type, move1.primitive) == ("move1", "mobile", "move_base")
    assert move1.initial == [{"p_robot_assm"}]
    assert move1.finals == [{"p_robot_load"}]
    assert move1.steps[0] == ({"p_robot_assm"}, [{"p_robot_aisle"}])


def test_the_factory_has_its_user_input():
    s = mend.Scenario.load(EXAMPLES / "factory.toml")
    assert s.inputs == {"empty": True}
    assert "ee" in s.region_types and "ee" not in s.regions


def test_compile_writes_what_mend_compile_writes(cli, tmp_path):
    for name in ("example1.toml", "factory.toml"):
        out = tmp_path / (name + ".structuredslugsplus")
        cli("compile", EXAMPLES / name, "-o", out)
        scenario = mend.Scenario.load(EXAMPLES / name)
        assert scenario.compiled_text() == out.read_text()
        again = mend.Spec.parse(out.read_text())
        assert scenario.compile().to_string() == again.to_string()


def test_poses_ground_to_the_initial_state():
    s = mend.Scenario.load(EXAMPLES / "example1.toml")
    assert s.ground({"objects": {"robot": [5.0, 1.0], "obs": [3.8, 0.5]}}) == {"p_robot_assm", "p_obs_wlkwy"}
    with pytest.raises(ValueError):
        s.ground({"objects": {"robot": [50.0, 1.0], "obs": [3.8, 0.5]}})
    with pytest.raises(ValueError, match="unknown field"):
        s.ground({"object": {}})


def test_the_env_repair_folder_loads():
    s = mend.Scenario.load(DATA / "fixtures/env_repair/three_violations/files.json")
    assert s.compile().is_realizable("standard")


def test_scenario_errors_carry_the_file_and_line():
    with pytest.raises(mend.ScenarioError) as raised:
        mend.Scenario.load(DATA / "scenarios/not_adjacent.toml")
    e = raised.value
    assert e.file.endswith("not_adjacent.toml")
    assert isinstance(e.line, int) and e.line > 0
    assert e.column is None
    assert e.message and e.message in str(e)
    with pytest.raises(mend.ScenarioError) as raised:
        mend.Scenario.parse("[scenario]\nname = \n", file="inline.toml")
    assert (raised.value.file, raised.value.line) == ("inline.toml", 2)
    with pytest.raises(FileNotFoundError):
        mend.Scenario.load(DATA / "scenarios/missing.toml")
