"""`RosRobot`: the robot methods of the `mend` package (`read`, `execute`,
`stop`, `feasible`, `bye`; README "Driving a real robot") on ROS 1.

- Poses come from topics (geometry_msgs PoseStamped, Pose, PointStamped,
  Point) or from tf frames (the frame's origin in the mapping's `frame`);
  user inputs from std_msgs/Bool topics.
- A `move_base` skill is a move_base_msgs/MoveBaseAction goal per region of
  its route after the first (where the base is), each at the region's
  centre, sent when the previous one succeeded; a pick or a place is one
  mend_ros/ManipulationAction goal to the pick or the place server.
- `read()` returns at the next tick of `rate` in ROS time (so a simulator's
  /clock paces it), with `time` = ROS seconds since `connect()`. Waiting is
  bounded in wall time: when the clock stops, or a live source (see
  mapping.py) sends nothing for `read_timeout` s, `read()` raises
  `RobotGone` naming what went quiet, and the run ends with status error.
- `feasible()` asks the mapping's planner service (mend_ros/Feasible) and
  gives None (mend then judges from the geometry) when there is none, when
  it cannot tell, or when it does not answer within `read_timeout`.

Every method is called from mend's run loop (one thread); ROS callbacks
come on rospy's threads, so shared state is behind one lock.
"""

import threading
import time

from .mapping import BOOL_TYPE, POSE_TYPES


class NotReady(RuntimeError):
    """Sources or servers that did not come up within the ready timeout;
    `.problems` names each."""

    def __init__(self, problems, timeout):
        self.problems = problems
        super().__init__(f"not ready after {timeout:g} s:\n  " + "\n  ".join(problems))


class RobotGone(RuntimeError):
    pass


def _msg_class(type_name):
    pkg, name = type_name.split("/")
    mod = __import__(f"{pkg}.msg", fromlist=[name])
    return getattr(mod, name)


def _position(msg, type_name):
    """x, y, z of a pose message."""
    if type_name == "geometry_msgs/PoseStamped":
        p = msg.pose.position
    elif type_name == "geometry_msgs/Pose":
        p = msg.position
    elif type_name == "geometry_msgs/PointStamped":
        p = msg.point
    else:
        p = msg
    return [p.x, p.y, p.z]


def _frame_of(msg, type_name):
    return msg.header.frame_id.lstrip("/") if type_name.endswith("Stamped") else None


class _Latest:
    """The last value of a source and when (wall clock) it last changed."""

    def __init__(self):
        self.value = None
        self.wall = None
        self.stamp = None
        self.error = None


class RosRobot:
    def __init__(self, info, mapping, on_status=None, on_execute=None):
        import rospy

        self.rospy = rospy
        self.info = info
        self.m = mapping
        self.lock = threading.Lock()
        self.latest = {id(s): _Latest() for s in mapping.sources()}
        self.subs = []
        self.clients = {}
        self.tf_buffer = None
        self.planner = None
        self.t0 = None
        self.next_tick = None
        self.last_time = None
        self.on_status = on_status or (lambda text: None)
        self.on_execute = on_execute or (lambda name: None)
        # The skill: its name, status, reason, and a generation that grows
        # with every execute/stop, so that a late callback of a goal
        # cancelled before is recognised and dropped.
        self.skill = {"name": None, "status": "idle"}
        self.gen = 0
        self.goals = []  # (client name, goal) still to send for the skill
        self.active = None  # the goal handle in flight
        self.notes = []  # text for the next reading's events
        self.interrupted = None

    # --- start -----------------------------------------------------------
    def connect(self):
        rospy = self.rospy
        import actionlib

        timeout = self.m.ready_timeout
        deadline = time.monotonic() + timeout
        problems = []
        # Everything is waited for together, up to one deadline: a topic
        # whose type the mapping leaves to the master is subscribed once a
        # publisher announces it.
        unsubscribed = [s for s in self.m.sources() if s.tf is None]
        self._subscribe_announced(unsubscribed, problems)
        if any(s.tf is not None for s in self.m.sources()):
            import tf2_ros

            self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(10.0))
            self._tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        from move_base_msgs.msg import MoveBaseAction

        from mend_ros.msg import ManipulationAction
        from mend_ros.srv import Feasible

        kinds = {"move_base": MoveBaseAction, "pick": ManipulationAction, "place": ManipulationAction}
        for p, name in self.m.actions.items():
            self.clients[p] = actionlib.ActionClient(name, kinds[p])
        waiting = True
        while waiting and time.monotonic() < deadline:
            waiting = bool(unsubscribed)
            if unsubscribed:
                self._subscribe_announced(unsubscribed, problems)
            for s in self.m.sources():
                if s.tf is not None:
                    self._poll_tf(s)
                with self.lock:
                    if self.latest[id(s)].value is None and not any(p.startswith(s.key + ":") for p in problems):
                        waiting = True
            for p, c in self.clients.items():
                if not c.wait_for_server(rospy.Duration(0.05)):
                    waiting = True
            if self.m.planner and self.planner is None:
                try:
                    rospy.wait_for_service(self.m.planner, timeout=0.05)
                    self.planner = rospy.ServiceProxy(self.m.planner, Feasible)
                except rospy.ROSException:
                    waiting = True
            if waiting:
                time.sleep(0.05)
        announced = self._announced_topics()
        for s in unsubscribed:
            problems.append(f"{s.key}: nobody publishes {s.topic} (set its `type` to wait for messages anyway)")
        for s in self.m.sources():
            with self.lock:
                got = self.latest[id(s)]
                if any(p.startswith(s.key + ":") for p in problems):
                    continue
                if got.error:
                    problems.append(f"{s.key}: {got.error}")
                elif got.value is None and s.topic:
                    nobody = "" if s.topic in announced else " (nobody publishes it)"
                    problems.append(f"{s.key}: no message on {s.topic} within {timeout:g} s{nobody}")
                elif got.value is None:
                    problems.append(f"{s.key}: no transform {self.m.frame} -> {s.tf} within {timeout:g} s")
        for p, c in self.clients.items():
            if not c.wait_for_server(rospy.Duration(0.01)):
                problems.append(f"actions.{p}: action server {self.m.actions[p]} is not up")
        if self.m.planner and self.planner is None:
            problems.append(f"planner: service {self.m.planner} is not up")
        if problems:
            raise NotReady(problems, timeout)
        self.t0 = rospy.get_time()
        self.next_tick = self.t0

    def _subscribe_announced(self, pending, problems):
        """Subscribes to each source of `pending` whose type is known (from
        the mapping, or announced by the master); drops it from `pending`,
        or notes the problem (a type that is not the mapping's, or the wrong
        kind of message)."""
        rospy = self.rospy
        announced = self._announced_topics()
        for s in list(pending):
            master_type = announced.get(s.topic)
            typ = s.type or master_type
            if typ is None:
                continue  # not announced yet
            pending.remove(s)
            if s.type is not None and master_type is not None and master_type != s.type:
                problems.append(f"{s.key}: {s.topic} carries {master_type}, the mapping says {s.type}")
                continue
            if s.key.startswith("user_inputs.") and typ != BOOL_TYPE:
                problems.append(f"{s.key}: {s.topic} carries {typ}, a user input needs {BOOL_TYPE}")
                continue
            if not s.key.startswith("user_inputs.") and typ not in POSE_TYPES:
                problems.append(f"{s.key}: {s.topic} carries {typ}, a pose needs one of {', '.join(sorted(POSE_TYPES))}")
                continue
            s.type = typ
            self.subs.append(rospy.Subscriber(s.topic, _msg_class(typ), self._on_msg, callback_args=s, queue_size=5))

    def _announced_topics(self):
        try:
            return dict(self.rospy.get_published_topics())
        except Exception:  # the master went away: nothing is announced
            return {}

    def _on_msg(self, msg, s):
        if s.type == BOOL_TYPE:
            value, frame = bool(msg.data), None
        else:
            value, frame = _position(msg, s.type), _frame_of(msg, s.type)
        with self.lock:
            got = self.latest[id(s)]
            if frame and frame != self.m.frame:
                # No silent transform: the scenario's coordinates are in one frame.
                got.error = f"{s.topic} is in frame `{frame}`, the mapping's frame is `{self.m.frame}`"
                return
            got.value, got.wall, got.error = value, time.monotonic(), None

    def _poll_tf(self, s):
        rospy = self.rospy
        try:
            t = self.tf_buffer.lookup_transform(self.m.frame, s.tf, rospy.Time(0))
        except Exception:  # not (yet) known: the reading's checks report it
            return
        with self.lock:
            got = self.latest[id(s)]
            stamp = t.header.stamp.to_sec()
            if got.stamp != stamp:
                tr = t.transform.translation
                got.value, got.stamp, got.wall = [tr.x, tr.y, tr.z], stamp, time.monotonic()

    # --- read --------------------------------------------------------------
    def interrupt(self, why):
        """From a signal handler: the next read ends the run."""
        self.interrupted = why

    def read(self):
        rospy = self.rospy
        period = 1.0 / self.m.rate
        self.next_tick += period
        limit = time.monotonic() + self.m.read_timeout
        while True:
            if self.interrupted:
                raise RobotGone(self.interrupted)
            now = rospy.get_time()
            if now >= self.next_tick - 1e-9:
                break
            if time.monotonic() > limit:
                raise RobotGone(f"the ROS clock did not advance for {self.m.read_timeout:g} s (is /clock published?)")
            time.sleep(min(0.005, max(0.0, self.next_tick - now)))
        # A tick missed (a long recovery) is not made up with a burst of
        # readings: the next one is a period from now.
        self.next_tick = max(self.next_tick, now)
        stale = self._wait_fresh(limit)
        if stale:
            raise RobotGone("no news for {:g} s from {}".format(self.m.read_timeout, ", ".join(stale)))
        t = now - self.t0
        if self.last_time is not None and t <= self.last_time:
            t = self.last_time + 1e-6  # mend needs a later time in every reading
        self.last_time = t
        with self.lock:
            objects = {o: list(self.latest[id(s)].value[: self.info.objects[o]]) for o, s in self.m.objects.items()}
            poses = {"objects": objects}
            if self.m.ee is not None:
                poses["ee"] = list(self.latest[id(self.m.ee)].value)
            if self.m.user_inputs:
                poses["user_inputs"] = {u: self.latest[id(s)].value for u, s in self.m.user_inputs.items()}
            skill = {k: v for k, v in self.skill.items() if v is not None}
            notes, self.notes = self.notes[:8], self.notes[8:]
        reading = {"time": t, "poses": poses, "skill": skill}
        if notes:
            reading["events"] = notes
        return reading

    def _wait_fresh(self, limit):
        """Waits until every live source has news younger than its max_age;
        returns the sources still stale (or in error) at `limit`."""
        while True:
            stale = []
            for s in self.m.sources():
                if s.tf is not None:
                    self._poll_tf(s)
                with self.lock:
                    got = self.latest[id(s)]
                    if got.error:
                        stale.append(f"{s.name} ({got.error})")
                    elif s.max_age is not None and (got.wall is None or time.monotonic() - got.wall > s.max_age):
                        stale.append(s.name)
            if not stale or time.monotonic() > limit or self.interrupted:
                return stale
            time.sleep(0.01)

    # --- skills ------------------------------------------------------------
    def execute(self, cmd):
        from geometry_msgs.msg import PoseStamped
        from move_base_msgs.msg import MoveBaseGoal

        from mend_ros.msg import ManipulationGoal

        prim = cmd.get("primitive")
        name = cmd.get("skill")
        if prim not in self.clients:
            return {"ok": False, "error": f"no action server for `{prim}` in {self.m.path}"}
        goals = []
        try:
            if prim == "move_base":
                regions = list(cmd["regions"])
                # The first region is where the base is; a route of one
                # region still gets its centre as the goal.
                for r in regions[1:] or regions:
                    c = self.info.centre(r)
                    g = MoveBaseGoal(target_pose=PoseStamped())
                    g.target_pose.header.frame_id = self.m.frame
                    g.target_pose.header.stamp = self.rospy.Time.now()
                    g.target_pose.pose.position.x, g.target_pose.pose.position.y = c[0], c[1]
                    g.target_pose.pose.orientation.w = 1.0
                    goals.append(("move_base", g, r))
            elif prim == "pick":
                goals.append(("pick", ManipulationGoal(skill=name, object=cmd["object"], table=cmd["from"]), cmd["from"]))
            else:
                goals.append(("place", ManipulationGoal(skill=name, object=cmd["object"], table=cmd["on"]), cmd["on"]))
        except KeyError as e:
            return {"ok": False, "error": f"execute {name}: {e.args[0]}"}
        self._cancel()
        with self.lock:
            self.gen += 1
            self.skill = {"name": name, "status": "running"}
            self.goals = goals
            gen = self.gen
        self.on_execute(name)
        self._send_next(gen)
        return None

    def _send_next(self, gen):
        with self.lock:
            if gen != self.gen:
                return
            if not self.goals:
                self.skill["status"] = "finished"
                self.active = None
                return
            prim, goal, where = self.goals.pop(0)
            client = self.clients[prim]
        self.on_status(f"{prim} goal: {where}")
        # actionlib's plain ActionClient: each goal has its own handle, so a
        # late transition of an old goal cannot be taken for the new one's
        # (SimpleActionClient keeps one state for all, which a goal sent
        # from its done callback overwrites).
        gh = client.send_goal(goal, transition_cb=lambda h: self._transition(gen, prim, where, h))
        with self.lock:
            if gen == self.gen:
                self.active = gh
                return
        gh.cancel()  # stopped while it was being sent

    def _transition(self, gen, prim, where, gh):
        from actionlib import CommState
        from actionlib_msgs.msg import GoalStatus

        if gh.get_comm_state() != CommState.DONE:
            return
        with self.lock:
            if gen != self.gen:
                return  # a goal of a skill since stopped or replaced
        state = gh.get_goal_status()
        if state == GoalStatus.SUCCEEDED:
            # Not from inside actionlib's callback, which holds its locks.
            threading.Thread(target=self._send_next, args=(gen,), daemon=True).start()
            return
        names = {GoalStatus.ABORTED: "aborted", GoalStatus.REJECTED: "rejected", GoalStatus.PREEMPTED: "preempted",
                 GoalStatus.RECALLED: "recalled", GoalStatus.LOST: "lost"}
        why = gh.get_goal_status_text() or "no reason given"
        reason = f"{self.m.actions[prim]} {names.get(state, str(state))} the goal at {where}: {why}"
        with self.lock:
            if gen != self.gen:
                return
            self.skill = {"name": self.skill["name"], "status": "failed", "reason": reason}
            self.active = None
            self.notes.append(reason)

    def _cancel(self):
        with self.lock:
            gh, self.active = self.active, None
            self.goals = []
        if gh is not None:
            gh.cancel()

    def stop(self):
        with self.lock:
            self.gen += 1
            self.skill = {"name": self.skill.get("name"), "status": "idle"}
        self._cancel()
        return None

    # --- repair's questions --------------------------------------------------
    def feasible(self, q):
        if self.planner is None:
            return None
        from mend_ros.srv import FeasibleRequest

        req = FeasibleRequest(object=q["object"], from_region=q["from"], to_region=q["to"],
                              pre=list(q.get("pre", [])), post=list(q.get("post", [])))
        box = {}

        def call():
            try:
                box["r"] = self.planner(req)
            except Exception as e:  # the service failed: mend judges alone
                box["e"] = e

        th = threading.Thread(target=call, daemon=True)
        th.start()
        th.join(self.m.read_timeout)
        if th.is_alive() or "e" in box:
            why = "no answer in time" if th.is_alive() else str(box["e"])
            with self.lock:
                self.notes.append(f"planner {self.m.planner}: {why}; mend judges from the geometry")
            return None
        r = box["r"]
        return bool(r.feasible) if r.known else None

    def bye(self, status):
        self.stop()
        for s in self.subs:
            s.unregister()
