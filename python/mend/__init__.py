"""mend: keep a robot's GR(1) controller working when the world breaks its assumptions.

The pipeline of the paper's Algorithm 1 as Python objects:

- ``Spec`` (Slugs' formats) -> ``Spec.synthesize()`` -> ``Strategy``
  (``to_slugs_json()`` is byte-identical to ``mend synth``);
- ``Monitor(spec).check(x, y, x_next)`` names the violated assumptions;
- ``relax``, ``repair`` and ``recover`` (relax, repair, resynthesize, verify);
- ``Scenario.load(path)`` (TOML or env_repair's files.json): ``compile()``, ``ground(poses)``;
- ``Run(scenario, robot)``: the execution loop with the simulator or a Python robot.

Every error is a subclass of ``MendError``.
"""

from ._mend import (
    Assumption,
    MendError,
    Monitor,
    NewSkill,
    ParseError,
    Recovered,
    Relaxation,
    Repair,
    RobotError,
    Run,
    RunSummary,
    Scenario,
    ScenarioError,
    SimRobot,
    Skill,
    Spec,
    Strategy,
    StrategyNode,
    SynthesisError,
    Unrealizable,
    Unrecoverable,
    __version__,
    recover,
    relax,
    repair,
)

__all__ = [
    "Assumption",
    "MendError",
    "Monitor",
    "NewSkill",
    "ParseError",
    "Recovered",
    "Relaxation",
    "Repair",
    "RobotError",
    "Run",
    "RunSummary",
    "Scenario",
    "ScenarioError",
    "SimRobot",
    "Skill",
    "Spec",
    "Strategy",
    "StrategyNode",
    "SynthesisError",
    "Unrealizable",
    "Unrecoverable",
    "__version__",
    "recover",
    "relax",
    "repair",
]
