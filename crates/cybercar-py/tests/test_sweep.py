"""sweep(): serial, threads and processes give the same metrics, in order."""

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path
from typing import List

import pytest

import cybercar

SEEDS = [1, 2, 3]


def metrics(results: List[cybercar.SimulationResult]) -> list:
    return [(r.scenario, r.seed, r.metrics) for r in results]


@pytest.fixture(scope="module")
def serial() -> List[cybercar.SimulationResult]:
    return cybercar.sweep(["solea-c", "solea-e"], seeds=SEEDS, keep_signals=False)


def test_serial_order_and_seeds(serial: List[cybercar.SimulationResult]) -> None:
    assert [(r.scenario, r.seed) for r in serial] == [
        (name, seed) for name in ["solea-c", "solea-e"] for seed in SEEDS
    ]
    # Each is the run simulate() gives for that seed; other seeds give other noise.
    assert serial[1].metrics == cybercar.simulate("solea-c", seed=2).metrics
    assert serial[0].metrics != serial[1].metrics
    assert len(serial[0].time) == 0 and serial[0].channels == {}  # keep_signals=False


def test_threads_equal_serial(serial: List[cybercar.SimulationResult]) -> None:
    with ThreadPoolExecutor(max_workers=2) as ex:
        threaded = cybercar.sweep(["solea-c", "solea-e"], ex, seeds=SEEDS, keep_signals=False)
    assert metrics(threaded) == metrics(serial)


def test_processes_equal_serial(serial: List[cybercar.SimulationResult]) -> None:
    with ProcessPoolExecutor(max_workers=2) as ex:
        procs = cybercar.sweep(["solea-c", "solea-e"], ex, seeds=SEEDS, keep_signals=False)
    assert metrics(procs) == metrics(serial)


SHORT_TOML = """
name = "short"
duration_s = 5.0
[path]
builtin = "solea"
[car]
[controller]
kind = "tracking-smc"
"""


def test_processes_return_signals_and_accept_dicts_and_files(tmp_path: Path) -> None:
    d = cybercar.scenario("solea-a")
    d["duration_s"] = 10.0
    f = tmp_path / "short.toml"
    f.write_text(SHORT_TOML)
    with ProcessPoolExecutor(max_workers=2) as ex:
        results = cybercar.sweep([d, f], ex)
    assert results[0].metrics == cybercar.simulate(d).metrics
    assert results[1].metrics == cybercar.simulate(f).metrics
    assert results[1].scenario == "short"
    assert results[0].time.size > 0
    assert results[0].signals["state.x"].shape == results[0].time.shape


def test_sweep_errors_surface_as_the_simulate_ones() -> None:
    with pytest.raises(cybercar.ScenarioError, match="unknown scenario `nope`"):
        cybercar.sweep(["solea-a", "nope"])
    with ThreadPoolExecutor(max_workers=2) as ex:
        with pytest.raises(cybercar.ScenarioError, match="unknown scenario `nope`"):
            cybercar.sweep(["nope"], ex)
    bad = cybercar.scenario("solea-a")
    bad["period_s"] = -1.0
    with ProcessPoolExecutor(max_workers=1) as ex:
        # The exception pickles back from the worker as the same class.
        with pytest.raises(cybercar.ScenarioError, match="invalid parameter `period_s`"):
            cybercar.sweep([bad], ex)
