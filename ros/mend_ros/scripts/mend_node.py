#!/usr/bin/env python3
"""mend's run loop (Algorithm 1: monitor, relax, repair, resynthesize) on a
ROS 1 robot, through the `mend` Python package.

    mend_node.py --scenario S.toml --mapping M.yaml [--log L.jsonl] [--report R.html]
                 [--until-time T | --cycles N] [--progress-timeout S]

Each option may be given as a private param instead (~scenario, ~mapping,
~log, ~report, ~until_time, ~cycles, ~progress_timeout); an option given on
the command line wins. Publishes ~skill, ~violation, ~recovery,
~new_skills and ~events (std_msgs/String; see mend_ros/events.py).

Exit codes, as `mend run`'s: 0 done (cycles or time limit reached), 1 an
error (the robot gone, a refused command), 2 unrecoverable, 3 stalled; and
64 for bad arguments, a bad mapping or scenario, 69 when a topic, frame,
action server or service of the mapping is not up within its ready_timeout
(each is named) or no ROS master answers within 5 s, 130 when interrupted
while waiting for them. Nothing is run then.
"""

import argparse
import os
import signal
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

EXIT = {"done": 0, "ok": 0, "timeout": 0, "unrecoverable": 2, "stalled": 3}


def die(code, text):
    print(f"mend_node: {text}", file=sys.stderr, flush=True)
    return code


class Parser(argparse.ArgumentParser):
    def error(self, message):
        # 64, as mend's own CLI: argparse's 2 would read as "unrecoverable".
        self.print_usage(sys.stderr)
        sys.exit(die(64, message))


def options(argv):
    import rospy

    p = Parser(prog="mend_node.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario")
    p.add_argument("--mapping")
    p.add_argument("--log")
    p.add_argument("--report")
    p.add_argument("--until-time", type=float)
    p.add_argument("--cycles", type=int)
    p.add_argument("--progress-timeout", type=float)
    args = p.parse_args(rospy.myargv(argv)[1:])
    for key in ("scenario", "mapping", "log", "report", "until_time", "cycles", "progress_timeout"):
        if getattr(args, key) is None:
            v = rospy.get_param("~" + key, None)
            # roslaunch passes "" for an arg left empty: the same as absent.
            setattr(args, key, None if v == "" else v)
    if args.until_time is not None and args.cycles is not None:
        p.error("--until-time and --cycles exclude each other")
    if not args.scenario or not args.mapping:
        p.error("--scenario and --mapping (or ~scenario and ~mapping) are required")
    return args


MASTER_WAIT = 5.0


def wait_for_listeners(pubs, seconds=2.0):
    """Gives each subscriber the master already knows of (a monitor started
    before the node) up to `seconds` to connect, so that it sees the run
    from its first event; later subscribers get the latched topics only."""
    import rosgraph
    import rospy

    try:
        _, subscribed, _ = rosgraph.Master(rospy.get_name()).getSystemState()
    except Exception:  # the master gone: nobody to wait for
        return
    others = {t: [n for n in nodes if n != rospy.get_name()] for t, nodes in subscribed}
    deadline = time.monotonic() + seconds
    for pub in pubs.values():
        want = len(others.get(pub.resolved_name, []))
        while pub.get_num_connections() < want and time.monotonic() < deadline:
            time.sleep(0.01)


def main(argv):
    import rosgraph
    import rospy

    # init_node waits for a master for ever, retrying in silence: a node
    # started without one says so and exits instead.
    deadline = time.monotonic() + MASTER_WAIT
    while not rosgraph.is_master_online():
        if time.monotonic() > deadline:
            return die(69, f"no ROS master at {rosgraph.get_master_uri()} after {MASTER_WAIT:g} s")
        time.sleep(0.2)
    # No rospy signal handlers: the run loop is in mend (Rust), which calls
    # back into Python only at robot methods; a signal sets a flag that the
    # next read turns into the end of the run, so the log is complete.
    rospy.init_node("mend", disable_signals=True)
    args = options(argv)
    import mend

    from mend_ros import mapping as mapping_mod
    from mend_ros import msggen
    from mend_ros.events import EventPublisher
    from mend_ros.ros_robot import NotReady, RosRobot
    from mend_ros.scenario_info import ScenarioInfo

    try:
        sc = mend.Scenario.load(args.scenario)
    except (mend.ScenarioError, mend.MendError, OSError) as e:
        return die(64, f"scenario {args.scenario}: {e}")
    try:
        m = mapping_mod.load(args.mapping)
        info = ScenarioInfo.from_mend(sc)
        m.check(info)
    except mapping_mod.MappingError as e:
        return die(64, str(e))
    msggen.ensure()

    from std_msgs.msg import String

    pubs = {t: rospy.Publisher("~" + t, String, queue_size=100, latch=t in ("skill", "new_skills"))
            for t in ("skill", "violation", "recovery", "new_skills", "events")}
    publisher = EventPublisher(lambda topic, text: pubs[topic].publish(String(text)))
    robot = RosRobot(info, m, on_status=lambda text: rospy.logdebug("mend_node: %s", text),
                     on_execute=publisher.executing)
    try:
        robot.connect()
    except NotReady as e:
        return die(69, f"{args.mapping}: {e}")
    except KeyboardInterrupt:  # Ctrl-C while waiting for the robot: nothing ran
        return die(130, "interrupted while waiting for the robot")

    wait_for_listeners(pubs)

    def on_signal(signum, frame):
        robot.interrupt(f"interrupted by signal {signum}")

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)

    kw = {"log": args.log, "report": args.report, "on_event": publisher.on_event}
    if args.until_time is not None:
        kw["until_time"] = float(args.until_time)
    if args.cycles is not None:
        kw["cycles"] = int(args.cycles)
    if args.progress_timeout is not None:
        kw["progress_timeout"] = float(args.progress_timeout)
    rospy.loginfo("mend_node: running %s on ROS (mapping %s)", sc.name, args.mapping)
    try:
        summary = mend.Run(sc, robot, **kw).run()
    except mend.RobotError as e:
        return die(1, f"the run ended on a robot error: {e}")
    except mend.MendError as e:
        return die(1, f"the run failed: {e}")
    finally:
        # After a robot error mend no longer talks to the robot, so the
        # goal in flight is cancelled here: a base must not drive on.
        robot.stop()
        rospy.signal_shutdown("run over")
    print(f"mend_node: {summary.status}: {summary.cycles} cycles, {summary.violations} violations, new skills "
          f"{', '.join(summary.new_skills) or 'none'}, {summary.time:.1f} s", flush=True)
    return EXIT.get(summary.status, 1)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
