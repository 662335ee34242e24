"""The execution loop from Python: the simulator, a Python robot object
speaking the protocol as methods, the log and report, a robot that fails,
and Ctrl-C."""

import _thread
import json
import threading
import time

import pytest

import mend
from conftest import DATA, EXAMPLES


class Forwarding:
    """A Python robot: every protocol call goes through Python dicts to a
    simulated world (mend.SimRobot), as a robot program would to its own."""

    def __init__(self, scenario):
        self.world = mend.SimRobot(scenario)
        self.calls = {"read": 0, "execute": 0, "stop": 0, "feasible": 0, "bye": []}

    def read(self):
        self.calls["read"] += 1
        return self.world.read()

    def execute(self, command):
        self.calls["execute"] += 1
        assert {"skill", "primitive", "definition"} <= set(command)
        self.world.execute(command)

    def stop(self):
        self.calls["stop"] += 1
        self.world.stop()

    def feasible(self, question):
        self.calls["feasible"] += 1
        return self.world.feasible(question)

    def bye(self, status):
        self.calls["bye"].append(status)


def story(events):
    """What the paper's factory run is about: each violation with its time,
    the assumptions it broke, and the skills its repair added."""
    out = []
    for e in events:
        if e["event"] == "violation":
            out.append((round(e["t"], 3), [v["text"] for v in e["violated"]]))
        elif e["event"] == "repair":
            out.append([s["name"] for s in e["new_skills"]])
    return out


FACTORY_STORY = [
    (3.5, ["p_stone_t0 -> p_stone_t0'"]),
    ["place4"],
    (11.7, ["!empty & empty' -> p_cup_t4"]),
    ["move3"],
    (21.4, ["p_cone_x3 -> p_cone_x3'"]),
    ["move4", "move5"],
]


@pytest.fixture(scope="module")
def factory():
    return mend.Scenario.load(EXAMPLES / "factory.toml")


@pytest.fixture(scope="module")
def sim_run(factory, tmp_path_factory):
    folder = tmp_path_factory.mktemp("sim")
    seen = []
    run = mend.Run(factory, "sim", log=folder / "run.jsonl", report=folder / "run.html", on_event=seen.append)
    return run, run.run(), folder, seen


def read_log(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_the_factory_tells_the_papers_story_on_the_simulator(sim_run):
    run, summary, folder, _ = sim_run
    assert (summary.status, summary.cycles, summary.violations) == ("timeout", 30, 3)
    assert summary.new_skills == ["place4", "move3", "move4", "move5"]
    assert summary.reason is None and len(summary.recovery_seconds) == 3
    assert summary.time == pytest.approx(900.1)
    assert story(run.events) == FACTORY_STORY


def test_the_log_and_report_are_the_clis(sim_run, cli, tmp_path):
    run, _, folder, seen = sim_run
    logged = read_log(folder / "run.jsonl")
    assert logged[0]["event"] == "run_started" and logged[-1]["event"] == "run_finished"
    assert logged == run.events == seen
    assert "<svg" in (folder / "run.html").read_text()
    assert (folder / "run.spec.1.structuredslugsplus").exists()
    cli("run", EXAMPLES / "factory.toml", "--log", tmp_path / "cli.jsonl")
    theirs = read_log(tmp_path / "cli.jsonl")
    # The same events in the same order at the same times; only wall-clock
    # figures (milliseconds) and the recorded paths differ.
    shape = lambda events: [(e["event"], round(e["t"], 6)) for e in events]  # noqa: E731
    assert shape(logged) == shape(theirs)
    assert story(logged) == story(theirs)


def test_a_python_robot_reproduces_the_simulators_story(factory, tmp_path):
    robot = Forwarding(factory)
    summary = mend.Run(factory, robot, log=tmp_path / "py.jsonl").run()
    assert (summary.status, summary.cycles, summary.violations) == ("timeout", 30, 3)
    assert summary.new_skills == ["place4", "move3", "move4", "move5"]
    logged = read_log(tmp_path / "py.jsonl")
    assert story(logged) == FACTORY_STORY
    assert robot.calls["read"] > 8000 and robot.calls["execute"] > 20
    assert robot.calls["bye"] == ["timeout"]
    assert any(e["event"] == "robot_said" and "Violation 1" in e["text"] for e in logged)


class Scripted:
    """Example 1's world through the protocol, with a fault injected at a chosen call."""

    def __init__(self, scenario, fail_at=None, fault=None):
        self.world = mend.SimRobot(scenario)
        self.reads = 0
        self.fail_at, self.fault = fail_at, fault
        self.stops = 0
        self.byes = []

    def read(self):
        self.reads += 1
        if self.reads == self.fail_at:
            return self.fault()
        return self.world.read()

    def execute(self, command):
        self.world.execute(command)

    def stop(self):
        self.stops += 1
        self.world.stop()

    def bye(self, status):
        self.byes.append(status)


@pytest.fixture(scope="module")
def example1():
    return mend.Scenario.load(EXAMPLES / "example1.toml")


def test_a_robot_that_raises_ends_the_run_with_a_complete_log(example1, tmp_path):
    def broken():
        raise ConnectionError("the arm controller died")

    log = tmp_path / "e.jsonl"
    robot = Scripted(example1, fail_at=20, fault=broken)
    with pytest.raises(mend.RobotError, match="the arm controller died") as raised:
        mend.Run(example1, robot, log=log).run()
    assert isinstance(raised.value.__cause__, ConnectionError)
    # The robot is still told to stop, and that the run is over.
    assert robot.stops >= 1 and robot.byes == ["error"]
    assert robot.world.read()["skill"]["status"] == "idle"
    events = read_log(log)
    failed = [e for e in events if e["event"] == "run_failed"]
    assert len(failed) == 1 and "ConnectionError: the arm controller died" in failed[0]["reason"]
    assert events[-1]["event"] == "run_finished" and events[-1]["status"] == "error"


def test_a_reading_that_is_not_json_data_ends_the_run(example1, tmp_path):
    with pytest.raises(mend.RobotError) as raised:
        mend.Run(example1, Scripted(example1, fail_at=3, fault=lambda: object())).run()
    assert isinstance(raised.value.__cause__, TypeError)


def test_bad_readings_are_skipped_as_from_any_robot(example1, tmp_path):
    robot = Scripted(example1, fail_at=5, fault=lambda: {"time": 0.1, "pose": {}, "skill": {"status": "idle"}})
    summary = mend.Run(example1, robot, log=tmp_path / "s.jsonl").run()
    assert summary.new_skills == ["move2"]
    skipped = [e for e in read_log(tmp_path / "s.jsonl") if e["event"] == "reading_skipped"]
    assert skipped and "pose" in skipped[0]["reason"]


def test_a_robot_needs_the_protocols_methods(example1):
    with pytest.raises(ValueError, match="no method execute"):
        mend.Run(example1, type("R", (), {"read": lambda self: {}})())
    with pytest.raises(ValueError, match="expected \"sim\""):
        mend.Run(example1, "simulator")
    with pytest.raises(ValueError, match="positive"):
        mend.Run(example1, until_time=-1)


def test_an_on_event_exception_is_raised_after_the_run(example1, tmp_path):
    def publisher(event):
        if event["event"] == "violation":
            raise RuntimeError("the topic is gone")

    with pytest.raises(RuntimeError, match="the topic is gone"):
        mend.Run(example1, log=tmp_path / "x.jsonl", on_event=publisher).run()
    assert read_log(tmp_path / "x.jsonl")[-1]["event"] == "run_finished"


def test_ctrl_c_during_a_run_interrupts_it_and_the_log_is_complete(example1, tmp_path):
    def ctrl_c():
        _thread.interrupt_main()
        time.sleep(0.5)  # the main thread sees it meanwhile
        return {"ok": False, "error": "interrupted"}

    log = tmp_path / "c.jsonl"
    robot = Scripted(example1, fail_at=10, fault=ctrl_c)
    with pytest.raises(KeyboardInterrupt):
        mend.Run(example1, robot, log=log).run()
    assert robot.byes == ["error"], "a run ended by Ctrl-C stops the robot"
    assert robot.world.read()["skill"]["status"] == "idle"
    events = read_log(log)
    assert events[-1]["event"] == "run_finished" and events[-1]["status"] == "error"


HARD = DATA / "benchmarks/slugs-generators/moving_obstacle_128x128_59glitches.structuredslugs"


def test_ctrl_c_stops_a_long_synthesis_promptly():
    spec = mend.Spec.load(HARD)  # Slugs does not solve it in a minute; mend takes 45 s
    timer = threading.Timer(0.5, _thread.interrupt_main)
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        spec.is_realizable()
    assert time.monotonic() - start < 10


def test_synthesis_releases_the_gil():
    spec = mend.Spec.load(HARD)
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1

    counter = threading.Thread(target=count)
    timer = threading.Timer(1.0, _thread.interrupt_main)
    counter.start()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            spec.is_realizable()
    finally:
        done.set()
        counter.join()
    # A pure-Python loop runs about a million times a second when it has the GIL.
    assert ticks > 100_000


def test_a_log_that_cannot_be_written_is_an_os_error_before_the_run(example1, tmp_path):
    robot = Scripted(example1)
    with pytest.raises(OSError):
        mend.Run(example1, robot, log=tmp_path / "no/such/folder/run.jsonl").run()
    assert robot.reads == 0


def test_the_simulator_robot_refuses_a_command_it_cannot_carry_out(example1):
    robot = mend.SimRobot(example1)
    with pytest.raises(ValueError, match="move_base needs \"regions\""):
        robot.execute({"skill": "move1", "primitive": "move_base"})
    with pytest.raises(ValueError, match="does not spell a \"place\" action"):
        robot.execute({"skill": "move1", "primitive": "place", "object": "obs"})
    with pytest.raises(ValueError, match="primitive"):
        robot.execute({"skill": "move1"})
