"""plan() on routes: stops with dwell, speed zones and a moving start; legs and stops equal to
the CLI's, at rest in a dwell, and every bad route field's error."""

import json
import pickle
from pathlib import Path
from typing import Any, Dict, List

import pytest

import cybercar
from conftest import ROOT, cli_json

EXAMPLE = ROOT / "tests" / "data" / "route-three-stops.json"


def route() -> List[Dict[str, Any]]:
    waypoints: List[Dict[str, Any]] = json.loads(EXAMPLE.read_text())["waypoints"]
    return waypoints


@pytest.mark.parametrize("objective", ["paper", "min-time"])
def test_legs_and_stops_equal_the_cli(objective: str) -> None:
    traj = cybercar.plan(route(), objective=objective)
    cli = cli_json("plan", "--waypoints", str(EXAMPLE), "--objective", objective, "--json")
    # Same Rust code on the same input; serde_json prints f64 round-trip exactly.
    assert traj.legs == cli["legs"]
    assert traj.stops == cli["stops"]
    assert [s["name"] for s in traj.stops] == ["d: north gate", "h: library", "l: crossing"]
    assert traj.total == cli["total"]


def test_the_vehicle_waits_at_rest_in_a_dwell() -> None:
    traj = cybercar.plan(route())
    stop = traj.stops[1]
    assert stop["depart_s"] - stop["arrive_s"] == pytest.approx(20.0, abs=1e-12)
    r = traj.at(stop["arrive_s"] + 10.0)
    assert (r.v, r.accel_long, r.accel_lat) == (0.0, 0.0, 0.0)
    # The waypoint h: the quintic's end to its arc-length rounding (2e-7 in u).
    assert (r.x, r.y) == pytest.approx((40.0, 31.2), abs=1e-5)
    s = traj.sample(0.5)
    waiting = (s["t"] > stop["arrive_s"]) & (s["t"] < stop["depart_s"])
    # 20 s of dwell sampled every 0.5 s: 40 samples strictly inside (the ends are not on the
    # grid).
    assert waiting.sum() == 40 and (s["v"][waiting] == 0.0).all()
    # Pickling re-plans the route with its stops.
    again = pickle.loads(pickle.dumps(traj))
    assert again.stops == traj.stops and again.legs == traj.legs


def test_a_moving_start_and_zones() -> None:
    w = [{"x": 0.0, "y": 0.0, "theta": 0.0}, {"x": 30.0, "y": 0.0, "speed_max": 1.0},
         {"x": 60.0, "y": 5.0}]
    traj = cybercar.plan(w, start_speed=1.5, start_accel=0.05)
    r0 = traj.at(0.0)
    assert (r0.v, r0.accel_long) == (1.5, 0.05)
    assert traj.options["start_speed"] == 1.5
    s = traj.sample(0.01)
    second = s["s"] >= traj.segments[0]["s"]
    assert s["v"][second].max() <= 1.0
    assert len(traj.legs) == 1 and traj.stops == []


@pytest.mark.parametrize(
    "change, options, match",
    [
        ({"stop": True, "dwell_s": -1.0}, {}, "waypoint 1: dwell_s"),
        ({"speed_max": 0.0}, {}, "waypoint 1: speed_max"),
        ({"stop": "yes"}, {}, "waypoint 1: `stop` must be a bool"),
        ({}, {"start_speed": -1.0}, "start_speed is out of range"),
    ],
)
def test_bad_route_fields(change: Dict[str, Any], options: Dict[str, Any], match: str) -> None:
    w: List[Dict[str, Any]] = [{"x": 0.0, "y": 0.0, "theta": 0.0}, {"x": 30.0, "y": 0.0},
                               {"x": 60.0, "y": 5.0}]
    w[1].update(change)
    with pytest.raises(cybercar.PlanError, match=match):
        cybercar.plan(w, **options)


def test_a_stop_on_the_first_waypoint_contradicts_a_moving_start() -> None:
    w = [{"x": 0.0, "y": 0.0, "theta": 0.0, "stop": True}, {"x": 30.0, "y": 0.0}]
    with pytest.raises(cybercar.PlanError, match="waypoint 0: a stop on the first waypoint"):
        cybercar.plan(w, start_speed=1.0)


def test_a_route_with_cusps_plans_its_legs_and_a_run_reports_each_legs_final_error() -> None:
    # Forward 10 m, back 8 m and 3 m aside: two legs meeting at rest at waypoint 1.
    traj = cybercar.plan(
        [
            {"x": 0.0, "y": 0.0, "theta": 0.0},
            {"x": 10.0, "y": 0.0, "reverse": True},
            {"x": 2.0, "y": -3.0, "theta": 0.0},
        ]
    )
    assert [(leg["from"], leg["to"], leg["reverse"]) for leg in traj.legs] == [
        (0, 1, False),
        (1, 2, True),
    ]
    assert traj.stops == []
    samples = traj.sample(0.1)
    backing = (samples["t"] > traj.legs[1]["t_start_s"]) & (samples["t"] < traj.legs[1]["t_end_s"])
    assert (samples["gear"][backing] == -1.0).all() and (samples["v"][backing] <= 0.0).all()
    # A pickled route with a cusp plans the same trajectory again.
    again = pickle.loads(pickle.dumps(traj))
    assert again.legs == traj.legs

    run = cybercar.simulate("parallel-park")
    assert [leg["reverse"] for leg in run.legs] == [False, True, False]
    cli = cli_json("run", "parallel-park", "--json")
    assert run.legs == cli["legs"]
    # The bounds of crates/cybercar-sim/tests/reverse.rs (measured 33 mm and 1.3 mrad at most).
    assert all(leg["final_position_error_m"] < 0.05 for leg in run.legs)
    assert all(leg["final_heading_error_rad"] < 0.002 for leg in run.legs)
