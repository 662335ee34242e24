"""Region boxes and the points a robot drives through.

A scenario's regions are axis-aligned boxes; a floor region has two axes
(x, y), a table three. `mend.Scenario.regions` gives them as
`(mins, maxs)`; the scenario TOML as `[[xmin, xmax], [ymin, ymax], ...]`.
Both become a `Box`.
"""

import math


class Box:
    __slots__ = ("mins", "maxs")

    def __init__(self, mins, maxs):
        mins, maxs = [float(v) for v in mins], [float(v) for v in maxs]
        if len(mins) != len(maxs) or not mins:
            raise ValueError(f"a box needs as many minima as maxima, got {mins} and {maxs}")
        if any(not (math.isfinite(a) and math.isfinite(b) and a <= b) for a, b in zip(mins, maxs)):
            raise ValueError(f"a box needs finite minima below maxima, got {mins} and {maxs}")
        self.mins, self.maxs = mins, maxs

    @classmethod
    def from_pairs(cls, pairs):
        """The TOML layout: one `[min, max]` per axis."""
        return cls([p[0] for p in pairs], [p[1] for p in pairs])

    @classmethod
    def from_mins_maxs(cls, value):
        """The `mend.Scenario.regions` layout: `(mins, maxs)`."""
        mins, maxs = value
        return cls(mins, maxs)

    @property
    def dims(self):
        return len(self.mins)

    def centre(self):
        return [(a + b) / 2.0 for a, b in zip(self.mins, self.maxs)]

    def contains(self, point, eps=1e-9):
        """A point grounds by its first coordinates (as mend grounds it); a
        point with fewer coordinates than the box is in none."""
        if len(point) < self.dims:
            return False
        return all(a - eps <= p <= b + eps for a, b, p in zip(self.mins, self.maxs, point))

    def plane(self):
        return Box(self.mins[:2], self.maxs[:2])

    def __repr__(self):
        return f"Box({self.mins}, {self.maxs})"


def shared_face(a, b, eps=1e-9):
    """The middle of where two plane boxes touch, or None if they do not.
    The route from one centre to the other through this point stays inside
    the two boxes (each is convex), so a drive between touching regions
    never clips a third one."""
    a, b = a.plane(), b.plane()
    lo = [max(x, y) for x, y in zip(a.mins, b.mins)]
    hi = [min(x, y) for x, y in zip(a.maxs, b.maxs)]
    if any(l > h + eps for l, h in zip(lo, hi)):
        return None
    return [(l + h) / 2.0 for l, h in zip(lo, hi)]


def distance(p, q):
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(p, q)))
