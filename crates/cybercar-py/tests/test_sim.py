"""simulate(), scenarios(), scenario(): equal to `cybercar run`, arrays, and bad input."""

import math
import pickle
import shutil
import threading
import time
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import cybercar
from conftest import ROOT, cli_error, cli_json, run_cli

SCENARIO_DIR = ROOT / "crates" / "cybercar-sim" / "scenarios"


@pytest.fixture(scope="module")
def solea_a() -> cybercar.SimulationResult:
    return cybercar.simulate("solea-a")


def test_scenarios_are_the_cli_list() -> None:
    listed = [line.split()[0] for line in run_cli("list").stdout.splitlines() if line.strip()]
    assert cybercar.scenarios() == listed
    assert {"solea-a", "solea-g", "soysal-fig5", "agv-cascade"} <= set(listed)


def test_metrics_equal_the_cli(solea_a: cybercar.SimulationResult) -> None:
    cli = cli_json("run", "solea-a", "--json")
    assert cli["scenario"] == solea_a.scenario == "solea-a"
    # Same Rust run, deterministic, and JSON prints f64 round-trip exactly: identical.
    assert solea_a.metrics == cli["metrics"]
    assert solea_a.seed == cybercar.scenario("solea-a")["seed"]  # the file's own seed


def test_seed_override_equals_the_cli() -> None:
    py = cybercar.simulate("solea-c", seed=7)
    assert py.metrics == cli_json("run", "solea-c", "--seed", "7", "--json")["metrics"]
    assert py.seed == 7
    other = cybercar.simulate("solea-c", seed=8)
    assert other.metrics["rms_lateral_error_m"] != py.metrics["rms_lateral_error_m"]


def test_signals_are_float64_arrays(solea_a: cybercar.SimulationResult) -> None:
    n = len(solea_a.time)
    assert n > 1000 and solea_a.time.dtype == np.float64
    assert np.all(np.diff(solea_a.time) > 0)
    assert {"/reference", "/state", "/command", "/errors", "/controller"} <= set(solea_a.channels)
    for topic, fields in solea_a.channels.items():
        for name, column in fields.items():
            assert isinstance(column, np.ndarray), (topic, name)
            assert column.dtype == np.float64 and column.shape == (n,), (topic, name)
            # The flat view is the same array under "topic.field".
            assert solea_a.signals[f"{topic[1:]}.{name}"] is column
    assert solea_a.signals["time"] is solea_a.time
    assert solea_a.planned_path.shape[1] == 2 and solea_a.planned_path.dtype == np.float64
    assert solea_a.waypoints.shape == (16, 3)
    np.testing.assert_array_equal(solea_a.waypoints, cybercar.example_waypoints())
    assert solea_a.vehicle == "car"


def test_logged_errors_agree_with_metrics(solea_a: cybercar.SimulationResult) -> None:
    ye = solea_a.signals["errors.ye"]
    # The log is decimated (every 10th step) and the metrics use every step: the logged
    # maximum can only be at or below the metric's. The factor 0.5 only says the logged trace is
    # the same run (a 10x decimation of a smooth error loses far less than half its peak).
    assert np.max(np.abs(ye)) <= solea_a.metrics["max_lateral_error_m"]
    assert np.max(np.abs(ye)) > 0.5 * solea_a.metrics["max_lateral_error_m"]


def test_agv_scenario() -> None:
    r = cybercar.simulate("soysal-fig5")
    assert r.vehicle == "agv"
    assert r.metrics == cli_json("run", "soysal-fig5", "--json")["metrics"]


def test_toml_path_and_dict_give_the_same_run(tmp_path: Path, solea_a: cybercar.SimulationResult) -> None:
    f = tmp_path / "mine.toml"
    shutil.copy(SCENARIO_DIR / "solea-a.toml", f)
    assert cybercar.simulate(f).metrics == solea_a.metrics
    assert cybercar.simulate(str(f)).metrics == solea_a.metrics
    d = cybercar.scenario("solea-a")
    assert d["name"] == "solea-a" and d["controller"]["kind"] == "tracking-smc"
    assert cybercar.simulate(d).metrics == solea_a.metrics


def test_the_controller_dict_is_the_laws_keyword_arguments() -> None:
    d = cybercar.scenario("solea-a")
    keys = {k: v for k, v in d["controller"].items() if k != "kind"}
    # The same names (and values) as the class's keyword arguments: its config round-trips.
    assert cybercar.TrackingSmc(**keys).config == keys
    assert keys["limits"]["steering_max"] == 1.0  # the built-in's, the actuator's limit


def test_a_controller_with_only_its_kind_runs_its_defaults() -> None:
    d = cybercar.scenario("solea-a")
    d["duration_s"] = 5.0
    d["controller"] = {"kind": "polar-smc"}
    r = cybercar.simulate(d)
    assert r.metrics["duration_s"] == pytest.approx(5.0, abs=1e-9)
    assert "rho_e" in r.channels["/controller"]
    back = cybercar.scenario("solea-a")
    back["controller"] = {"kind": "tracking-smc", "k2": 0.5, "gains1": {"q": 1.0, "p": 1.0}}
    assert cybercar.simulate(back).metrics["duration_s"] > 5.0


def test_a_key_of_another_law_is_a_scenario_error() -> None:
    d = cybercar.scenario("solea-a")
    d["controller"] = {"kind": "path-following-smc", "k2": 0.5}
    with pytest.raises(cybercar.ScenarioError, match="unknown field `k2`"):
        cybercar.simulate(d)


def test_a_changed_dict_changes_the_run() -> None:
    d = cybercar.scenario("solea-a")
    d["duration_s"] = 20.0
    r = cybercar.simulate(d)
    # abs 1e-9: the end time is a count of 1e-3 s periods; its f64 rounding is ~1e-14, with margin.
    assert r.metrics["duration_s"] == pytest.approx(20.0, abs=1e-9)
    assert r.time[-1] <= 20.0


def test_unknown_scenario_has_the_cli_message() -> None:
    with pytest.raises(cybercar.ScenarioError) as info:
        cybercar.simulate("solea-z")
    assert str(info.value) == cli_error("run", "solea-z")
    assert "unknown scenario `solea-z`" in str(info.value)


def test_malformed_toml_names_the_line(tmp_path: Path) -> None:
    f = tmp_path / "bad.toml"
    text = (SCENARIO_DIR / "solea-a.toml").read_text().replace('kind = "tracking-smc"', 'kind = "fastest"')
    f.write_text(text)
    with pytest.raises(cybercar.ScenarioError) as info:
        cybercar.simulate(f)
    message = str(info.value)
    assert "fastest" in message and "line" in message
    assert message == cli_error("run", str(f))


@pytest.mark.parametrize(
    "change, match",
    [
        ({"period_s": -1.0}, "invalid parameter `period_s`"),
        ({"unknown_key": 1}, "unknown field `unknown_key`"),
        ({"period_s": "fast"}, "invalid type"),
        ({"period_s": math.nan}, "period_s.*must be finite"),
    ],
)
def test_bad_dicts(change: Dict[str, Any], match: str) -> None:
    d = cybercar.scenario("solea-a")
    d.update(change)
    with pytest.raises(cybercar.ScenarioError, match=match):
        cybercar.simulate(d)


def test_bad_arguments() -> None:
    with pytest.raises(cybercar.ScenarioError, match="built-in name, a TOML path or a dict"):
        cybercar.simulate(42)  # type: ignore[arg-type]
    with pytest.raises(cybercar.ScenarioError, match="seed must be an integer"):
        cybercar.simulate("solea-a", seed=-1)
    with pytest.raises(ValueError):  # input faults are ValueErrors too
        cybercar.simulate("no-such-scenario")


def test_a_planner_rejection_is_a_plan_error() -> None:
    d = cybercar.scenario("solea-a")
    d["path"] = {"waypoints": [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]}
    with pytest.raises(cybercar.PlanError, match="waypoints 0 and 1 are at the same position"):
        cybercar.simulate(d)


def test_results_pickle(solea_a: cybercar.SimulationResult) -> None:
    back = pickle.loads(pickle.dumps(solea_a))
    assert back.metrics == solea_a.metrics
    np.testing.assert_array_equal(back.signals["state.x"], solea_a.signals["state.x"])
    assert back.signals["state.x"] is back.channels["/state"]["x"]


def test_the_gil_is_released_while_rust_runs() -> None:
    inside = threading.Event()

    def work() -> None:
        inside.set()
        try:
            cybercar.simulate("solea-a")  # ~0.3 s in Rust
        finally:
            inside.clear()

    worker = threading.Thread(target=work)
    worker.start()
    inside.wait()
    # Each pass needs the GIL back after sleep(0) hands it over. Held by Rust for the run, this
    # thread gets it only at the few bytecodes around the call: a handful of passes. Released,
    # it loops for the whole run: ~1400 passes measured on a loaded 2-core machine. No clock.
    passes = 0
    while inside.is_set() and worker.is_alive():
        time.sleep(0)
        passes += 1
    worker.join()
    assert passes > 100, passes
