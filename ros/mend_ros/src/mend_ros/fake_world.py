"""The fake robot's world, without ROS: the scenario's objects, a base that
drives to goals at the scenario's `base_speed`, an arm that picks and places
in `arm_duration`, and the scenario's `[[disturbances]]` acting on it.

It stands in for mend's simulator behind ROS interfaces, so its rules follow
the simulator's (crates/sim): each `step(dt)` first fires the disturbances
due on the state at the start of the step, then advances the running motion;
a trigger holds when every condition given holds (the named skill is being
executed, at its first step only with `at = "start"`, the base is in
`robot_in`, `condition` holds on the current propositions) and fires on the
`occurrence`-th time they start holding together (each later time with
`repeat`), `delay` seconds after that, whether or not they still hold; a
skill started again counts as holding anew. A moved object goes to the
centre of its region. A drive whose remaining regions hold an obstacle (an
uncontrollable mobile object) after it moved is blocked and fails, as the
simulator's replanning fails when no path avoids it.

What it cannot know from ROS it is told: the skill being executed comes from
the mend node's `~skill` topic (a move_base goal carries no skill name),
which the node publishes as it sends the skill's first goal.
"""

import tomllib

from .condition import Condition
from .geometry import Box, distance, shared_face

ARRIVED = 1e-6


class ScenarioFileError(ValueError):
    pass


class Region:
    def __init__(self, name, spec):
        self.name = name
        self.kind = spec.get("type", "floor")
        try:
            self.box = Box.from_pairs(spec["box"])
        except (KeyError, IndexError, TypeError, ValueError) as e:
            raise ScenarioFileError(f"region {name}: a `box = [[min, max], ...]` is needed ({e})") from e
        self.reach = list(spec.get("reach", []))


class Disturbance:
    def __init__(self, index, spec, world):
        self.index = index
        self.name = spec.get("name", f"disturbance {index + 1}")
        when = spec.get("when", {})
        self.skill = when.get("skill")
        self.at_start = when.get("at") == "start"
        self.robot_in = when.get("robot_in")
        self.occurrence = int(when.get("occurrence", 1))
        self.delay = float(when.get("delay", 0.0))
        self.repeat = bool(spec.get("repeat", False))
        self.condition = None
        if "condition" in when:
            self.condition = Condition(when["condition"], known=world.propositions())
        self.moves = dict(spec.get("move", {}))
        self.sets = dict(spec.get("set", {}))
        for obj, to in self.moves.items():
            if obj not in world.objects:
                raise ScenarioFileError(f"disturbance `{self.name}`: no object {obj}")
            if isinstance(to, str) and to not in world.regions and to != "ee":
                raise ScenarioFileError(f"disturbance `{self.name}`: no region {to}")
        for name in self.sets:
            if name not in world.inputs:
                raise ScenarioFileError(f"disturbance `{self.name}`: no user input {name}")
        if self.robot_in is not None and self.robot_in not in world.regions:
            raise ScenarioFileError(f"disturbance `{self.name}`: no region {self.robot_in}")
        # The trigger's memory, as crates/sim/src/script.rs keeps it.
        self.count = 0
        self.holding = False
        self.execution = 0
        self.pending = []


class Motion:
    """The one motion the robot is doing: a drive to a point or an arm
    action. `state` is active, succeeded, aborted (with `message`) or
    preempted."""

    def __init__(self, kind, **kw):
        self.kind = kind
        self.state = "active"
        self.message = ""
        self.__dict__.update(kw)


class World:
    def __init__(self, path):
        try:
            with open(path, "rb") as f:
                data = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise ScenarioFileError(f"{path}: {e}") from e
        self.name = data.get("scenario", {}).get("name", "")
        self.regions = {n: Region(n, s) for n, s in data.get("regions", {}).items()}
        self.objects = {}
        self.mobile = set()
        self.controllable = set()
        for name, spec in data.get("objects", {}).items():
            if "pose" in spec:
                pose = [float(v) for v in spec["pose"]]
            elif "at" in spec and spec["at"] in self.regions:
                pose = self.regions[spec["at"]].box.centre()
            else:
                raise ScenarioFileError(f"object {name}: the fake robot needs a `pose` or an `at` region")
            self.objects[name] = pose
            if spec.get("type", "mobile") == "mobile":
                self.mobile.add(name)
            if spec.get("category") == "controllable":
                self.controllable.add(name)
        robots = [o for o in self.objects if o in self.mobile and o in self.controllable]
        if len(robots) != 1:
            raise ScenarioFileError(f"{path}: expected one controllable mobile object (the base), found {robots}")
        self.robot = robots[0]
        self.inputs = {}
        for name, spec in data.get("inputs", {}).items():
            self.inputs[name] = bool(spec.get("initial", False) if isinstance(spec, dict) else spec)
        sim = data.get("simulator", {})
        self.dt = float(sim.get("dt", 0.1))
        self.base_speed = float(sim.get("base_speed", 0.3))
        self.arm_duration = float(sim.get("arm_duration", 2.0))
        self.ee_offset = [float(v) for v in sim.get("ee_offset", [])]
        self.ee_epsilon = float(data.get("grounding", {}).get("ee_epsilon", 0.05))
        self.has_ee = any(o not in self.mobile and o in self.controllable for o in self.objects)
        self.held = None
        self.disturbances = [Disturbance(i, d, self) for i, d in enumerate(data.get("disturbances", []))]
        self.t = 0.0
        self.motion = None
        self.running = None  # the skill being executed, as the mend node says
        self.fresh = False
        self.execution = 0
        self.fired = []  # (time, disturbance name), for the log
        self.obstacles_moved = False

    # --- what the sensors see -------------------------------------------
    def propositions(self):
        props = {f"p_{o}_{r}" for o in self.objects for r in self.regions}
        props |= {f"p_{o}_ee" for o in self.objects}
        return props | set(self.inputs)

    def ee_pose(self):
        if not self.has_ee:
            return None
        base = self.objects[self.robot]
        n = max(len(base), len(self.ee_offset))
        pad = lambda v, i: v[i] if i < len(v) else 0.0  # noqa: E731
        return [pad(base, i) + pad(self.ee_offset, i) for i in range(n)]

    def floors(self):
        return {n: r for n, r in self.regions.items() if r.kind == "floor"}

    def base_regions(self):
        q = self.objects[self.robot][:2]
        return [n for n, r in self.floors().items() if r.box.contains(q)]

    def region_of(self, obj):
        """The one region an object is in (the end effector for the held
        one), None on a face between two or outside all: what the
        simulator's triggers see."""
        if obj == self.held:
            return "ee"
        kind = "floor" if obj in self.mobile else "table"
        p = self.objects[obj]
        inside = [n for n, r in self.regions.items() if r.kind == kind and r.box.contains(p)]
        return inside[0] if len(inside) == 1 else None

    def true_props(self):
        out = {n for n, v in self.inputs.items() if v}
        for o in self.objects:
            r = self.region_of(o)
            if r is not None:
                out.add(f"p_{o}_{r}")
        return out

    def obstacle_regions(self):
        out = set()
        for o in self.objects:
            if o in self.mobile and o not in self.controllable:
                r = self.region_of(o)
                if r is not None:
                    out.add(r)
        return out

    # --- the mend node's skill ------------------------------------------
    def announce_skill(self, name):
        """The mend node started `name` (or, with "", stopped executing)."""
        if name:
            self.running = name
            self.execution += 1
            self.fresh = True
        else:
            self.running = None
            self.fresh = False

    # --- motions ---------------------------------------------------------
    def _route(self, goal):
        """Waypoints from the base to `goal`: through the middle of the face
        each pair of consecutive regions shares, over the floor regions
        free of obstacles (breadth first). None if the goal's region is
        blocked or unreachable."""
        floors = self.floors()
        q = self.objects[self.robot][:2]
        start = [n for n, r in floors.items() if r.box.contains(q)]
        end = [n for n, r in floors.items() if r.box.contains(goal)]
        if not start or not end:
            return [goal]  # off the map: a straight line, as asked
        blocked = self.obstacle_regions()
        if end[0] in blocked:
            return None
        prev = {start[0]: None}
        todo = [start[0]]
        while todo:
            cur = todo.pop(0)
            if cur == end[0]:
                break
            for n, r in floors.items():
                if n not in prev and n not in blocked and shared_face(floors[cur].box, r.box) is not None:
                    prev[n] = cur
                    todo.append(n)
        if end[0] not in prev:
            return None
        chain = [end[0]]
        while prev[chain[-1]] is not None:
            chain.append(prev[chain[-1]])
        chain.reverse()
        points = []
        for a, b in zip(chain, chain[1:]):
            points.append(shared_face(floors[a].box, floors[b].box))
            if b != chain[-1]:
                points.append(floors[b].box.centre())
        points.append(list(goal[:2]))
        return points

    def start_drive(self, goal):
        self.preempt()
        points = self._route(goal)
        if points is None:
            m = Motion("drive", goal=goal, points=[], regions=[])
            m.state, m.message = "aborted", f"no path to {goal} free of obstacles"
        else:
            m = Motion("drive", goal=goal, points=points)
        self.motion = m
        return m

    def start_arm(self, pick, obj, table):
        self.preempt()
        m = Motion("arm", pick=pick, obj=obj, table=table, elapsed=0.0)
        why = self._arm_refusal(pick, obj, table, at_start=True)
        if why:
            m.state, m.message = "aborted", why
        self.motion = m
        return m

    def preempt(self):
        """Stops the motion where it is: the base halts, an arm motion is
        abandoned with the object where it was."""
        if self.motion is not None and self.motion.state == "active":
            self.motion.state = "preempted"
        self.motion = None

    def _arm_refusal(self, pick, obj, table, at_start=False):
        if obj not in self.objects or obj in self.mobile:
            return f"the arm cannot hold {obj}"
        if table not in self.regions or self.regions[table].kind != "table":
            return f"{table} is not a table"
        reach = self.regions[table].reach
        if at_start and reach and not set(self.base_regions()) & set(reach):
            return f"{table} is out of reach from {self.base_regions()} (reached from {reach})"
        if pick:
            if self.held is not None:
                return f"the gripper holds {self.held}"
            if self.region_of(obj) != table:
                return f"{obj} is not on {table}"
        else:
            if self.held != obj:
                return f"{obj} is not held"
            for o in self.objects:
                if o != obj and self.region_of(o) == table:
                    return f"{table} is occupied by {o}"
        return None

    def _carry(self):
        if self.held is not None:
            self.objects[self.held] = self.ee_pose()

    # --- time ------------------------------------------------------------
    def step(self):
        dt = self.dt
        self._disturb()
        m = self.motion
        if m is not None and m.state == "active":
            if m.kind == "drive":
                self._drive(m, self.base_speed * dt)
            else:
                m.elapsed += dt
                if m.elapsed >= self.arm_duration - 1e-9:
                    why = self._arm_refusal(m.pick, m.obj, m.table)
                    if why:
                        m.state, m.message = "aborted", why
                    elif m.pick:
                        self.held = m.obj
                        self._carry()
                        m.state = "succeeded"
                    else:
                        self.objects[m.obj] = self.regions[m.table].box.centre()
                        self.held = None
                        m.state = "succeeded"
        self.t += dt

    def _drive(self, m, ds):
        base = self.objects[self.robot]
        while ds > 0 and m.points:
            target = m.points[0]
            d = distance(base[:2], target)
            if d <= ds + ARRIVED:
                base[0], base[1] = target[0], target[1]
                ds -= d
                m.points.pop(0)
            else:
                f = ds / d
                base[0] += (target[0] - base[0]) * f
                base[1] += (target[1] - base[1]) * f
                ds = 0
        if m.points and len(self.base_regions()) > 1:
            # Never rest on a face between two regions (the pose would
            # ground to both, as the simulator's off_face avoids): on by a
            # micrometre towards the next waypoint.
            target = m.points[0]
            d = distance(base[:2], target)
            if d > 0:
                f = min(1.0, 1e-6 / d)
                base[0] += (target[0] - base[0]) * f
                base[1] += (target[1] - base[1]) * f
        self._carry()
        if not m.points:
            m.state = "succeeded"

    def _disturb(self):
        now = self.t
        state = self.true_props()
        base_in = self.base_regions()
        moved_obstacle = False
        for d in self.disturbances:
            holds = (
                (d.skill is None or self.running == d.skill)
                and (not d.at_start or (self.running is not None and self.fresh))
                and (d.robot_in is None or d.robot_in in base_in)
                and (d.condition is None or d.condition.holds(state))
            )
            again = d.skill is not None and d.execution != self.execution
            if holds and (not d.holding or again):
                d.count += 1
                if d.count == d.occurrence or (d.repeat and d.count > d.occurrence):
                    d.pending.append(now + d.delay)
            d.holding = holds
            d.execution = self.execution
            due = [p for p in d.pending if p <= now + 1e-6 * self.dt]
            d.pending = [p for p in d.pending if p > now + 1e-6 * self.dt]
            for _ in due:
                moved_obstacle |= self._apply(d)
        self.fresh = False
        m = self.motion
        if moved_obstacle and m is not None and m.kind == "drive" and m.state == "active":
            blocked = self.obstacle_regions()
            rest = {n for n, r in self.floors().items() for p in m.points if r.box.contains(p, eps=-1e-9)}
            here = set(self.base_regions())
            if (rest | here) & blocked:
                m.state, m.message = "aborted", f"blocked: an obstacle is in {sorted((rest | here) & blocked)}"

    def _apply(self, d):
        moved_obstacle = False
        for obj, to in d.moves.items():
            if isinstance(to, str) and to == "ee":
                self.held = obj
                self.objects[obj] = self.ee_pose()
            else:
                pose = self.regions[to].box.centre() if isinstance(to, str) else [float(v) for v in to]
                if self.held == obj:
                    self.held = None
                self.objects[obj] = pose
                if obj == self.robot:
                    self._carry()
                    if self.motion is not None and self.motion.state == "active" and self.motion.kind == "drive":
                        self.motion.state, self.motion.message = "aborted", "displaced"
            if obj in self.mobile and obj not in self.controllable:
                moved_obstacle = True
        for name, value in d.sets.items():
            self.inputs[name] = bool(value)
        self.fired.append((self.t, d.name))
        return moved_obstacle
