#!/usr/bin/env python3
"""A fake robot on ROS 1 for a mend scenario: the world of
mend_ros.fake_world (the scenario's objects, base, arm and disturbances)
behind the interfaces a real robot has.

Publishes, every step of the scenario's `dt` (paced by the wall clock times
~time_scale; with /use_sim_time it also publishes /clock):
  /fake/<object>/pose      geometry_msgs/PoseStamped (frame ~frame)
  /fake/<object>/position  geometry_msgs/Point
  tf ~frame -> fake/<object>
  /fake/ee/pose            geometry_msgs/PoseStamped (when the scenario has an end effector)
  /fake/input/<name>       std_msgs/Bool, one per user input
  /fake/disturbance        std_msgs/String, the name of each disturbance fired
Serves:
  /move_base               move_base_msgs/MoveBaseAction (drives to target_pose)
  /pick, /place            mend_ros/ManipulationAction
  ~feasible                mend_ros/Feasible: a move between touching floor
                           regions whose target holds no obstacle; unknown
                           for anything else. Questions go to ~questions_log.
Listens to ~skill_topic (default /mend/skill): the skill mend executes,
which the disturbance triggers name; and to ~events_topic (/mend/events):
the world stands still until the run starts (~start_with_run, true), as the
simulator's does.

Params: ~scenario (required), ~frame (map), ~time_scale (1.0),
~questions_log (a JSON-lines file), ~servers (move_base,pick,place: the
action servers to start; leave one out to test a missing server).
"""

import json
import os
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

import actionlib  # noqa: E402
import rospy  # noqa: E402
import tf2_ros  # noqa: E402
from geometry_msgs.msg import Point, PoseStamped, TransformStamped  # noqa: E402
from move_base_msgs.msg import MoveBaseAction, MoveBaseResult  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_msgs.msg import Bool, String  # noqa: E402

from mend_ros import msggen  # noqa: E402
from mend_ros.fake_world import ScenarioFileError, World  # noqa: E402
from mend_ros.geometry import shared_face  # noqa: E402


class FakeRobot:
    def __init__(self, world, frame, time_scale, questions_log, servers):
        msggen.ensure()
        from mend_ros.msg import ManipulationAction
        from mend_ros.srv import Feasible

        self.w = world
        self.frame = frame
        self.time_scale = time_scale
        self.lock = threading.Lock()
        self.questions_log = questions_log
        self.sim_time = bool(rospy.get_param("/use_sim_time", False))
        self.clock = rospy.Publisher("/clock", Clock, queue_size=10) if self.sim_time else None
        self.pose_pubs = {o: rospy.Publisher(f"/fake/{o}/pose", PoseStamped, queue_size=10) for o in world.objects}
        self.point_pubs = {o: rospy.Publisher(f"/fake/{o}/position", Point, queue_size=10) for o in world.objects}
        self.ee_pub = rospy.Publisher("/fake/ee/pose", PoseStamped, queue_size=10) if world.has_ee else None
        self.input_pubs = {n: rospy.Publisher(f"/fake/input/{n}", Bool, queue_size=10, latch=True)
                           for n in world.inputs}
        self.disturbance_pub = rospy.Publisher("/fake/disturbance", String, queue_size=10, latch=True)
        self.tf = tf2_ros.TransformBroadcaster()
        rospy.Subscriber(rospy.get_param("~skill_topic", "/mend/skill"), String, self.on_skill, queue_size=10)
        # The simulator's world starts with the run; so does this one, else
        # a delayed disturbance (the user filling the cup 3 s in) would fire
        # before mend has even connected. Poses and /clock go out meanwhile.
        self.started = not rospy.get_param("~start_with_run", True)
        rospy.Subscriber(rospy.get_param("~events_topic", "/mend/events"), String, self.on_event, queue_size=100)
        self.servers = {}
        if "move_base" in servers:
            self.servers["/move_base"] = actionlib.SimpleActionServer("/move_base", MoveBaseAction, self.drive, False)
        if "pick" in servers:
            self.servers["/pick"] = actionlib.SimpleActionServer("/pick", ManipulationAction,
                                                                 lambda g: self.arm(True, g), False)
        if "place" in servers:
            self.servers["/place"] = actionlib.SimpleActionServer("/place", ManipulationAction,
                                                                  lambda g: self.arm(False, g), False)
        for s in self.servers.values():
            s.start()
        rospy.Service("~feasible", Feasible, self.feasible)

    def on_event(self, msg):
        if not self.started and json.loads(msg.data).get("event") == "run_started":
            rospy.loginfo("fake_robot: the run started; so does the world")
            self.started = True

    def on_skill(self, msg):
        with self.lock:
            self.w.announce_skill(msg.data)

    def _follow(self, server, motion, result):
        """Blocks (in actionlib's goal thread) until the motion ends or the
        goal is cancelled, and tells the client how it ended."""
        while not rospy.is_shutdown():
            with self.lock:
                if server.is_preempt_requested():
                    if self.w.motion is motion:
                        self.w.preempt()
                    server.set_preempted(result, "cancelled")
                    return
                state, message = motion.state, motion.message
            if state == "succeeded":
                server.set_succeeded(result)
                return
            if state == "aborted":
                if hasattr(result, "message"):
                    result.message = message
                server.set_aborted(result, message)
                return
            if state == "preempted":  # replaced by another goal of ours
                server.set_preempted(result, "replaced by another motion")
                return
            time.sleep(0.005)

    def drive(self, goal):
        p = goal.target_pose.pose.position
        frame = goal.target_pose.header.frame_id.lstrip("/")
        if frame not in ("", self.frame):
            self.servers["/move_base"].set_aborted(MoveBaseResult(), f"goal in frame `{frame}`, not `{self.frame}`")
            return
        with self.lock:
            m = self.w.start_drive([p.x, p.y])
        self._follow(self.servers["/move_base"], m, MoveBaseResult())

    def arm(self, pick, goal):
        from mend_ros.msg import ManipulationResult

        with self.lock:
            m = self.w.start_arm(pick, goal.object, goal.table)
        self._follow(self.servers["/pick" if pick else "/place"], m, ManipulationResult())

    def feasible(self, req):
        from mend_ros.srv import FeasibleResponse

        floors = self.w.floors()
        with self.lock:
            blocked = self.w.obstacle_regions()
        if req.object == self.w.robot and req.from_region in floors and req.to_region in floors:
            touch = shared_face(floors[req.from_region].box, floors[req.to_region].box) is not None
            free = req.to_region not in blocked
            r = FeasibleResponse(known=True, feasible=touch and free,
                                 reason="" if touch and free else ("blocked" if touch else "not adjacent"))
        else:
            r = FeasibleResponse(known=False, feasible=False, reason="the fake planner knows only base moves")
        if self.questions_log:
            with open(self.questions_log, "a") as f:
                f.write(json.dumps({"object": req.object, "from": req.from_region, "to": req.to_region,
                                    "known": r.known, "feasible": r.feasible}) + "\n")
        return r

    def publish(self, t):
        # With /use_sim_time the stamp is the clock just published: this
        # node's own rospy time lags behind it, and tf drops a transform
        # whose stamp repeats.
        now = rospy.Time.from_sec(t) if self.sim_time else rospy.Time.now()
        with self.lock:
            objects = {o: list(p) for o, p in self.w.objects.items()}
            ee = self.w.ee_pose()
            inputs = dict(self.w.inputs)
            fired, self.w.fired = self.w.fired, []
        for o, pose in objects.items():
            xyz = (pose + [0.0, 0.0, 0.0])[:3]
            ps = PoseStamped()
            ps.header.stamp, ps.header.frame_id = now, self.frame
            ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = xyz
            ps.pose.orientation.w = 1.0
            self.pose_pubs[o].publish(ps)
            self.point_pubs[o].publish(Point(*xyz))
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = now, self.frame, f"fake/{o}"
            t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
            t.transform.rotation.w = 1.0
            self.tf.sendTransform(t)
        if self.ee_pub is not None:
            ps = PoseStamped()
            ps.header.stamp, ps.header.frame_id = now, self.frame
            ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = (ee + [0.0, 0.0, 0.0])[:3]
            ps.pose.orientation.w = 1.0
            self.ee_pub.publish(ps)
        for n, v in inputs.items():
            self.input_pubs[n].publish(Bool(v))
        for t, name in fired:
            rospy.loginfo("fake_robot: world t=%.1f disturbance: %s", t, name)
            self.disturbance_pub.publish(String(name))

    def spin(self):
        period = self.w.dt / self.time_scale
        next_wall = time.monotonic()
        clock = 0.0  # /clock goes on while the world waits for the run
        while not rospy.is_shutdown():
            with self.lock:
                if self.started:
                    self.w.step()
                clock += self.w.dt
                t = clock
            if self.clock is not None:
                self.clock.publish(Clock(clock=rospy.Time.from_sec(t)))
            self.publish(t)
            next_wall += period
            time.sleep(max(0.0, next_wall - time.monotonic()))


def main():
    rospy.init_node("fake_robot")
    path = rospy.get_param("~scenario", None)
    if not path:
        rospy.logfatal("fake_robot: the ~scenario param (a scenario TOML) is required")
        return 64
    try:
        world = World(path)
    except (ScenarioFileError, ValueError) as e:
        rospy.logfatal("fake_robot: %s", e)
        return 64
    servers = [s for s in str(rospy.get_param("~servers", "move_base,pick,place")).split(",") if s]
    robot = FakeRobot(world, rospy.get_param("~frame", "map"), float(rospy.get_param("~time_scale", 1.0)),
                      rospy.get_param("~questions_log", ""), servers)
    rospy.loginfo("fake_robot: %s up (servers %s)", world.name, ",".join(servers))
    robot.spin()
    return 0


if __name__ == "__main__":
    sys.exit(main())
