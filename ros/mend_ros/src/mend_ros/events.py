"""From mend's run events (the log's lines, given to `on_event`) to what
the node publishes, all std_msgs/String:

- `~events`: every event, as its JSON log line;
- `~skill`: the skill being executed (latched), "" when none is (after it
  finished, failed or was stopped). The name goes out from the robot's
  `execute` (`executing`), the moment its goals are sent: mend's
  `skill_started` event comes a reading later, and a listener that times
  the skill's start (the fake robot's disturbances) must not miss it;
- `~violation`: each violation: `{"t", "skill" (the log's `interrupted`),
  "violated": [...], "x", "x_next"}` as the log has them;
- `~recovery`: each completed recovery: `{"t", "violated", "relaxed",
  "realizable", "new_skills": [names], "timings": {...}}`, or
  `{"t", "outcome": "unrecoverable", "reason"}`;
- `~new_skills` (latched): after each repair, `{"t", "skills": [the
  repair's skills as logged], "all": [every new skill's name so far]}`.

`publish(topic, text)` is given, so this runs without ROS in the tests.
"""

import json


class EventPublisher:
    def __init__(self, publish):
        self.publish = publish
        self.pending = None  # the recovery being assembled
        self.all_new = []
        self.finished = None  # the run_finished event

    def executing(self, name):
        """The robot was told to execute `name`: before its first goal."""
        self.publish("skill", name)

    def on_event(self, ev):
        kind = ev.get("event")
        self.publish("events", json.dumps(ev, sort_keys=True))
        if kind in ("skill_finished", "skill_failed", "skill_stopped"):
            self.publish("skill", "")
        elif kind == "violation":
            msg = {"t": ev.get("t"), "skill": ev.get("interrupted"), "violated": ev.get("violated"),
                   "x": ev.get("x"), "x_next": ev.get("x_next")}
            self.publish("violation", json.dumps(msg, sort_keys=True))
            self.pending = {"t": ev.get("t"), "violated": ev.get("violated"), "new_skills": []}
        elif kind == "relaxation" and self.pending is not None:
            self.pending["relaxed"] = ev.get("relaxed")
        elif kind == "realizability" and self.pending is not None:
            self.pending["realizable"] = ev.get("realizable")
        elif kind == "repair":
            skills = ev.get("new_skills") or []
            names = [s.get("name") for s in skills]
            self.all_new.extend(names)
            self.publish("new_skills", json.dumps({"t": ev.get("t"), "skills": skills, "all": self.all_new},
                                                  sort_keys=True))
            if self.pending is not None:
                self.pending["new_skills"] = names
        elif kind == "recovery_timings":
            rec = dict(self.pending or {"violated": None, "new_skills": []})
            rec["t"] = ev.get("t")
            rec["outcome"] = "repaired" if rec.get("new_skills") else "relaxed"
            rec["timings"] = {k: v for k, v in ev.items() if k not in ("t", "event")}
            self.publish("recovery", json.dumps(rec, sort_keys=True))
            self.pending = None
        elif kind == "unrecoverable":
            self.publish("recovery", json.dumps({"t": ev.get("t"), "outcome": "unrecoverable",
                                                 "reason": ev.get("reason")}, sort_keys=True))
            self.pending = None
        elif kind == "run_finished":
            self.finished = ev
            self.publish("skill", "")
