"""Type stubs of mend's native module (mend._mend); ``import mend`` re-exports every name."""

from os import PathLike
from typing import Any, Callable, Dict, Iterable, List, Literal, Mapping, Optional, Set, Tuple, Union, final


__all__ = [
    "__version__",
    "MendError",
    "ParseError",
    "ScenarioError",
    "Unrealizable",
    "Unrecoverable",
    "RobotError",
    "SynthesisError",
    "Spec",
    "Strategy",
    "StrategyNode",
    "Monitor",
    "Assumption",
    "Relaxation",
    "NewSkill",
    "Repair",
    "Recovered",
    "Scenario",
    "Skill",
    "Run",
    "RunSummary",
    "SimRobot",
    "relax",
    "repair",
    "recover",
]

__version__: str

_StrPath = Union[str, "PathLike[str]"]
_Mode = Literal["standard", "cooperative", "robotics"]
_RepairMode = Literal["cooperative", "standard"]
_SpecFormat = Literal["slugsin", "structuredslugs", "structuredslugsplus"]
#: The true propositions of a state: a set or list of names, or a dict name -> bool.
_Props = Union[Iterable[str], Mapping[str, bool]]
#: An observed step: (x, y, x_next), or {"x": ..., "y": ..., "x_next": ...}.
_Step = Union[Tuple[_Props, _Props, _Props], Mapping[str, _Props]]

class MendError(Exception):
    """Base class of every error mend raises."""

class ParseError(MendError):
    """A spec that does not parse."""

    file: str
    line: int
    """1-based."""
    column: int
    """1-based, in characters."""
    message: str
    """What is wrong and what was expected, without the position."""

class ScenarioError(MendError):
    """A scenario (TOML or env_repair files.json) that cannot be loaded or compiled."""

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    """Scenario errors know the line, not the column: None."""
    message: str

class Unrealizable(MendError):
    """The spec has no winning strategy."""

    explanation: Optional[str]
    """Why, in plain words (None when no reason was found)."""
    message: str

class Unrecoverable(MendError):
    """No new skill makes the relaxed spec realizable."""

    reason: str
    message: str

class RobotError(MendError):
    """The robot failed the run: a method raised (the exception is ``__cause__``), or a reply was malformed."""

class SynthesisError(MendError):
    """Synthesis, repair or recovery gave no answer: out of memory, a time limit, a log that cannot be written, or an internal error."""

@final
class Spec:
    """A GR(1) specification in one of Slugs' formats (structuredslugsplus adds repair's sections)."""

    @staticmethod
    def load(path: _StrPath, format: Optional[_SpecFormat] = None) -> "Spec":
        """Reads a spec file; the format comes from the extension unless given.

        Raises ``ParseError`` (with file, line, column) or ``OSError``."""
    @staticmethod
    def parse(text: str, format: _SpecFormat = "structuredslugsplus", file: str = "<string>") -> "Spec":
        """Parses spec text; ``file`` names it in error messages."""
    @property
    def format(self) -> _SpecFormat: ...
    @property
    def inputs(self) -> List[str]:
        """The environment's variables, in declaration order (an integer by its name)."""
    @property
    def outputs(self) -> List[str]:
        """The system's variables, in declaration order."""
    @property
    def sections(self) -> Dict[str, List[str]]:
        """Each non-empty section's formulas as structuredslugs text, by header without brackets (``"ENV_TRANS"``)."""
    def to_string(self, format: Optional[_SpecFormat] = None) -> str:
        """The spec as text in ``format`` (default: the one it was read in)."""
    def is_realizable(self, mode: _Mode = "standard") -> bool:
        """Whether a strategy exists (``"cooperative"``: Slugs' --cooperativeGR1Strategy; ``"robotics"``: --sysInitRoboticsSemantics)."""
    def synthesize(self, mode: _Mode = "standard") -> "Strategy":
        """The explicit strategy, as ``mend synth --explicitStrategy``; raises ``Unrealizable`` with an explanation."""
    def explain(self, mode: _Mode = "standard") -> Optional[str]:
        """Why the spec is unrealizable, in plain words; None when it is realizable."""

@final
class StrategyNode:
    """One node of an explicit strategy."""

    id: int
    rank: int
    """The system goal the node pursues (index into [SYS_LIVENESS])."""
    successors: List[int]
    """Successor node numbers, one per admissible next input."""
    @property
    def inputs(self) -> Dict[str, bool]:
        """Input values (an integer as Slugs' bits, ``x@0.0.5``)."""
    @property
    def outputs(self) -> Dict[str, bool]: ...

@final
class Strategy:
    """An explicit strategy: Slugs' Mealy machine over full states."""

    def to_slugs_json(self) -> str:
        """Slugs' JSON, byte-identical to ``mend synth --explicitStrategy --jsonOutput``."""
    def to_text(self) -> str:
        """Slugs' text layout."""
    @property
    def variables(self) -> List[str]: ...
    @property
    def nodes(self) -> List[StrategyNode]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, key: int, /) -> StrategyNode: ...

@final
class Assumption:
    """An environment safety assumption of a spec."""

    section: Literal["ENV_TRANS", "ENV_TRANS_HARD"]
    index: int
    """Its position among the section's formulas, 0 first."""
    line: Optional[int]
    """The source line (None for generated formulas)."""
    text: str
    kind: Literal["skill", "hard"]
    """Which disjunct relaxing it adds: the controllable part of the step (Formula 3) or all of it (Formula 2)."""

@final
class Monitor:
    """The environment safety monitor of a spec (Formula 1), compiled once."""

    def __new__(cls, spec: Spec) -> "Monitor": ...
    def check(self, x: _Props, y: _Props, x_next: _Props) -> List[Assumption]:
        """The assumptions the step violates, in spec order (empty: admitted). Raises ValueError for unknown names."""
    @property
    def assumptions(self) -> List[Assumption]: ...

@final
class Relaxation:
    spec: Spec
    """The relaxed spec."""
    relaxed: List[str]
    """The relaxed assumptions, as written before."""
    rotation: int
    """How far the system goals were rotated."""

def relax(spec: Spec, step: _Step, rank: Optional[int] = None) -> Relaxation:
    """Relaxes the assumptions ``step`` violates (Formulas 2-4); ``rank`` rotates the goals to start at the one pursued."""

@final
class NewSkill:
    """A skill repair added."""

    @property
    def name(self) -> str: ...
    @property
    def skill_type(self) -> Literal["mobile", "manipulation"]: ...
    @property
    def primitive(self) -> str:
        """env_repair's name of what executes it (``"move_base"``, ``"pickup"``, ``"dropoff"``)."""
    @property
    def derived_from(self) -> str: ...
    @property
    def path(self) -> List[str]:
        """Its transitions in words (``"block: ee -> t0"``)."""
    def to_dict(self) -> Dict[str, Any]:
        """Everything, as ``mend repair --json`` writes it."""

@final
class Repair:
    skills: List[NewSkill]
    """The new skills (empty: the spec was realizable already)."""
    spec: Spec
    """The spec with the new skills."""

#: ``feasible(skill, step) -> bool``: a motion planner's judgement of one transition of a proposed skill
#: (both as dicts: the skill as ``NewSkill.to_dict()``, the step with ``pre``, ``post`` and ``description``).
_Feasible = Callable[[Dict[str, Any], Dict[str, Any]], bool]

def repair(
    spec: Spec,
    feasible: Optional[_Feasible] = None,
    mode: _RepairMode = "cooperative",
    scenario: Optional["Scenario"] = None,
    seed: int = 42,
) -> Repair:
    """New skills that make an unrealizable spec realizable; raises ``Unrecoverable``.

    ``scenario`` adds its geometry (which moves are possible) to the search and the check."""

@final
class Recovered:
    outcome: Literal["relaxed", "repaired"]
    violated: List[Assumption]
    relaxed: List[str]
    new_skills: List[NewSkill]
    spec: Spec
    """The spec to run next."""
    strategy: Strategy
    """Its strategy, verified."""
    timings: Dict[str, float]
    """Milliseconds per stage: monitor, relax, realizability, repair, resynthesis, verify, total."""

def recover(
    spec: Spec,
    step: _Step,
    rank: Optional[int] = None,
    feasible: Optional[_Feasible] = None,
    scenario: Optional["Scenario"] = None,
    mode: _RepairMode = "cooperative",
) -> Recovered:
    """One whole recovery (``mend recover``): monitor, relax, repair if needed, resynthesize, verify.

    Raises ``Unrecoverable``, or ValueError when the step violates nothing."""

@final
class Skill:
    name: str
    skill_type: Literal["mobile", "manipulation"]
    primitive: Literal["move_base", "pick", "place"]
    initial: List[Set[str]]
    steps: List[Tuple[Set[str], List[Set[str]]]]
    finals: List[Set[str]]

@final
class Scenario:
    """A robot task as written in TOML (or env_repair's files.json)."""

    @staticmethod
    def load(path: _StrPath, base_dir: Optional[_StrPath] = None) -> "Scenario":
        """Raises ``ScenarioError`` (file, line) or ``OSError``."""
    @staticmethod
    def parse(text: str, file: str = "<string>") -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def regions(self) -> Dict[str, Tuple[List[float], List[float]]]:
        """Each region's box: (lower corner, upper corner); the end effector is left out."""
    @property
    def region_types(self) -> Dict[str, Literal["mobile", "manipulation"]]: ...
    @property
    def objects(self) -> List[Dict[str, Any]]:
        """name, category, type, locations, initial (a location or a pose)."""
    @property
    def inputs(self) -> Dict[str, bool]:
        """The user inputs and their initial values."""
    @property
    def skills(self) -> List[Skill]: ...
    def compile(self) -> Spec:
        """The structuredslugsplus spec of the task."""
    def compiled_text(self) -> str:
        """The spec's text exactly as ``mend compile`` writes it."""
    def ground(self, poses: Mapping[str, Any]) -> Set[str]:
        """The true input propositions at ``poses`` (``{"objects": {...}, "ee": [...], "user_inputs": {...}}``)."""

@final
class SimRobot:
    """mend's simulator as a robot object with the protocol's methods."""

    def __new__(cls, scenario: Scenario, seed: Optional[int] = None) -> "SimRobot": ...
    def read(self) -> Dict[str, Any]:
        """One simulator step, then the reading (time, inputs, skill, events)."""
    def execute(self, command: Mapping[str, Any]) -> None: ...
    def stop(self) -> None: ...
    def feasible(self, question: Mapping[str, Any]) -> Optional[bool]: ...
    def poses(self) -> Dict[str, Any]: ...
    @property
    def time(self) -> float: ...

@final
class RunSummary:
    status: Literal["ok", "timeout", "unrecoverable", "stalled"]
    """As the log's ``run_finished`` spells it: ``ok`` = the cycles asked for were done."""
    reason: Optional[str]
    """Why it was unrecoverable or stalled."""
    cycles: int
    violations: int
    new_skills: List[str]
    recovery_seconds: List[float]
    time: float
    """The robot's clock at the end, seconds."""

@final
class Run:
    """The execution loop of ``mend run`` (Algorithm 1) with the simulator or a Python robot.

    A robot object has the JSON-lines protocol's commands as methods, each taking and returning
    plain dicts as the README's protocol section spells them (without ``id``): ``read() -> reading``,
    ``execute(command) -> None`` (or ``{"ok": False, "error": ...}``), ``stop()``, and optionally
    ``feasible(question) -> bool | None`` and ``bye(status)``.
    """

    def __new__(
        cls,
        scenario: Scenario,
        robot: Union[Literal["sim"], Any, None] = None,
        log: Optional[_StrPath] = None,
        report: Optional[_StrPath] = None,
        until_time: Optional[float] = None,
        cycles: Optional[int] = None,
        seed: Optional[int] = None,
        progress_timeout: Optional[float] = None,
        on_event: Optional[Callable[[Dict[str, Any]], None]] = None,
    ) -> "Run": ...
    def run(self) -> RunSummary:
        """Runs until the cycles, the time limit, an unrecoverable violation or a stall.

        Raises ``RobotError`` (the robot's exception as ``__cause__``) or KeyboardInterrupt;
        the log is complete either way, and the robot is still sent ``stop()`` and ``bye("error")``. An exception from ``on_event`` is raised at the end;
        a log or report that cannot be written is an ``OSError``."""
    @property
    def events(self) -> List[Dict[str, Any]]:
        """Every event of the last run, as its log line."""
