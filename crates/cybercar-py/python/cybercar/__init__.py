"""cybercar: comfortable trajectory planning and sliding-mode tracking control, from Python.

The planner, the controllers and the simulator are the Rust crates, not a re-implementation;
this package is a thin layer over the extension module ``cybercar._cybercar``.
"""

from ._cybercar import (
    ConfigError,
    CybercarError,
    PlanError,
    ScenarioError,
    SimulationError,
    __version__,
)

__all__ = [
    "ConfigError",
    "CybercarError",
    "PlanError",
    "ScenarioError",
    "SimulationError",
    "__version__",
]
