"""The mapping file: which ROS topic, tf frame, action server and service
stands for each thing a scenario names. YAML; every error names the file
and the key, and unknown keys are errors (a misspelt `tpoic` is reported,
not ignored).

    frame: map               # the frame the scenario's coordinates are in
    rate: 10.0               # readings per second (mend steps once a reading)
    ready_timeout: 5.0       # s to wait at start for every source and server
    read_timeout: 3.0        # s without news from a live source: the robot is gone
    objects:                 # every object of the scenario
      robot: {tf: base_link}                                  # a tf frame's origin
      obs: {topic: /obstacle/pose, type: geometry_msgs/PoseStamped}
    ee: {tf: gripper}        # the end effector, when the scenario has one
    user_inputs:             # every user input: std_msgs/Bool topics
      empty: {topic: /cup/empty}
    actions:                 # action servers per primitive
      move_base: /move_base  # move_base_msgs/MoveBaseAction
      pick: /pick            # mend_ros/ManipulationAction
      place: /place          # mend_ros/ManipulationAction
    planner: /planner/feasible   # optional mend_ros/Feasible service

A source may give `max_age: S`: the reading waits for a message (or a newer
transform) younger than S seconds and gives up after `read_timeout`. The
robot base and the end effector are live by default (max_age =
read_timeout): a robot that stops publishing them has gone. Obstacles and
user inputs keep their last value (a perception node or a keyboard may
publish only on change).
"""

import math

import yaml

POSE_TYPES = {
    "geometry_msgs/PoseStamped",
    "geometry_msgs/Pose",
    "geometry_msgs/PointStamped",
    "geometry_msgs/Point",
}
BOOL_TYPE = "std_msgs/Bool"
PRIMITIVES = ("move_base", "pick", "place")
TOP_KEYS = {"frame", "rate", "ready_timeout", "read_timeout", "objects", "ee", "user_inputs", "actions", "planner",
            "scenario"}


class MappingError(ValueError):
    pass


class Source:
    """Where one value comes from: a topic (with its type, None to take the
    type the master announces) or a tf frame."""

    def __init__(self, key, topic=None, type=None, tf=None, max_age=None):
        self.key = key  # e.g. objects.robot, for messages
        self.topic, self.type, self.tf, self.max_age = topic, type, tf, max_age

    @property
    def name(self):
        return self.topic if self.topic else f"tf frame {self.tf}"

    def __repr__(self):
        return f"Source({self.key}: {self.name})"


class Mapping:
    def __init__(self, path, frame, rate, ready_timeout, read_timeout, objects, ee, user_inputs, actions, planner,
                 scenario):
        self.path = path
        self.frame, self.rate = frame, rate
        self.ready_timeout, self.read_timeout = ready_timeout, read_timeout
        self.objects, self.ee, self.user_inputs = objects, ee, user_inputs
        self.actions, self.planner, self.scenario = actions, planner, scenario

    def sources(self):
        out = list(self.objects.values()) + list(self.user_inputs.values())
        return out + ([self.ee] if self.ee else [])

    def check(self, info):
        """Errors for what the scenario needs and the mapping lacks (or
        names and the scenario has not): all of them at once."""
        where = self.path
        problems = []
        if self.scenario is not None and self.scenario != info.name:
            problems.append(f"{where}: scenario: the mapping is for `{self.scenario}`, the scenario is `{info.name}`")
        problems += _both_ways(where, "objects", "source", "object", info.objects, self.objects)
        problems += _both_ways(where, "user_inputs", "topic", "user input", info.inputs, self.user_inputs)
        if info.has_ee and self.ee is None:
            problems.append(f"{where}: ee: the scenario has an end effector; its pose needs a source")
        if not info.has_ee and self.ee is not None:
            problems.append(f"{where}: ee: the scenario has no end effector")
        needed = set()
        if info.robot is not None:
            needed.add("move_base")
        if info.has_ee:
            needed |= {"pick", "place"}
        for p in sorted(needed - set(self.actions)):
            problems.append(f"{where}: actions.{p}: the scenario's skills need a `{p}` action server")
        if problems:
            raise MappingError("\n".join(problems))
        # The base and the end effector report a live robot (see the module doc).
        live = [self.objects[info.robot]] if info.robot in self.objects else []
        live += [self.ee] if self.ee else []
        for s in live:
            if s.max_age is None:
                s.max_age = self.read_timeout


def _number(where, key, value, default, minimum=0.0):
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= minimum:
        raise MappingError(f"{where}: {key}: a number above {minimum:g} is needed, got {value!r}")
    return float(value)


def _name(where, key, value):
    if not isinstance(value, str) or not value.strip() or any(c.isspace() for c in value):
        raise MappingError(f"{where}: {key}: a ROS name is needed, got {value!r}")
    return value


def _source(where, key, spec, kind):
    if isinstance(spec, str):  # the short form: just a topic
        spec = {"topic": spec}
    if not isinstance(spec, dict):
        raise MappingError(f"{where}: {key}: a mapping with `topic` or `tf` is needed, got {spec!r}")
    allowed = {"topic", "type", "max_age"} | ({"tf"} if kind == "pose" else set())
    extra = sorted(set(spec) - allowed)
    if extra:
        raise MappingError(f"{where}: {key}.{extra[0]}: unknown key (allowed: {', '.join(sorted(allowed))})")
    has_topic, has_tf = "topic" in spec, "tf" in spec
    if has_topic == has_tf:
        what = "`topic` or `tf`" if kind == "pose" else "`topic`"
        raise MappingError(f"{where}: {key}: exactly one of {what} is needed")
    max_age = _number(where, f"{key}.max_age", spec.get("max_age"), None)
    if has_tf:
        if "type" in spec:
            raise MappingError(f"{where}: {key}.type: a tf source has no message type")
        return Source(key, tf=_name(where, f"{key}.tf", spec["tf"]).lstrip("/"), max_age=max_age)
    topic = _name(where, f"{key}.topic", spec["topic"])
    typ = spec.get("type")
    if typ is not None:
        allowed_types = POSE_TYPES if kind == "pose" else {BOOL_TYPE}
        if typ not in allowed_types:
            raise MappingError(f"{where}: {key}.type: `{typ}` is not one of {', '.join(sorted(allowed_types))}")
    elif kind == "bool":
        typ = BOOL_TYPE
    return Source(key, topic=topic, type=typ, max_age=max_age)


def parse(text, path="<mapping>"):
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise MappingError(f"{path}: not YAML: {e}") from e
    if not isinstance(data, dict):
        raise MappingError(f"{path}: a YAML mapping of keys is needed at the top")
    extra = sorted(set(data) - TOP_KEYS)
    if extra:
        raise MappingError(f"{path}: {extra[0]}: unknown key (allowed: {', '.join(sorted(TOP_KEYS))})")
    frame = _name(path, "frame", data.get("frame", "map")).lstrip("/")
    rate = _number(path, "rate", data.get("rate"), 10.0)
    ready = _number(path, "ready_timeout", data.get("ready_timeout"), 5.0)
    read = _number(path, "read_timeout", data.get("read_timeout"), 3.0)

    def group(key, kind):
        g = data.get(key, {}) or {}
        if not isinstance(g, dict):
            raise MappingError(f"{path}: {key}: a mapping of names to sources is needed")
        return {str(n): _source(path, f"{key}.{n}", s, kind) for n, s in g.items()}

    objects = group("objects", "pose")
    user_inputs = group("user_inputs", "bool")
    ee = _source(path, "ee", data["ee"], "pose") if data.get("ee") is not None else None
    actions_spec = data.get("actions", {}) or {}
    if not isinstance(actions_spec, dict):
        raise MappingError(f"{path}: actions: a mapping of primitives to action names is needed")
    actions = {}
    for p, name in actions_spec.items():
        if p not in PRIMITIVES:
            raise MappingError(f"{path}: actions.{p}: unknown primitive (known: {', '.join(PRIMITIVES)})")
        actions[p] = _name(path, f"actions.{p}", name)
    planner = _name(path, "planner", data["planner"]) if data.get("planner") is not None else None
    scenario = data.get("scenario")
    if scenario is not None and not isinstance(scenario, str):
        raise MappingError(f"{path}: scenario: the scenario's name is needed, got {scenario!r}")
    return Mapping(path, frame, rate, ready, read, objects, ee, user_inputs, actions, planner, scenario)


def load(path):
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise MappingError(f"{path}: {e.strerror}") from e
    return parse(text, path)


def _both_ways(where, key, source, noun, scenario_names, mapped):
    """The names of the scenario's `noun`s the mapping's `key` lacks, then
    those it maps and the scenario does not have."""
    problems = [f"{where}: {key}: no {source} for the scenario's {noun} `{n}`" for n in scenario_names if n not in mapped]
    problems += [f"{where}: {key}.{n}: the scenario has no {noun} `{n}`" for n in mapped if n not in scenario_names]
    return problems
