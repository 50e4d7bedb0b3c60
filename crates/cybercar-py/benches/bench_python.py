"""Timings of the Python bindings (run by hand; speed is reported, never asserted in tests).

    python crates/cybercar-py/benches/bench_python.py [path/to/target/release/cybercar]

1. simulate("solea-a") from Python against `cybercar run solea-a --json` (the same Rust run plus
   process start-up and JSON printing), interleaved so both see the same machine load;
2. the cost of one TrackingSmc.step() call from a Python loop (minus the empty loop);
3. the speed-up of sweep() on a 2-thread ThreadPoolExecutor over a serial sweep.
"""

import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from pathlib import Path

import cybercar

ROOT = Path(__file__).resolve().parents[3]
CLI = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "target" / "release" / "cybercar"


def simulate_vs_cli(rounds: int = 9) -> None:
    py, rust = [], []
    cybercar.simulate("solea-a")  # warm caches
    for _ in range(rounds):
        t0 = time.perf_counter()
        cybercar.simulate("solea-a")
        py.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        subprocess.run([str(CLI), "run", "solea-a", "--json"], check=True, capture_output=True)
        rust.append(time.perf_counter() - t0)
    mp, mr = statistics.median(py), statistics.median(rust)
    print(f"simulate('solea-a'): Python median {mp * 1e3:.1f} ms, CLI median {mr * 1e3:.1f} ms, "
          f"ratio {mp / mr:.3f} (min {min(py) * 1e3:.1f} / {min(rust) * 1e3:.1f} ms)")


def step_cost(n: int = 200_000, rounds: int = 7) -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    ref = traj.at(10.0)
    step = cybercar.TrackingSmc().step
    per_call, empty = [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(n):
            step(ref, 13.0, 7.05, 0.01, 1.6, 0.0, 0.001)
        per_call.append((time.perf_counter() - t0) / n)
        t0 = time.perf_counter()
        for _ in range(n):
            pass
        empty.append((time.perf_counter() - t0) / n)
    e = statistics.median(empty)
    print(f"TrackingSmc.step() from a Python loop: median {statistics.median(per_call) * 1e9:.0f} ns "
          f"(min {min(per_call) * 1e9:.0f} ns; empty loop {e * 1e9:.0f} ns per iteration)")
    at = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(n):
            traj.at(10.0)
        at.append((time.perf_counter() - t0) / n)
    print(f"Trajectory.at() from a Python loop: median {statistics.median(at) * 1e9:.0f} ns")


def sweep_speedup(runs: int = 8) -> None:
    names = ["solea-c"]
    seeds = list(range(runs))
    t0 = time.perf_counter()
    serial = cybercar.sweep(names, seeds=seeds, keep_signals=False)
    t_serial = time.perf_counter() - t0
    with ThreadPoolExecutor(max_workers=2) as ex:
        t0 = time.perf_counter()
        threaded = cybercar.sweep(names, ex, seeds=seeds, keep_signals=False)
        t_threads = time.perf_counter() - t0
    with ProcessPoolExecutor(max_workers=2) as ex:
        ex.submit(int).result()  # start the workers outside the timing
        t0 = time.perf_counter()
        procs = cybercar.sweep(names, ex, seeds=seeds, keep_signals=False)
        t_procs = time.perf_counter() - t0
    same = [r.metrics for r in serial] == [r.metrics for r in threaded] == [r.metrics for r in procs]
    print(f"sweep of {runs} x solea-c: serial {t_serial:.2f} s, 2 threads {t_threads:.2f} s "
          f"(speed-up {t_serial / t_threads:.2f}), 2 processes {t_procs:.2f} s "
          f"(speed-up {t_serial / t_procs:.2f}); same metrics: {same}")


if __name__ == "__main__":
    print(f"cores: {os.cpu_count()}, load average: {os.getloadavg()}")
    simulate_vs_cli()
    step_cost()
    sweep_speedup()
    print(f"load average after: {os.getloadavg()}")
