"""cybercar: comfortable trajectory planning and sliding-mode tracking control, from Python.

The planner, the controllers and the simulator are the Rust crates, not a re-implementation;
this package is a thin layer over the extension module ``cybercar._cybercar``.

- :func:`plan` plans a trajectory (Solea & Nunes 2006, Table 2) and returns a :class:`Trajectory`
  with Table 3's lines (``.segments``, ``.total``) and ``.sample(dt)``, numpy arrays of every
  reference signal.
- The controllers, one class per law of the Rust registry (``LAWS``: kind to class, e.g.
  :class:`TrackingSmc`, the papers' SMCs and the baselines for the car, Soysal's laws for the
  AGV), one ``step(...)`` per control period, for loops of your own. Each ``step`` returns its
  law's output class (``TrackingOutput``, ...), one attribute per term the Rust law declares
  (``Output.TERMS``).
- :func:`simulate` runs a scenario (a built-in from :func:`scenarios`, a TOML file or a dict like
  :func:`scenario` returns) and gives a :class:`SimulationResult`: numpy arrays of every logged
  signal and the metrics ``cybercar run NAME --json`` prints; :func:`sweep` runs many, on any
  ``concurrent.futures.Executor``. ``simulate(name, controller=obj)`` runs a car law of your own
  (any object with ``step(reference, state, dt)``, see :class:`CarController`) in the same loop;
  on an AGV scenario, a law of wheel torques (:class:`AgvController`).
- :func:`compare` runs every car law (the SMCs and the baselines, default tuning) on the paper's
  and the built-in paths for Table 4's cases A, B, C: the rows ``cybercar compare --json`` prints;
  controller objects of your own beside the kind names.

Errors are :class:`CybercarError` subclasses; those caused by the input (:class:`PlanError`,
:class:`ScenarioError`, :class:`ConfigError`) are also ``ValueError``.
"""

from ._cybercar import (
    ConfigError,
    CybercarError,
    LiveViewError,
    PathPoint,
    PlanError,
    RefSample,
    ScenarioError,
    SimulationError,
    Trajectory,
    __version__,
    example_waypoints,
    plan,
    planner_defaults,
    scenario,
    scenarios,
)
from ._cybercar import *  # noqa: F403 -- the controllers: LAWS, LawOutput, every law and output class
from ._cybercar import AgvReference, AgvState, CarState
from ._sim import (
    AgvController,
    CarController,
    SimulationResult,
    StepResult,
    compare,
    run_job,
    simulate,
    sweep,
)

__all__ = [
    "AgvController",
    "AgvReference",
    "AgvState",
    "CarController",
    "CarState",
    "ConfigError",
    "CybercarError",
    "LiveViewError",
    "PathPoint",
    "PlanError",
    "RefSample",
    "ScenarioError",
    "SimulationError",
    "SimulationResult",
    "StepResult",
    "Trajectory",
    "__version__",
    "compare",
    "example_waypoints",
    "plan",
    "planner_defaults",
    "run_job",
    "scenario",
    "scenarios",
    "simulate",
    "sweep",
]
# The controllers, from the registry (the stub's generated section lists them by name).
__all__ += ["LAWS", "LawOutput", "REVERSES"]
__all__ += list(dict.fromkeys(law.Output.__name__ for law in LAWS.values()))
__all__ += [law.__name__ for law in LAWS.values()]
