"""Simulation results as plain, picklable data, and sweeps over any ``concurrent.futures`` executor."""

from __future__ import annotations

import logging
import os
import sys
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Mapping, Optional, Protocol, Sequence, Tuple, Union

import numpy as np

from . import _cybercar
from ._cybercar import AgvReference, AgvState, CarState, RefSample

#: What ``simulate`` accepts: a built-in name, a TOML file path, or a dict shaped like the TOML file.
Scenario = Union[str, "os.PathLike[str]", Mapping[str, Any]]


@dataclass(eq=False)
class SimulationResult:
    """Everything one run produced; every logged signal is a float64 numpy array.

    ``channels["/state"]["x"]`` and ``signals["state.x"]`` are the same array; ``time`` (s) is
    the common sample instants; ``seed`` the noise seed the run used (the scenario's own unless
    overridden). ``metrics`` is the dict ``cybercar run NAME --json`` prints
    (keys as in Table 4; ``None`` where a metric does not apply); ``comfort_class`` its sibling
    ``{"unweighted": label, "weighted": label}``, the ISO 2631-1 Annex C classes of the paper's
    and of the Wd-weighted overall r.m.s. acceleration (empty without accelerations). ``legs``
    lists the planned route's legs (between rests: stops and cusps) as ``cybercar run --json``
    does: ``start_s``, ``end_s``, ``reverse``, ``final_position_error_m`` and
    ``final_heading_error_rad`` (the error when the leg ends; empty without a planned path).
    """

    scenario: str
    vehicle: str
    time: np.ndarray
    channels: Dict[str, Dict[str, np.ndarray]]
    planned_path: np.ndarray
    waypoints: np.ndarray
    metrics: Dict[str, Optional[float]]
    seed: int
    comfort_class: Dict[str, str] = field(default_factory=dict)
    legs: List[Dict[str, Any]] = field(default_factory=list)
    signals: Dict[str, np.ndarray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.signals = {"time": self.time}
        for topic, fields in self.channels.items():
            for name, column in fields.items():
                self.signals[f"{topic.lstrip('/')}.{name}"] = column

    def __getstate__(self) -> Dict[str, Any]:
        # `signals` only re-labels `channels`: rebuilt on unpickling, not sent twice.
        state = dict(self.__dict__)
        del state["signals"]
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.__post_init__()

    def __repr__(self) -> str:
        return (
            f"SimulationResult(scenario={self.scenario!r}, vehicle={self.vehicle!r}, "
            f"samples={len(self.time)}, signals={len(self.signals)})"
        )


def _result(raw: Dict[str, Any]) -> SimulationResult:
    return SimulationResult(
        scenario=raw["scenario"],
        vehicle=raw["vehicle"],
        time=raw["time"],
        channels=raw["channels"],
        planned_path=raw["planned_path"],
        waypoints=raw["waypoints"],
        metrics=raw["metrics"],
        seed=raw["seed"],
        comfort_class=raw.get("comfort_class", {}),
        legs=raw.get("legs", []),
    )


#: What a controller's ``step`` returns: ``(speed_command, steering_command)`` (m/s, rad),
#: optionally with a dict of terms to log on ``/controller``.
StepResult = Union[Tuple[float, float], Tuple[float, float, Mapping[str, float]]]


class CarController(Protocol):
    """A car law of your own for :func:`simulate` (``controller=``): any object with ``step``.

    ``step(reference, state, dt)`` runs once a control period (``dt`` s, the scenario's
    ``period_s``) inside the simulator's loop: ``reference`` is the :class:`RefSample` of the
    trajectory at ``state.t`` (as ``Trajectory.at`` gives it), ``state`` the measured car
    (:class:`CarState`: ``t, x, y, theta, speed, steering``, with the scenario's measurement noise
    if any). It returns ``(speed_command, steering_command)``, or with a third element, a dict of
    numbers logged on ``/controller`` (the first step's keys are its fields). An optional
    ``reset(state)`` is called once, before the first step.
    """

    def step(self, reference: RefSample, state: CarState, dt: float) -> StepResult: ...


class AgvController(Protocol):
    """An AGV law of your own for :func:`simulate` (``controller=`` on an AGV scenario).

    ``step(reference, state, dt)`` returns the motor torques ``(torque_right, torque_left)``
    (N m), optionally with a dict of terms as :class:`CarController`'s. ``reference`` is the
    scenario's :class:`AgvReference` (Soysal's ``v_r``, ``phi_r`` and their derivatives at
    ``state.t``), or for a scenario with a ``[path]`` (the cascade's) the trajectory's
    :class:`RefSample`; ``state`` the measured :class:`AgvState` (pose; speed, yaw rate and
    direction from the wheel encoders). The metrics' velocity and direction errors are against
    the scenario's references. A ``vehicle`` attribute (``"car"`` or ``"agv"``), if present, is
    checked against the scenario.
    """

    def step(
        self, reference: Union[AgvReference, RefSample], state: AgvState, dt: float
    ) -> StepResult: ...


_log = logging.getLogger("cybercar")


def _announce_live(url: str, banner: str) -> None:
    # On stderr for a terminal or a notebook, and to the `cybercar` logger for applications.
    print(banner, file=sys.stderr, flush=True)
    _log.info("live view: %s", url)


def simulate(
    scenario: Scenario,
    seed: Optional[int] = None,
    *,
    controller: Union[None, CarController, AgvController] = None,
    mcap: Union[None, str, "os.PathLike[str]"] = None,
    live: bool = False,
    port: int = 8765,
    speed: float = 1.0,
    decimate: int = 1,
) -> SimulationResult:
    """Runs a scenario, as ``cybercar run SCENARIO [--seed N]`` does.

    ``scenario`` is a built-in name (see :func:`scenarios`), a path to a TOML scenario file, or a
    dict of the same shape as the file. ``seed`` overrides the scenario's seed. The GIL is released
    while the simulation runs, so threads run scenarios in parallel.

    ``controller`` replaces the scenario's ``[controller]`` with a Python object (see
    :class:`CarController` and :class:`AgvController`), run in the same loop at the scenario's
    control period, with the same plant, actuators, noise, disturbances and metrics; that run
    holds the GIL. An ``AttributeError`` in the first step (a controller written for the other
    vehicle) gets a second note saying what this scenario's ``state`` and ``step`` are. An exception raised by its ``step`` propagates
    unchanged, with a note (``add_note``) naming the step and its time; a command that is not a
    finite number raises :class:`SimulationError` naming the step.

    Raises :class:`ScenarioError` for an unknown name or a malformed file or dict (or a
    ``controller`` whose ``vehicle`` is not the scenario's), :class:`PlanError` for a path the planner rejects,
    :class:`ConfigError` for invalid gains, ``TypeError`` for a ``controller`` without ``step``.

    ``mcap=PATH`` also writes the run as an MCAP file for Foxglove (``cybercar run --mcap``'s
    channels; written under a temporary name and renamed when complete). ``live=True`` serves the
    run over Foxglove's WebSocket protocol on ``ws://127.0.0.1:PORT`` (``port``; 0 picks a free
    one), as ``cybercar run --live`` does: the URL is printed on stderr (and logged on the
    ``cybercar`` logger), publishing starts when a client subscribes and goes at ``speed`` x real
    time (0: as fast as the clients take it), and the call returns the result once the run has
    been published. The GIL is released while serving; Ctrl-C (``KeyboardInterrupt``) stops the
    server and propagates. ``decimate`` keeps every N-th sample (and the last) in both. A port in
    use raises :class:`LiveViewError` (also an ``OSError``) naming it; a bad ``port``, ``speed``
    or ``decimate`` raises :class:`ConfigError`. The live view is served before the file is
    written.
    """
    if mcap is not None or live:
        return _result(
            _cybercar.run_scenario_outputs(
                scenario,
                seed,
                controller,
                mcap=mcap,
                live=live,
                port=port,
                speed=speed,
                decimate=decimate,
                on_live=_announce_live,
            )
        )
    if controller is not None:
        return _result(_cybercar.run_scenario_with(scenario, controller, seed))
    return _result(_cybercar.run_scenario(scenario, seed))


def _label(controller: Any) -> str:
    name = getattr(controller, "name", None)
    return name if isinstance(name, str) else type(controller).__name__


def compare(
    controllers: Optional[Sequence[Union[str, CarController]]] = None,
    cases: Optional[Sequence[str]] = None,
    paths: Optional[Sequence[str]] = None,
    seeds: int = 1,
    threads: int = 0,
) -> List[Dict[str, Any]]:
    """Every car law on every path for Table 4's cases A, B, C: the rows ``cybercar compare
    --json`` prints (``[{"controller", "path", "case", "metrics"}, ...]``, controller-major).

    ``controllers`` are kind names (default: every built-in car law, default tuning) and car
    controller objects (see :class:`CarController`), labelled by their ``name`` attribute or
    their class name. An object's rows run its ``step`` in the same scenarios, seeds and means
    as the kinds', in this thread (holding the GIL; the kinds' runs use ``threads`` threads, 0:
    every core); the same object runs every row, its ``reset(state)``, if any, before each run.
    """
    if controllers is None or all(isinstance(c, str) for c in controllers):
        kinds = None if controllers is None else [str(c) for c in controllers]
        return _cybercar.compare(kinds, cases, paths, seeds, threads)
    rows: List[Dict[str, Any]] = []
    for c in controllers:
        if isinstance(c, str):
            rows += _cybercar.compare([c], cases, paths, seeds, threads)
        else:
            rows += _cybercar.compare_object(c, _label(c), cases, paths, seeds)
    return rows


# One unit of work of a sweep: (kind, payload, origin, seed, keep_signals). Plain data only, so it
# pickles for process pools and cluster executors; a file is read here, so workers need no access.
_Job = Tuple[str, Any, str, Optional[int], bool]


def _job(scenario: Scenario, seed: Optional[int], keep_signals: bool) -> _Job:
    if isinstance(scenario, Mapping):
        return ("dict", dict(scenario), "dict", seed, keep_signals)
    if isinstance(scenario, str) and scenario in _cybercar.scenarios():
        return ("name", scenario, scenario, seed, keep_signals)
    path = os.fspath(scenario)
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError:
        # Let the Rust loader report it with the CLI's message.
        return ("name", path, path, seed, keep_signals)
    return ("toml", text, path, seed, keep_signals)


def run_job(job: _Job) -> SimulationResult:
    """Runs one sweep job (public so that executors can import it by name; see :func:`sweep`)."""
    kind, payload, origin, seed, keep_signals = job
    if kind == "toml":
        raw = _cybercar.run_scenario_toml(payload, origin, seed)
    else:
        raw = _cybercar.run_scenario(payload, seed)
    result = _result(raw)
    if not keep_signals:
        empty = np.empty(0)
        result = SimulationResult(
            scenario=result.scenario,
            vehicle=result.vehicle,
            time=empty,
            channels={},
            planned_path=result.planned_path,
            waypoints=result.waypoints,
            metrics=result.metrics,
            seed=result.seed,
            comfort_class=result.comfort_class,
            legs=result.legs,
        )
    return result


def sweep(
    scenarios: Iterable[Scenario],
    executor: Optional[Executor] = None,
    *,
    seeds: Optional[Iterable[Optional[int]]] = None,
    keep_signals: bool = True,
) -> List[SimulationResult]:
    """Runs many scenarios, serially or on any ``concurrent.futures.Executor``.

    Each scenario runs once with its own seed, or, with ``seeds``, once per seed (scenario-major
    order). Results come back in that order whatever the executor. ``executor`` may be a
    ``ThreadPoolExecutor`` (the GIL is released while Rust runs), a ``ProcessPoolExecutor``, or a
    cluster's executor such as ``dask.distributed.Client(...).get_executor()``; ``None`` runs in
    this thread. ``keep_signals=False`` returns only the metrics (and the path), which keeps large
    sweeps light to send between processes.
    """
    seed_list: List[Optional[int]] = [None] if seeds is None else list(seeds)
    jobs = [_job(s, seed, keep_signals) for s in scenarios for seed in seed_list]
    if executor is None:
        return [run_job(j) for j in jobs]
    futures = [executor.submit(run_job, j) for j in jobs]
    return [f.result() for f in futures]
