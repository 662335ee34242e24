# A toy robot for the README's Python sketch: Example 1's floor, a base
# that drives 0.3 m a reading between region centres, and an obstacle that
# leaves the walkway for the aisle as soon as the first route is given (the
# paper's violation). The test appends this to the sketch and runs it.

BOXES = {"assm": (4, 6, 0, 2), "aisle": (2, 4, 1, 2), "wlkwy": (2, 4, 0, 1), "load": (0, 2, 0, 2)}


def centre(region):
    x0, x1, y0, y1 = BOXES[region]
    return [(x0 + x1) / 2, (y0 + y1) / 2]


def region_of(p):
    for name, (x0, x1, y0, y1) in BOXES.items():
        if x0 < p[0] < x1 and y0 < p[1] < y1:
            return name
    return None


class ToyRobot:
    def __init__(self):
        self.t, self.base, self.obs = 0.0, [5.0, 1.0], [3.8, 0.5]
        self.route, self.goal, self.status, self.log = [], None, "idle", []
        self.disturbed = False

    def wait_for_sensors(self):
        self.t += 0.5
        budget = 0.3
        while self.status == "running" and budget > 0 and self.route:
            to = self.route[0]
            d = ((to[0] - self.base[0]) ** 2 + (to[1] - self.base[1]) ** 2) ** 0.5
            if d <= budget:
                self.base, budget = to, budget - d
                self.route.pop(0)
            else:
                self.base = [self.base[i] + (to[i] - self.base[i]) / d * budget for i in (0, 1)]
                budget = 0
        if self.status == "running" and region_of(self.base) == self.goal:
            self.route, self.status = [], "finished"

    def time(self):
        return self.t

    def positions(self):
        return {"robot": list(self.base), "obs": list(self.obs)}

    def skill_status(self):
        return {"status": self.status}

    def take_log(self):
        log, self.log = self.log, []
        return log

    def drive_through(self, regions):
        if region_of(self.base) != regions[0]:
            raise RuntimeError("the route does not start where I am")
        self.route, self.goal, self.status = [centre(r) for r in regions[1:]], regions[-1], "running"
        if not self.disturbed:
            self.obs, self.disturbed = centre("aisle"), True
            self.log.append("the obstacle moved into the aisle")

    def pick(self, obj, table):
        raise RuntimeError("this toy has no arm")

    def place(self, obj, table):
        raise RuntimeError("this toy has no arm")

    def stop(self):
        self.route = []
        if self.status == "running":
            self.status = "idle"


if __name__ == "__main__":
    import sys

    print("ready", flush=True)
    print(main(ToyRobot(), int(sys.argv[1])), flush=True)
