"""The `when.condition` formulas of a scenario's disturbances, evaluated on
a set of true propositions: structuredslugs' Boolean operators with its
precedence (`<->` < `->` < `|` < `&` < `!`, binary operators
left-associative), `TRUE`, `FALSE`, parentheses. No primes: a condition is
about the current inputs.
"""

import re

_TOKEN = re.compile(r"\s*(<->|->|[!&|()]|[A-Za-z_][A-Za-z0-9_@.]*)")


class ConditionError(ValueError):
    pass


def _tokens(text):
    pos, out = 0, []
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if not m:
            raise ConditionError(f"condition `{text}`: unexpected `{text[pos:].strip()[:10]}` at column {pos + 1}")
        out.append(m.group(1))
        pos = m.end()
    return out


class Condition:
    """A parsed condition; `names` are the propositions it uses."""

    def __init__(self, text, known=None):
        self.text = text
        self._toks = _tokens(text)
        self._i = 0
        self.names = set()
        self._tree = self._iff()
        if self._i != len(self._toks):
            raise ConditionError(f"condition `{text}`: unexpected `{self._toks[self._i]}`")
        if known is not None:
            unknown = sorted(self.names - set(known))
            if unknown:
                raise ConditionError(f"condition `{text}`: unknown proposition(s) {', '.join(unknown)}")

    def _peek(self):
        return self._toks[self._i] if self._i < len(self._toks) else None

    def _take(self):
        t = self._peek()
        if t is None:
            raise ConditionError(f"condition `{self.text}` ends too early")
        self._i += 1
        return t

    def _binary(self, op, sub, kind):
        left = sub()
        while self._peek() == op:
            self._take()
            left = (kind, left, sub())
        return left

    def _iff(self):
        return self._binary("<->", self._implies, "iff")

    def _implies(self):
        return self._binary("->", self._or, "implies")

    def _or(self):
        return self._binary("|", self._and, "or")

    def _and(self):
        return self._binary("&", self._not, "and")

    def _not(self):
        t = self._take()
        if t == "!":
            return ("not", self._not())
        if t == "(":
            inner = self._iff()
            if self._take() != ")":
                raise ConditionError(f"condition `{self.text}`: `)` expected")
            return inner
        if t in ("TRUE", "FALSE"):
            return ("const", t == "TRUE")
        if t in ("&", "|", "->", "<->", ")"):
            raise ConditionError(f"condition `{self.text}`: unexpected `{t}`")
        self.names.add(t)
        return ("var", t)

    def holds(self, true_props):
        def ev(n):
            k = n[0]
            if k == "var":
                return n[1] in true_props
            if k == "const":
                return n[1]
            if k == "not":
                return not ev(n[1])
            a, b = ev(n[1]), ev(n[2])
            return {"and": a and b, "or": a or b, "implies": (not a) or b, "iff": a == b}[k]

        return ev(self._tree)
