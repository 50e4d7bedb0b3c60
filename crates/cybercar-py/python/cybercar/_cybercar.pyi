"""Type stubs of the extension module (checked against the build by mypy.stubtest)."""

import os
from typing import Any, Callable, ClassVar, Dict, List, Mapping, Optional, Sequence, Tuple, Union, final

from typing_extensions import Self, disjoint_base

import numpy as np
import numpy.typing as npt

__all__ = [
    "__version__",
    "CybercarError",
    "PlanError",
    "ScenarioError",
    "ConfigError",
    "SimulationError",
    "LiveViewError",
    "plan",
    "planner_defaults",
    "example_waypoints",
    "Trajectory",
    "RefSample",
    "PathPoint",
    "run_scenario",
    "run_scenario_toml",
    "run_scenario_with",
    "run_scenario_outputs",
    "CarState",
    "AgvState",
    "AgvReference",
    "CarStepper",
    "scenarios",
    "scenario",
    "compare",
    "compare_object",
]

__version__: str

class CybercarError(Exception): ...
class PlanError(CybercarError, ValueError): ...
class ScenarioError(CybercarError, ValueError): ...
class ConfigError(CybercarError, ValueError): ...
class SimulationError(CybercarError): ...
class LiveViewError(CybercarError, OSError): ...

# A waypoint dict: x, y (m), theta (rad, optional), and for routes stop (bool), dwell_s (s),
# name (str) and speed_max (m/s, to the next waypoint).
_WaypointsLike = Union[
    Sequence[Mapping[str, Union[float, bool, str, None]]], npt.ArrayLike
]

# options: the PlannerConfig fields (floats; max_iterations an int) and objective =
# "paper" | "min-time" | "peaks-only"; speed_max and jerk_max default to inf (none);
# start_speed (m/s) and start_accel (m/s^2) default to 0 (at rest).
# waypoints may also be a GeoJSON route: a path to the file, or the GeoJSON as a dict; origin is
# (lat, lon) in degrees, for a GeoJSON route only.
def plan(
    waypoints: Union[_WaypointsLike, str, "os.PathLike[str]", Mapping[str, Any]],
    *,
    origin: Optional[Tuple[float, float]] = None,
    **options: Union[float, str],
) -> Trajectory: ...
def planner_defaults() -> Dict[str, Any]: ...
def example_waypoints(name: str = "solea") -> npt.NDArray[np.float64]: ...

_ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]

def run_scenario(scenario: _ScenarioLike, seed: Optional[int] = None) -> Dict[str, Any]: ...
def run_scenario_toml(text: str, origin: str, seed: Optional[int] = None) -> Dict[str, Any]: ...
def run_scenario_with(
    scenario: _ScenarioLike, controller: Any, seed: Optional[int] = None
) -> Dict[str, Any]: ...
def run_scenario_outputs(
    scenario: _ScenarioLike,
    seed: Optional[int] = None,
    controller: Any = None,
    *,
    mcap: Union[None, str, "os.PathLike[str]"] = None,
    live: bool = False,
    port: int = 8765,
    speed: float = 1.0,
    decimate: int = 1,
    on_live: Optional[Callable[[str, str], object]] = None,
) -> Dict[str, Any]: ...
@final
class CarState:
    """The measured car a controller object's ``step`` reads (SI units)."""

    def __new__(
        cls,
        *,
        t: float = 0.0,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        speed: float = 0.0,
        steering: float = 0.0,
    ) -> CarState: ...
    @property
    def t(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def speed(self) -> float: ...
    @property
    def steering(self) -> float: ...

@final
class AgvState:
    """The measured AGV an AGV controller object's ``step`` reads (SI units)."""

    def __new__(
        cls,
        *,
        t: float = 0.0,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        v: float = 0.0,
        phi_dot: float = 0.0,
        phi: float = 0.0,
    ) -> AgvState: ...
    @property
    def t(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def v(self) -> float: ...
    @property
    def phi_dot(self) -> float: ...
    @property
    def phi(self) -> float: ...

@final
class AgvReference:
    """Soysal's velocity and direction references at one instant (SI units)."""

    @property
    def t(self) -> float: ...
    @property
    def v(self) -> float: ...
    @property
    def v_dot(self) -> float: ...
    @property
    def phi(self) -> float: ...
    @property
    def phi_dot(self) -> float: ...
    @property
    def phi_ddot(self) -> float: ...

# The car loop stepped with supplied commands (cybercar.gym's engine); obs and actions are arrays.
@final
class CarStepper:
    def __new__(
        cls,
        scenario: _ScenarioLike,
        preview_s: Sequence[float] = ...,
        lateral_weight: float = 1.0,
        heading_weight: float = 1.0,
        comfort_weight: float = 0.01,
    ) -> CarStepper: ...
    def reset(
        self, seed: int, offset: Tuple[float, float, float] = ...
    ) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: Union[npt.NDArray[np.float32], npt.NDArray[np.float64], Sequence[float]]
    ) -> Tuple[npt.NDArray[np.float32], float, bool, bool]: ...
    def metrics(self) -> Optional[Dict[str, Optional[float]]]: ...
    @property
    def time(self) -> float: ...
    @property
    def period_s(self) -> float: ...
    @property
    def trajectory_duration_s(self) -> float: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def limits(self) -> Tuple[float, float]: ...
def scenarios() -> List[str]: ...
def scenario(name: _ScenarioLike) -> Dict[str, Any]: ...
def compare(
    controllers: Optional[Sequence[str]] = None,
    cases: Optional[Sequence[str]] = None,
    paths: Optional[Sequence[str]] = None,
    seeds: int = 1,
    threads: int = 0,
) -> List[Dict[str, Any]]: ...
def compare_object(
    controller: Any,
    label: str,
    cases: Optional[Sequence[str]] = None,
    paths: Optional[Sequence[str]] = None,
    seeds: int = 1,
) -> List[Dict[str, Any]]: ...

@final
class Trajectory:
    @property
    def segments(self) -> List[Dict[str, float]]: ...
    @property
    def total(self) -> Dict[str, float]: ...
    @property
    def duration(self) -> float: ...
    @property
    def length(self) -> float: ...
    @property
    def wheelbase(self) -> float: ...
    @property
    def waypoints(self) -> npt.NDArray[np.float64]: ...
    @property
    def waypoint_speeds(self) -> npt.NDArray[np.float64]: ...
    @property
    def origin(self) -> Optional[Tuple[float, float]]: ...
    @property
    def legs(self) -> List[Dict[str, Union[int, float, bool]]]: ...
    @property
    def stops(self) -> List[Dict[str, Union[int, float, str, None]]]: ...
    @property
    def options(self) -> Dict[str, Any]: ...
    def at(self, t: float) -> RefSample: ...
    def closest_point(self, x: float, y: float) -> PathPoint: ...
    def point_at(self, s: float) -> PathPoint: ...
    def sample(self, dt: float) -> Dict[str, npt.NDArray[np.float64]]: ...
    def __reduce__(self) -> tuple[Any, tuple[Any]]: ...

@final
class RefSample:
    def __new__(
        cls,
        *,
        t: float = 0.0,
        s: float = 0.0,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        v: float = 0.0,
        w: float = 0.0,
        curvature: float = 0.0,
        accel_long: float = 0.0,
        accel_lat: float = 0.0,
        w_dot: float = 0.0,
        steering: float = 0.0,
        gear: int = 1,
    ) -> RefSample: ...
    @property
    def t(self) -> float: ...
    @property
    def s(self) -> float: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def v(self) -> float: ...
    @property
    def w(self) -> float: ...
    @property
    def curvature(self) -> float: ...
    @property
    def accel_long(self) -> float: ...
    @property
    def accel_lat(self) -> float: ...
    @property
    def w_dot(self) -> float: ...
    @property
    def steering(self) -> float: ...
    @property
    def gear(self) -> int: ...

@final
class PathPoint:
    def __new__(
        cls,
        *,
        x: float = 0.0,
        y: float = 0.0,
        theta: float = 0.0,
        curvature: float = 0.0,
        s: float = 0.0,
    ) -> PathPoint: ...
    @property
    def x(self) -> float: ...
    @property
    def y(self) -> float: ...
    @property
    def theta(self) -> float: ...
    @property
    def curvature(self) -> float: ...
    @property
    def s(self) -> float: ...

# --- controllers: generated by scripts/gen_control_stub.py from the registry; do not edit ---

__all__ += [
    "LawOutput",
    "LAWS",
    "REVERSES",
    "TrackingOutput",
    "PathFollowingOutput",
    "PolarOutput",
    "PurePursuitOutput",
    "StanleyOutput",
    "KanayamaOutput",
    "LqrOutput",
    "CmsmcOutput",
    "TrackingSmc",
    "PathFollowingSmc",
    "PolarSmc",
    "PurePursuit",
    "Stanley",
    "Kanayama",
    "Lqr",
    "Cmsmc",
    "SwitchingSmc",
]

@disjoint_base
class LawOutput:
    def __new__(cls, values: Sequence[float]) -> Self: ...
    @property
    def values(self) -> tuple[float, ...]: ...
    def to_dict(self) -> Dict[str, Union[float, bool]]: ...
    def __eq__(self, other: object, /) -> bool: ...
    def __reduce__(self) -> tuple[type[Self], tuple[List[float]]]: ...

class TrackingOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def xe(self) -> float: ...  # m
    @property
    def ye(self) -> float: ...  # m
    @property
    def theta_e(self) -> float: ...  # rad
    @property
    def xe_dot(self) -> float: ...  # m/s
    @property
    def ye_dot(self) -> float: ...  # m/s
    @property
    def theta_e_dot(self) -> float: ...  # rad/s
    @property
    def s1(self) -> float: ...  # m/s
    @property
    def s2(self) -> float: ...  # m/s
    @property
    def accel_equivalent(self) -> float: ...  # m/s^2
    @property
    def accel_switching(self) -> float: ...  # m/s^2
    @property
    def accel(self) -> float: ...  # m/s^2
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def turn_rate_equivalent(self) -> float: ...  # rad/s
    @property
    def turn_rate_switching(self) -> float: ...  # rad/s
    @property
    def steering_feedforward(self) -> float: ...  # rad
    @property
    def steering(self) -> float: ...  # rad
    @property
    def law_weight(self) -> float: ...  # unitless
    @property
    def guarded(self) -> bool: ...  # flag
    @property
    def limited(self) -> bool: ...  # flag

class PathFollowingOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def ye_control_point(self) -> float: ...  # m
    @property
    def theta_e(self) -> float: ...  # rad
    @property
    def ye_dot(self) -> float: ...  # m/s
    @property
    def theta_e_dot(self) -> float: ...  # rad/s
    @property
    def s_dot(self) -> float: ...  # m/s
    @property
    def s(self) -> float: ...  # m/s
    @property
    def law_equivalent(self) -> float: ...  # rad/s or rad/s^2
    @property
    def law_switching(self) -> float: ...  # rad/s or rad/s^2
    @property
    def steering_rate(self) -> float: ...  # rad/s
    @property
    def steering_feedforward(self) -> float: ...  # rad
    @property
    def steering(self) -> float: ...  # rad
    @property
    def law_weight(self) -> float: ...  # unitless
    @property
    def guarded(self) -> bool: ...  # flag
    @property
    def limited(self) -> bool: ...  # flag
    @property
    def ye(self) -> float: ...  # ye_control_point

class PolarOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def rho(self) -> float: ...  # m
    @property
    def phi(self) -> float: ...  # rad
    @property
    def alpha(self) -> float: ...  # rad
    @property
    def rho_d(self) -> float: ...  # m
    @property
    def phi_d(self) -> float: ...  # rad
    @property
    def alpha_d(self) -> float: ...  # rad
    @property
    def rho_e(self) -> float: ...  # m
    @property
    def phi_e(self) -> float: ...  # rad
    @property
    def theta_e(self) -> float: ...  # rad
    @property
    def xe(self) -> float: ...  # m
    @property
    def ye(self) -> float: ...  # m
    @property
    def cart_theta_e(self) -> float: ...  # rad
    @property
    def xe_dot(self) -> float: ...  # m/s
    @property
    def ye_dot(self) -> float: ...  # m/s
    @property
    def theta_e_dot(self) -> float: ...  # rad/s
    @property
    def s1(self) -> float: ...  # m/s
    @property
    def s2(self) -> float: ...  # rad/s
    @property
    def accel_equivalent(self) -> float: ...  # m/s^2
    @property
    def accel_switching(self) -> float: ...  # m/s^2
    @property
    def accel(self) -> float: ...  # m/s^2
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def turn_accel_equivalent(self) -> float: ...  # rad/s^2
    @property
    def turn_accel_switching(self) -> float: ...  # rad/s^2
    @property
    def turn_rate(self) -> float: ...  # rad/s
    @property
    def steering_feedforward(self) -> float: ...  # rad
    @property
    def steering(self) -> float: ...  # rad
    @property
    def law_weight(self) -> float: ...  # unitless
    @property
    def guarded(self) -> bool: ...  # flag
    @property
    def limited(self) -> bool: ...  # flag

class PurePursuitOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def look_ahead(self) -> float: ...  # m
    @property
    def goal_extension(self) -> float: ...  # m
    @property
    def chord(self) -> float: ...  # m
    @property
    def sin_alpha(self) -> float: ...  # unitless
    @property
    def curvature(self) -> float: ...  # 1/m
    @property
    def steering(self) -> float: ...  # rad
    @property
    def along_error(self) -> float: ...  # m
    @property
    def speed_error(self) -> float: ...  # m/s
    @property
    def speed_feedforward(self) -> float: ...  # m/s
    @property
    def speed_feedback(self) -> float: ...  # m/s
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def guarded(self) -> bool: ...  # flag
    @property
    def limited(self) -> bool: ...  # flag

class StanleyOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def cross_track_error(self) -> float: ...  # m
    @property
    def heading_term(self) -> float: ...  # rad
    @property
    def cross_track_term(self) -> float: ...  # rad
    @property
    def yaw_damping_term(self) -> float: ...  # rad
    @property
    def steering(self) -> float: ...  # rad
    @property
    def along_error(self) -> float: ...  # m
    @property
    def speed_error(self) -> float: ...  # m/s
    @property
    def speed_feedforward(self) -> float: ...  # m/s
    @property
    def speed_feedback(self) -> float: ...  # m/s
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def limited(self) -> bool: ...  # flag

class KanayamaOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def x_error(self) -> float: ...  # m
    @property
    def y_error(self) -> float: ...  # m
    @property
    def theta_error(self) -> float: ...  # rad
    @property
    def speed_law(self) -> float: ...  # m/s
    @property
    def turn_rate(self) -> float: ...  # rad/s
    @property
    def steering_feedforward(self) -> float: ...  # rad
    @property
    def law_weight(self) -> float: ...  # unitless
    @property
    def steering(self) -> float: ...  # rad
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def limited(self) -> bool: ...  # flag

class LqrOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def lateral_error(self) -> float: ...  # m
    @property
    def heading_error(self) -> float: ...  # rad
    @property
    def k_lateral(self) -> float: ...  # rad/m
    @property
    def k_heading(self) -> float: ...  # unitless
    @property
    def steering_feedforward(self) -> float: ...  # rad
    @property
    def steering_feedback(self) -> float: ...  # rad
    @property
    def steering(self) -> float: ...  # rad
    @property
    def along_error(self) -> float: ...  # m
    @property
    def speed_error(self) -> float: ...  # m/s
    @property
    def speed_feedforward(self) -> float: ...  # m/s
    @property
    def speed_feedback(self) -> float: ...  # m/s
    @property
    def speed(self) -> float: ...  # m/s
    @property
    def limited(self) -> bool: ...  # flag

class CmsmcOutput(LawOutput):
    TERMS: ClassVar[tuple[tuple[str, str], ...]]
    ALIASES: ClassVar[tuple[tuple[str, tuple[str, ...]], ...]]
    @property
    def eps_v(self) -> float: ...  # m/s
    @property
    def eps_phi(self) -> float: ...  # rad/s
    @property
    def u_eq_right(self) -> float: ...  # N m
    @property
    def u_eq_left(self) -> float: ...  # N m
    @property
    def u_sw_right(self) -> float: ...  # N m
    @property
    def u_sw_left(self) -> float: ...  # N m
    @property
    def u_right(self) -> float: ...  # N m
    @property
    def u_left(self) -> float: ...  # N m
    @property
    def limited(self) -> bool: ...  # flag
    @property
    def eps(self) -> tuple[float, float]: ...  # eps_v, eps_phi
    @property
    def u_equivalent(self) -> tuple[float, float]: ...  # u_eq_right, u_eq_left
    @property
    def u_switching(self) -> tuple[float, float]: ...  # u_sw_right, u_sw_left
    @property
    def u(self) -> tuple[float, float]: ...  # u_right, u_left

@final
class TrackingSmc:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[TrackingOutput]]
    def __new__(cls, **config: Any) -> TrackingSmc: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def reset(self, speed: float) -> None: ...
    @property
    def speed_command(self) -> float: ...
    def step(
        self,
        reference: RefSample,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> TrackingOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class PathFollowingSmc:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[PathFollowingOutput]]
    def __new__(cls, **config: Any) -> PathFollowingSmc: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def reset(self, steering: float) -> None: ...
    @property
    def look_ahead(self) -> float: ...
    def step(
        self,
        point: PathPoint,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        accel: float,
        dt: float,
    ) -> PathFollowingOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class PolarSmc:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[PolarOutput]]
    def __new__(cls, **config: Any) -> PolarSmc: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def reset(self, speed: float, turn_rate: float) -> None: ...
    def step(
        self,
        reference: RefSample,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> PolarOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class PurePursuit:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[PurePursuitOutput]]
    def __new__(cls, **config: Any) -> PurePursuit: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def goal_distance(self, speed: float) -> float: ...
    def step(
        self,
        reference: RefSample,
        foot: PathPoint,
        goal: PathPoint,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> PurePursuitOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class Stanley:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[StanleyOutput]]
    def __new__(cls, **config: Any) -> Stanley: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def tracked_point(self, x: float, y: float, theta: float) -> tuple[float, float]: ...
    def step(
        self,
        reference: RefSample,
        point: PathPoint,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> StanleyOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class Kanayama:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[KanayamaOutput]]
    def __new__(cls, **config: Any) -> Kanayama: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def step(
        self,
        reference: RefSample,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> KanayamaOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class Lqr:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[LqrOutput]]
    def __new__(cls, **config: Any) -> Lqr: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def tracked_point(self, x: float, y: float, theta: float) -> tuple[float, float]: ...
    def step(
        self,
        reference: RefSample,
        point: PathPoint,
        x: float,
        y: float,
        theta: float,
        speed: float,
        steering: float,
        dt: float,
    ) -> LqrOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class Cmsmc:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[CmsmcOutput]]
    def __new__(cls, **config: Any) -> Cmsmc: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def reset(self, u: Sequence[float]) -> None: ...
    def step(self, reference: Sequence[float], state: Sequence[float]) -> CmsmcOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

@final
class SwitchingSmc:
    KIND: ClassVar[str]
    VEHICLE: ClassVar[str]
    READS: ClassVar[str]
    Output: ClassVar[type[CmsmcOutput]]
    def __new__(cls, **config: Any) -> SwitchingSmc: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    def step(
        self,
        reference: Sequence[float],
        state: Sequence[float],
        reference_rate: Sequence[float],
        drift: Sequence[float],
    ) -> CmsmcOutput: ...
    def __getnewargs_ex__(self) -> tuple[tuple[()], Dict[str, Any]]: ...
    def __getstate__(self) -> List[float]: ...
    def __setstate__(self, state: Sequence[float]) -> None: ...

LAWS: Dict[str, type[Union[TrackingSmc, PathFollowingSmc, PolarSmc, PurePursuit, Stanley, Kanayama, Lqr, Cmsmc, SwitchingSmc]]]
REVERSES: Dict[str, bool]

# --- end of the generated controllers ---
