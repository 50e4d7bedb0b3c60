"""plan(): Table 3 equal to the CLI's, the sampled reference, and every bad input's error."""

import json
import math
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import cybercar
from conftest import cli_error, cli_json

SIGNALS = [
    "t", "x", "y", "theta", "v", "w", "curvature",
    "accel_long", "accel_lat", "w_dot", "steering", "s", "gear",
]
FIELDS = ["s", "t", "awx", "awy", "aw"]


def waypoint_dicts() -> List[Dict[str, float]]:
    return [{"x": x, "y": y, "theta": th} for x, y, th in cybercar.example_waypoints()]


def test_table3_equals_the_cli(solea_cli: Any) -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    assert len(traj.segments) == len(solea_cli["segments"]) == 15
    # Same Rust code on the same input, and serde_json prints f64 round-trip exactly:
    # the numbers must be identical, not merely close.
    for py_row, cli_row in zip(traj.segments, solea_cli["segments"]):
        assert {k: py_row[k] for k in FIELDS} == cli_row
    assert traj.total == solea_cli["total"]
    assert traj.length == traj.total["s"]
    assert traj.duration == traj.total["t"]


def test_wheelbase_option_matches_cli_flag() -> None:
    cli = cli_json("plan", "--example", "solea", "--json", "--wheelbase", "1.2")
    traj = cybercar.plan(cybercar.example_waypoints(), wheelbase=1.2)
    assert traj.total == cli["total"]
    assert traj.wheelbase == 1.2
    s = traj.sample(0.1)
    # libm's atan (Rust) and numpy's may differ in the last bit: 2 ulp.
    np.testing.assert_allclose(s["steering"], np.arctan(1.2 * s["curvature"]), rtol=4.5e-16, atol=0)


def test_list_of_dicts_equals_array() -> None:
    a = cybercar.plan(cybercar.example_waypoints())
    b = cybercar.plan(waypoint_dicts())
    assert a.segments == b.segments
    np.testing.assert_array_equal(a.waypoints, b.waypoints)


def test_extra_keys_are_ignored_as_in_the_cli() -> None:
    points = waypoint_dicts()
    named = [dict(p, name=chr(ord("a") + i)) for i, p in enumerate(points)]
    assert cybercar.plan(named).total == cybercar.plan(points).total


def test_sample_dtypes_shapes_and_ends() -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    dt = 0.01
    s = traj.sample(dt)
    assert sorted(s) == sorted(SIGNALS)
    n = math.ceil(traj.duration / dt - 1e-9) + 1
    for name in SIGNALS:
        assert s[name].dtype == np.float64, name
        assert s[name].shape == (n,), name
        assert np.all(np.isfinite(s[name])), name
    # A forward plan: gear +1 everywhere, the speed never negative.
    assert np.all(s["gear"] == 1.0) and np.all(s["v"] >= 0.0)
    assert s["t"][0] == 0.0 and s["t"][-1] == traj.duration
    assert s["v"][0] == 0.0 and s["v"][-1] == 0.0  # at rest at both ends
    assert np.all(s["v"] >= 0.0)
    # w = v * curvature and accel_lat = curvature * v^2 by definition (RefSample docs).
    np.testing.assert_array_equal(s["w"], s["v"] * s["curvature"])
    # rtol 1e-12: curvature * v * v in Rust against curvature * v**2 here, an ulp or two apart.
    np.testing.assert_allclose(s["accel_lat"], s["curvature"] * s["v"] ** 2, rtol=1e-12, atol=0)
    # The first and last waypoints; atol 1e-12 at u = 0 (the quintic's constant term, rounding
    # only), 1e-9 at the end (the quintic's sum at u = 1, coordinates of size ~20 m, with margin).
    np.testing.assert_allclose(s["x"][0], 3.0, atol=1e-12)
    np.testing.assert_allclose(s["y"][-1], 20.0, atol=1e-9)


def test_at_matches_sample() -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    s = traj.sample(0.5)
    for i in (0, 10, 100, len(s["t"]) - 1):
        r = traj.at(float(s["t"][i]))
        for name in SIGNALS:
            attr = getattr(r, name)
            assert attr == s[name][i], (name, i)


def test_closest_point_is_on_the_path() -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    p = traj.closest_point(10.0, 7.5)  # half a metre left of the first straight (y = 7)
    # abs 1e-9: the search stops at 1e-12 in u; position, heading and s agree to ~1e-9 (tracker.rs).
    assert p.x == pytest.approx(10.0, abs=1e-9)
    assert p.y == pytest.approx(7.0, abs=1e-9)
    assert p.theta == pytest.approx(0.0, abs=1e-9)
    assert p.s == pytest.approx(7.0, abs=1e-9)


def test_defaults_are_the_rust_ones() -> None:
    d = cybercar.planner_defaults()
    assert d["awx_nominal"] == 0.24 and d["aw_segment_max"] == 0.4 and d["wheelbase"] == 2.0
    assert cybercar.plan(cybercar.example_waypoints()).options == d


def write_waypoints(tmp_path: Path, points: List[Dict[str, float]]) -> str:
    f = tmp_path / "w.json"
    f.write_text(json.dumps({"waypoints": points}))
    return str(f)


@pytest.mark.parametrize(
    "points, fragment",
    [
        ([{"x": 0.0, "y": 0.0, "theta": 0.0}], "need at least two waypoints, got 1"),
        (
            [{"x": 0.0, "y": 0.0, "theta": 0.0}, {"x": 0.0, "y": 0.0, "theta": 1.0}],
            "waypoints 0 and 1 are at the same position",
        ),
        (
            [{"x": 0.0, "y": 0.0, "theta": 0.0}, {"x": 5.0, "y": 0.0, "theta": math.pi}],
            "segment 0",
        ),
    ],
)
def test_plan_errors_have_the_cli_message(
    tmp_path: Path, points: List[Dict[str, float]], fragment: str
) -> None:
    with pytest.raises(cybercar.PlanError) as info:
        cybercar.plan(points)
    message = str(info.value)
    assert fragment in message
    # The CLI prints "FILE: <the same message>".
    path = write_waypoints(tmp_path, points)
    assert cli_error("plan", "--waypoints", path) == f"{path}: {message}"


def test_non_finite_waypoint() -> None:
    w = cybercar.example_waypoints()
    w[3, 1] = np.nan
    with pytest.raises(cybercar.PlanError, match="waypoint 3 has a non-finite x, y or theta"):
        cybercar.plan(w)


def test_plan_error_is_a_value_error() -> None:
    with pytest.raises(ValueError):
        cybercar.plan([])


@pytest.mark.parametrize(
    "waypoints, match",
    [
        (np.zeros((4, 4)), r"\(n, 3\) array .* got shape \(4, 4\)"),
        (np.zeros(3), r"\(n, 3\) array"),
        ([{"x": 0.0, "y": 0.0, "theta": "a"}] * 2, "waypoint 0: `theta` must be a number or None"),
        ([{"x": "a", "y": 0.0, "theta": 0.0}] * 2, "waypoint 0: `x` must be a number"),
        ("not waypoints", "waypoints must be"),
    ],
)
def test_malformed_waypoints(waypoints: Any, match: str) -> None:
    with pytest.raises(cybercar.PlanError, match=match):
        cybercar.plan(waypoints)


def test_bad_options() -> None:
    w = cybercar.example_waypoints()
    with pytest.raises(TypeError, match="unexpected option 'wheel_base'.*wheelbase"):
        cybercar.plan(w, wheel_base=2.0)
    with pytest.raises(cybercar.PlanError, match="planner configuration: wheelbase is out of range"):
        cybercar.plan(w, wheelbase=-1.0)
    with pytest.raises(cybercar.PlanError, match="max_iterations must be an integer"):
        cybercar.plan(w, max_iterations=2.5)
    with pytest.raises(cybercar.PlanError, match="awx_nominal must be a number"):
        cybercar.plan(w, awx_nominal="fast")


@pytest.mark.parametrize("dt", [0.0, -1.0, math.nan, math.inf])
def test_bad_sample_period(dt: float) -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    with pytest.raises(cybercar.PlanError, match="dt must be finite and > 0"):
        traj.sample(dt)


def test_unknown_example() -> None:
    with pytest.raises(cybercar.PlanError, match="unknown example `fig9`"):
        cybercar.example_waypoints("fig9")


def test_trajectory_pickles_to_an_equal_plan() -> None:
    import pickle

    traj = cybercar.plan(cybercar.example_waypoints(), wheelbase=1.5)
    back = pickle.loads(pickle.dumps(traj))
    assert back.segments == traj.segments and back.total == traj.total
    assert back.options == traj.options and back.wheelbase == 1.5
    np.testing.assert_array_equal(back.sample(0.5)["x"], traj.sample(0.5)["x"])


def test_min_time_objective_matches_the_cli_and_names_bad_options() -> None:
    """The same objective and options as `cybercar plan --objective min-time`."""
    wp = cybercar.example_waypoints("solea")
    traj = cybercar.plan(wp, objective="min-time", aw_total_target=0.28)
    cli = cli_json("plan", "--example", "solea", "--objective", "min-time", "--json")
    # Same code, same inputs: bit-identical totals.
    assert traj.duration == cli["total"]["t"]
    # The acceptance bound: the optimum computed outside this project, 124.6 s, + 2 %.
    assert traj.duration <= 127.0
    assert cybercar.planner_defaults()["objective"] == "paper"
    capped = cybercar.plan(wp, objective="min-time", speed_max=1.0)
    assert capped.duration > traj.duration
    for key, value in [("speed_max", 0.0), ("jerk_max", float("nan")), ("objective", "fastest")]:
        with pytest.raises(cybercar.PlanError, match=key):
            cybercar.plan(wp, **{"objective": "min-time", key: value})


def test_waypoints_without_a_heading_are_posed_by_the_planner() -> None:
    # Headings left out (or None) at 0, 1, 3 and 4, pinned at 2: the trajectory reports the
    # chosen ones; an (n, 2) array leaves every heading to the planner.
    pts = [
        {"x": 0.0, "y": 0.0},
        {"x": 20.0, "y": 0.0, "theta": None},
        {"x": 30.0, "y": 10.0, "theta": 1.5},
        {"x": 30.0, "y": 30.0},
        {"x": 10.0, "y": 40.0},
    ]
    traj = cybercar.plan(pts)
    w = traj.waypoints
    assert w.shape == (5, 3)
    assert w[0, 2] == 0.0 and w[2, 2] == 1.5
    # Bessel's tangent at waypoint 1: the unit chords (1, 0) and (1, 1)/sqrt 2, each weighted
    # by the other's length (10 sqrt 2 and 20); 1e-15 rad: the same arithmetic in another order.
    l0, l1 = 20.0, 200.0 ** 0.5
    mx, my = (l1 + l0 / 2 ** 0.5) / (l0 + l1), (l0 / 2 ** 0.5) / (l0 + l1)
    assert abs(w[1, 2] - np.arctan2(my, mx)) < 1e-15
    free = cybercar.plan(np.array([[0.0, 0.0], [20.0, 0.0], [30.0, 10.0]]))
    assert free.waypoints.shape == (3, 3)
    with pytest.raises(cybercar.PlanError, match="doubles back"):
        cybercar.plan([{"x": 0.0, "y": 0.0}, {"x": 5.0, "y": 0.0}, {"x": 0.0, "y": 0.0}])
