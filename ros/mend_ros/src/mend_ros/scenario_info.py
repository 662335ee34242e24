"""What the node needs to know of a scenario: its name, its regions' boxes
(the goals of a move_base skill are their centres), its objects (which is
the robot base, how many coordinates each pose has), its user inputs and
whether it has an end effector.
"""

import tomllib

from .geometry import Box


class ScenarioInfo:
    def __init__(self, name, regions, objects, inputs, robot, has_ee):
        self.name = name
        self.regions = regions  # name -> Box
        self.objects = objects  # name -> number of coordinates of its pose
        self.inputs = inputs  # user input names
        self.robot = robot  # the controllable mobile object, or None
        self.has_ee = has_ee

    def centre(self, region):
        try:
            return self.regions[region].centre()
        except KeyError:
            raise KeyError(f"the scenario has no region `{region}`") from None

    @classmethod
    def from_mend(cls, sc):
        """From a loaded `mend.Scenario` (any format mend reads). The wheel
        gives `regions` as `[(name, (mins, maxs))]` and `objects` as dicts
        with `name`, `category`, `type`, `locations` and `initial` (a pose
        or a region name); a dict of regions (PYAPI.md) is taken too."""
        regions_raw = sc.regions.items() if isinstance(sc.regions, dict) else sc.regions
        regions = {n: Box.from_mins_maxs(b) for n, b in regions_raw}
        objects, robot, has_ee = {}, None, False
        for o in sc.objects:
            name = o["name"]
            mobile, controllable = o.get("type") == "mobile", o.get("category") == "controllable"
            initial = o.get("initial")
            if isinstance(initial, (list, tuple)) and initial:
                dims = len(initial)
            else:
                dims = max([regions[r].dims for r in o.get("locations", []) if r in regions] or [2])
            objects[name] = dims
            if mobile and controllable:
                robot = name
            if "ee" in o.get("locations", []):
                has_ee = True
        inputs = [i[0] if isinstance(i, (list, tuple)) else i for i in sc.inputs]
        return cls(sc.name, regions, objects, inputs, robot, has_ee)

    @classmethod
    def from_toml(cls, path):
        """From a scenario TOML, by the rules mend loads it with: a mobile
        object's pose has the floor's two coordinates, a manipulation
        object's its tables' three; the end effector exists when the robot
        can hold something (a controllable manipulation object)."""
        with open(path, "rb") as f:
            data = tomllib.load(f)
        regions = {n: Box.from_pairs(r["box"]) for n, r in data.get("regions", {}).items() if "box" in r}
        objects, robot, has_ee = {}, None, False
        floor_dims = max([b.dims for n, b in regions.items()
                          if data["regions"][n].get("type", "floor") == "floor"] or [2])
        table_dims = max([b.dims for n, b in regions.items()
                          if data["regions"][n].get("type", "floor") == "table"] or [3])
        for name, o in data.get("objects", {}).items():
            mobile = o.get("type", "mobile") == "mobile"
            controllable = o.get("category") == "controllable"
            if "pose" in o:
                dims = len(o["pose"])
            else:
                dims = floor_dims if mobile else table_dims
            objects[name] = dims
            if mobile and controllable:
                robot = name
            if not mobile and controllable:
                has_ee = True
        inputs = list(data.get("inputs", {}))
        return cls(data.get("scenario", {}).get("name", ""), regions, objects, inputs, robot, has_ee)
