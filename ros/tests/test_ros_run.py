"""The mend node against a real ROS master: roscore on a free port, the
fake robot, the node as a process; Example 1 and the factory must recover
as they do on mend's simulator (the same violations, the same new skills),
and bad input must be reported by name before anything runs.

Skipped, saying why, without rospy, roscore or the mend package.
"""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest
import yaml
from conftest import EXAMPLES, HERE, PKG

try:
    import rospy  # noqa: F401
    import rosgraph
except ImportError:
    pytest.skip("rospy is not installed (Debian: python3-rospy, see ros/README)", allow_module_level=True)
if shutil.which("roscore") is None:
    pytest.skip("roscore is not installed (Debian: ros-core)", allow_module_level=True)
try:
    import mend
except ImportError:
    pytest.skip("the mend Python package is not installed (pip install ./python)", allow_module_level=True)

NODE = os.path.join(PKG, "scripts", "mend_node.py")
FAKE = os.path.join(PKG, "scripts", "fake_robot.py")
RECORDER = os.path.join(HERE, "ros_recorder.py")
EX1 = os.path.join(EXAMPLES, "example1.toml")
FACTORY = os.path.join(EXAMPLES, "factory.toml")
TOPICS = ["/mend/skill", "/mend/violation", "/mend/recovery", "/mend/new_skills", "/mend/events",
          "/fake/disturbance"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Procs:
    """Processes of one test, each in its own session so that a kill takes
    its children too; `stop()` ends every one and checks that none is
    left, whether the test passed or not."""

    def __init__(self, env, dir):
        self.env, self.dir, self.procs = env, dir, []

    def start(self, name, argv, **kw):
        out = open(os.path.join(self.dir, f"{name}.out"), "w")
        p = subprocess.Popen(argv, env=self.env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True,
                             stdin=subprocess.DEVNULL, **kw)
        p.name, p.out = name, out.name
        self.procs.append(p)
        return p

    def output(self, p):
        with open(p.out) as f:
            return f.read()

    def stop(self):
        for p in reversed(self.procs):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + 5
        for p in self.procs:
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        for p in self.procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)  # the group, in case a child outlived its parent
            except ProcessLookupError:
                pass
            p.wait(5)
        left = [p.name for p in self.procs if p.poll() is None]
        assert not left, f"left running: {left}"


def start_master(procs, home, sim_time=False):
    """roscore on a free port; returns the environment that reaches it."""
    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"),
               ROS_PACKAGE_PATH=os.path.dirname(PKG), PYTHONUNBUFFERED="1",
               MEND_ROS_MSG_CACHE=str(home / "msgs"),
               PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    procs.env = env
    core = procs.start("roscore", ["roscore", "-p", str(port)])
    m = rosgraph.Master("/mend_test", master_uri=uri)
    deadline = time.monotonic() + 20
    while not m.is_online():
        assert time.monotonic() < deadline, "roscore did not come up:\n" + procs.output(core)
        time.sleep(0.2)
    if sim_time:
        # Before any node starts: a node reads /use_sim_time once, at init.
        m.setParam("/use_sim_time", True)
    return env


@pytest.fixture(scope="module")
def master(tmp_path_factory):
    home = tmp_path_factory.mktemp("roshome")
    procs = Procs(None, str(home))
    yield start_master(procs, home)
    procs.stop()


@pytest.fixture
def procs(master, tmp_path):
    p = Procs(master, str(tmp_path))
    yield p
    p.stop()


def fake(procs, scenario, servers="move_base,pick,place", questions="/dev/null", time_scale=1.0):
    # Every private param is given: the master keeps them between tests.
    p = procs.start("fake_robot", [sys.executable, FAKE, f"_scenario:={scenario}", f"_servers:={servers}",
                                   f"_questions_log:={questions}", f"_time_scale:={time_scale}",
                                   "_start_with_run:=true"])
    wait_for(lambda: "up (servers" in procs.output(p), 15, lambda: "fake robot did not start:\n" + procs.output(p))
    return p


def recorder(procs, path):
    p = procs.start("recorder", [sys.executable, RECORDER, str(path)] + TOPICS)
    wait_for(lambda: "ready" in procs.output(p), 15, lambda: "recorder did not start:\n" + procs.output(p))
    time.sleep(0.3)  # the subscriptions reach the master
    return p


def node(procs, scenario, mapping, log, *extra):
    return procs.start("mend_node", [sys.executable, NODE, "--scenario", scenario, "--mapping", str(mapping),
                                     "--log", str(log), *extra])


def wait_for(cond, seconds, message):
    deadline = time.monotonic() + seconds
    while not cond():
        assert time.monotonic() < deadline, message()
        time.sleep(0.05)


def events(log):
    with open(log) as f:
        return [json.loads(line) for line in f if line.strip()]


def story(evs):
    """What must match the simulator: each violation's assumptions, each
    new skill's name and path, in order."""
    out = []
    for e in evs:
        if e["event"] == "violation":
            out.append(("violation", tuple(v["text"] for v in e["violated"])))
        elif e["event"] == "repair":
            out.extend(("new_skill", s["name"], tuple(s["path"])) for s in e["new_skills"])
    return out


def sim_run(scenario, tmp_path, **kw):
    log = tmp_path / "sim.jsonl"
    mend.Run(mend.Scenario.load(scenario), "sim", log=str(log), **kw).run()
    return events(log)


def assert_violations_on_time(evs, sim):
    """Each violation comes about when it does on the simulator: within a
    second plus 10 % (the ROS side adds a few round trips per skill and
    stops at each move_base goal), so a fake world that ran ahead of the
    run, or a trigger that fired late, is caught."""
    ours = [e["t"] for e in evs if e["event"] == "violation"]
    theirs = [e["t"] for e in sim if e["event"] == "violation"]
    assert len(ours) == len(theirs)
    for a, b in zip(ours, theirs):
        assert abs(a - b) <= 1.0 + 0.1 * b, (ours, theirs)


def recorded(path):
    out = {}
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            out.setdefault(r["topic"], []).append(r["data"])
    return out


def finish(procs, p, seconds):
    try:
        return p.wait(seconds)
    except subprocess.TimeoutExpired:
        pytest.fail(f"mend_node still running after {seconds} s:\n" + procs.output(p))


def test_example1_recovers_as_on_the_simulator(procs, tmp_path):
    questions = tmp_path / "questions.jsonl"
    fake(procs, EX1, questions=str(questions))
    rec = tmp_path / "topics.jsonl"
    recorder(procs, rec)
    log = tmp_path / "run.jsonl"
    p = node(procs, EX1, os.path.join(PKG, "config", "example1.yaml"), log, "--cycles", "1")
    assert finish(procs, p, 60) == 0, procs.output(p)
    evs = events(log)
    assert evs[-1] == {"t": evs[-1]["t"], "event": "run_finished", "status": "ok", "cycles": 1}
    sim = sim_run(EX1, tmp_path, cycles=1)
    assert_violations_on_time(evs, sim)
    want = story(sim)
    assert want == [("violation", ("p_obs_wlkwy -> p_obs_wlkwy'",)),
                    ("new_skill", "move2", ("robot: assm -> wlkwy", "robot: wlkwy -> load"))]
    assert story(evs) == want
    # move2 drove through the walkway into load, where the run ended.
    bases = [e["region"] for e in evs if e["event"] == "pose" and e["object"] == "robot"]
    assert "wlkwy" in bases and bases[-1] == "load" and "aisle" not in bases
    # Repair asked the mapping's planner service about move2's two moves.
    asked = [json.loads(line) for line in questions.read_text().splitlines()]
    assert {(q["from"], q["to"]) for q in asked} >= {("assm", "wlkwy"), ("wlkwy", "load")}
    time.sleep(0.5)  # the last messages reach the recorder
    topics = recorded(rec)
    assert topics["/fake/disturbance"] == ["the obstacle moves from the walkway into the aisle"]
    assert [s for s in topics["/mend/skill"] if s] == ["move1", "move2"]
    [v] = [json.loads(t) for t in topics["/mend/violation"]]
    assert v["skill"] == "move1" and v["violated"][0]["text"] == "p_obs_wlkwy -> p_obs_wlkwy'"
    [r] = [json.loads(t) for t in topics["/mend/recovery"]]
    assert r["outcome"] == "repaired" and r["new_skills"] == ["move2"] and r["realizable"] is False
    assert json.loads(topics["/mend/new_skills"][-1])["all"] == ["move2"]
    assert len(topics["/mend/events"]) == len(evs), "every logged event is published"


@pytest.fixture
def sim_time_procs(tmp_path):
    """A master of its own with /use_sim_time: the fake robot publishes
    /clock at twice the wall clock's pace, as a simulator would."""
    procs = Procs(None, str(tmp_path))
    start_master(procs, tmp_path / "roshome", sim_time=True)
    yield procs
    procs.stop()


def test_factory_recovers_three_times_as_on_the_simulator(sim_time_procs, tmp_path):
    procs = sim_time_procs
    fake(procs, FACTORY, time_scale=2.0)
    rec = tmp_path / "topics.jsonl"
    recorder(procs, rec)
    log = tmp_path / "run.jsonl"
    report = tmp_path / "run.html"
    p = node(procs, FACTORY, os.path.join(PKG, "config", "factory.yaml"), log, "--cycles", "2",
             "--report", str(report))
    assert finish(procs, p, 150) == 0, procs.output(p)
    evs = events(log)
    assert evs[-1]["event"] == "run_finished" and evs[-1]["status"] == "ok" and evs[-1]["cycles"] == 2
    sim = sim_run(FACTORY, tmp_path, cycles=2)
    assert_violations_on_time(evs, sim)
    want = story(sim)
    assert [s[1] for s in want if s[0] == "new_skill"] == ["place4", "move3", "move4", "move5"]
    assert len([s for s in want if s[0] == "violation"]) == 3
    assert story(evs) == want
    assert report.stat().st_size > 0
    time.sleep(0.5)
    topics = recorded(rec)
    assert len(topics["/mend/violation"]) == 3 and len(topics["/mend/recovery"]) == 3
    assert json.loads(topics["/mend/new_skills"][-1])["all"] == ["place4", "move3", "move4", "move5"]
    started = [s for s in topics["/mend/skill"] if s]
    assert started[:3] == ["pick3", "pick3", "place4"] and "move5" in started
    assert [d for d in topics["/fake/disturbance"] if d.startswith("Violation")] == [
        "Violation 1: the stone is moved from t0 to t3 as pick3 starts",
        "Violation 2: the cup becomes empty while the base is in x2 during move2",
        "Violation 3: the cone is moved from x3 to x2 while the base is still in x4 during move2"]


def mapping_with(tmp_path, name, change):
    with open(os.path.join(PKG, "config", f"{name}.yaml")) as f:
        m = yaml.safe_load(f)
    change(m)
    path = tmp_path / f"{name}-changed.yaml"
    path.write_text(yaml.safe_dump(m))
    return path


def refused(procs, p, seconds):
    t0 = time.monotonic()
    code = finish(procs, p, seconds + 10)
    return code, time.monotonic() - t0, procs.output(p)


def test_a_topic_nobody_publishes_is_named_within_the_timeout(procs, tmp_path):
    fake(procs, EX1)

    def change(m):
        m["ready_timeout"] = 2.0
        m["objects"]["obs"] = {"topic": "/nobody/publishes/this"}

    log = tmp_path / "run.jsonl"
    code, took, out = refused(procs, node(procs, EX1, mapping_with(tmp_path, "example1", change), log), 2.0)
    assert code == 69, out
    assert problems(out) == ["objects.obs: nobody publishes /nobody/publishes/this "
                             "(set its `type` to wait for messages anyway)"]
    assert took < 2.0 + 8, took  # the node's own start-up is the rest
    assert not log.exists(), "nothing ran"


def problems(out):
    """The lines under the node's "not ready after 2 s:"."""
    assert "not ready after 2 s:" in out, out
    return [line.strip() for line in out.split("not ready after 2 s:", 1)[1].splitlines() if line.strip()]


def test_a_typed_topic_without_messages_and_a_missing_planner_are_named(procs, tmp_path):
    fake(procs, EX1)

    def change(m):
        m["ready_timeout"] = 2.0
        m["objects"]["obs"] = {"topic": "/nobody/publishes/this", "type": "geometry_msgs/Point"}
        m["planner"] = "/no/planner"

    log = tmp_path / "run.jsonl"
    code, took, out = refused(procs, node(procs, EX1, mapping_with(tmp_path, "example1", change), log), 2.0)
    assert code == 69, out
    assert problems(out) == ["objects.obs: no message on /nobody/publishes/this within 2 s (nobody publishes it)",
                             "planner: service /no/planner is not up"]


def test_an_action_server_that_is_not_up_is_named(procs, tmp_path):
    fake(procs, EX1, servers="pick,place")
    log = tmp_path / "run.jsonl"
    mapping = mapping_with(tmp_path, "example1", lambda m: m.update(ready_timeout=2.0))
    code, took, out = refused(procs, node(procs, EX1, mapping, log), 2.0)
    assert code == 69, out
    assert problems(out) == ["actions.move_base: action server /move_base is not up"]
    assert not log.exists()


@pytest.mark.parametrize("scenario, name, running, silent", [
    (EX1, "example1", "move2", ["tf frame fake/robot"]),          # the base from tf
    (FACTORY, "factory", "pick3", ["/fake/base/pose", "/fake/ee/pose"]),  # base and end effector from topics
], ids=["example1-tf", "factory-topics"])
def test_a_robot_that_dies_mid_run_ends_the_run_with_status_error_and_a_complete_log(procs, tmp_path, scenario,
                                                                                     name, running, silent):
    robot = fake(procs, scenario)
    log = tmp_path / "run.jsonl"
    mapping = mapping_with(tmp_path, name, lambda m: m.update(read_timeout=1.5))
    p = node(procs, scenario, mapping, log, "--cycles", "1")
    wait_for(lambda: log.exists() and f'"skill":"{running}"' in log.read_text(), 30, lambda: procs.output(p))
    os.killpg(robot.pid, signal.SIGKILL)
    t0 = time.monotonic()
    code = finish(procs, p, 20)
    took = time.monotonic() - t0
    out = procs.output(p)
    assert code == 1, out
    assert took < 2 * 1.5 + 3, took  # a stale source is waited for at most read_timeout twice
    evs = events(log)
    assert evs[-1]["event"] == "run_finished" and evs[-1]["status"] == "error", evs[-3:]
    [failed] = [e for e in evs if e["event"] == "run_failed"]
    assert f"no news for 1.5 s from {', '.join(silent)}" in failed["reason"], failed
    assert "robot error" in out


def test_the_launch_file_runs_example1_with_the_fake_robot(master, tmp_path):
    # Its own master: roslaunch starts one on a port where none runs, and
    # the params the launch file sets do not outlive it.
    port = free_port()
    env = dict(master, ROS_MASTER_URI=f"http://127.0.0.1:{port}")
    procs = Procs(env, str(tmp_path))
    log = tmp_path / "launch.jsonl"
    try:
        p = procs.start("roslaunch", ["roslaunch", "-p", str(port), "mend_ros", "mend.launch", "fake:=true",
                                      f"scenario:={EX1}", f"mapping:={os.path.join(PKG, 'config', 'example1.yaml')}",
                                      "cycles:=1", f"log:={log}"])
        finish(procs, p, 90)
        evs = events(log)
        assert evs[-1]["event"] == "run_finished" and evs[-1]["status"] == "ok", procs.output(p)
        assert [s[1] for s in story(evs) if s[0] == "new_skill"] == ["move2"]
    finally:
        procs.stop()


def test_a_bad_mapping_is_refused_naming_the_key(procs, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects:\n  robot: {tf: fake/robot}\n  obs: {topic: /x, typo: 1}\nactions: {move_base: /move_base}\n")
    code, took, out = refused(procs, node(procs, EX1, bad, tmp_path / "run.jsonl"), 0)
    assert code == 64, out
    assert f"{bad}: objects.obs.typo: unknown key" in out


def test_poses_in_another_frame_are_refused_not_transformed(procs, tmp_path):
    fake(procs, FACTORY)

    def change(m):
        m["ready_timeout"] = 2.0
        m["frame"] = "odom"

    code, took, out = refused(procs, node(procs, FACTORY, mapping_with(tmp_path, "factory", change),
                                          tmp_path / "run.jsonl"), 2.0)
    assert code == 69, out
    got = problems(out)
    assert "objects.base: /fake/base/pose is in frame `map`, the mapping's frame is `odom`" in got
    assert "objects.block: no transform odom -> fake/block within 2 s" in got
    assert not any(p.startswith("objects.stone") for p in got), "a Point has no frame to check"


def test_no_master_is_reported_not_waited_for_for_ever(master, tmp_path):
    env = dict(master, ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    procs = Procs(env, str(tmp_path))
    try:
        code, took, out = refused(procs, node(procs, EX1, os.path.join(PKG, "config", "example1.yaml"),
                                              tmp_path / "run.jsonl"), 5.0)
        assert code == 69, out
        assert f"no ROS master at {env['ROS_MASTER_URI']} after 5 s" in out
    finally:
        procs.stop()


def test_contradicting_options_are_a_usage_error(procs, tmp_path):
    p = node(procs, EX1, os.path.join(PKG, "config", "example1.yaml"), tmp_path / "run.jsonl",
             "--until-time", "4", "--cycles", "1")
    code, took, out = refused(procs, p, 0)
    assert code == 64, out
    assert "--until-time and --cycles exclude each other" in out
