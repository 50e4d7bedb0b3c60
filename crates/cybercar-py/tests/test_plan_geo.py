"""plan() on GeoJSON routes: the same plan and origin as `cybercar plan --json`, lat and lon in
sample() against PROJ (pyproj, an implementation independent of the planner's), origin=, a
GeoJSON dict, pickling, and every bad route's PlanError."""

import json
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import cybercar
from conftest import ROOT, cli_json

ROUTE = ROOT / "crates" / "cybercar-sim" / "routes" / "campus-shuttle.geojson"


def test_a_route_file_plans_as_the_cli_and_keeps_its_origin() -> None:
    traj = cybercar.plan(ROUTE)
    cli = cli_json("plan", "--waypoints", str(ROUTE), "--json")
    assert traj.total == cli["total"]
    assert traj.origin == (cli["origin"]["lat"], cli["origin"]["lon"]) == (40.186, -8.4163)
    np.testing.assert_array_equal(
        traj.waypoints, [[w["x"], w["y"], w["theta"]] for w in cli["waypoints"]]
    )
    # A str path and the GeoJSON as a dict plan the same.
    assert cybercar.plan(str(ROUTE)).total == traj.total
    assert cybercar.plan(json.loads(ROUTE.read_text())).total == traj.total


def test_metric_waypoints_have_no_origin_and_no_lat_lon() -> None:
    traj = cybercar.plan(cybercar.example_waypoints())
    assert traj.origin is None
    assert "lat" not in traj.sample(1.0) and "lon" not in traj.sample(1.0)


def test_sampled_lat_lon_are_the_inverse_conversion() -> None:
    transformer = pytest.importorskip("pyproj").Transformer
    traj = cybercar.plan(ROUTE)
    s = traj.sample(0.25)
    lat0, lon0 = traj.origin
    t = transformer.from_pipeline(
        "+proj=pipeline +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0!r} +lon_0={lon0!r} +h_0=0"
    )
    lon, lat, _ = t.transform(s["x"], s["y"], np.zeros_like(s["x"]), direction="INVERSE")
    # 1e-9 deg (0.1 mm): the two double-precision ECEF round trips differ by rounding only.
    np.testing.assert_allclose(s["lat"], lat, rtol=0, atol=1e-9)
    np.testing.assert_allclose(s["lon"], lon, rtol=0, atol=1e-9)
    assert s["lat"].dtype == np.float64 and s["lat"].shape == s["x"].shape
    # The trip starts on the origin and ends on the route's last position (to its 1e-7 deg
    # rounding of the drawn point).
    assert (s["lat"][0], s["lon"][0]) == (lat0, lon0)
    last = json.loads(ROUTE.read_text())["features"][0]["geometry"]["coordinates"][-1]
    assert abs(s["lon"][-1] - last[0]) < 1e-7 and abs(s["lat"][-1] - last[1]) < 1e-7


def test_an_origin_moves_the_frame() -> None:
    traj = cybercar.plan(ROUTE, origin=(40.186, -8.4155955))
    assert traj.origin == (40.186, -8.4155955)
    assert tuple(traj.waypoints[1, :2]) == (0.0, 0.0)
    # 60 m east of vertex 0 (0.02 m: the file's rounding to 1e-7 deg).
    assert abs(traj.waypoints[0, 0] + 60.0) < 0.02


def test_a_route_trajectory_pickles_to_an_equal_plan() -> None:
    traj = cybercar.plan(ROUTE, origin=(40.1861, -8.415), aw_total_target=0.25)
    back = pickle.loads(pickle.dumps(traj))
    assert back.origin == traj.origin and back.total == traj.total
    assert back.options == traj.options
    np.testing.assert_array_equal(back.sample(1.0)["lat"], traj.sample(1.0)["lat"])


def line(coords: Any) -> Any:
    return {"type": "Feature", "properties": {},
            "geometry": {"type": "LineString", "coordinates": coords}}


@pytest.mark.parametrize("route, match", [
    (line([[100.0, 0.0], [100.0, 95.0]]), "latitude 95 deg is outside -90 to 90"),
    (line([[0.0, 0.0], [190.0, 0.0]]), "longitude 190 deg is outside -180 to 180"),
    (line([[35.68, 139.76], [35.69, 139.77]]), r"look like \[latitude, longitude\]"),
    (line([[7.0, 46.0]]), "1 distinct position"),
    ({"type": "Feature", "properties": {},
      "geometry": {"type": "Point", "coordinates": [7.0, 46.0]}}, "no LineString"),
    ({"type": "FeatureCollection", "features": [line([[0, 0], [0.001, 0]]),
                                                  line([[0, 0], [0, 0.001]])]},
     "both LineStrings"),
    ({"type": "FeatureCollection", "features": [
        line([[0.0, 0.0], [0.001, 0.0]]),
        {"type": "Feature", "properties": {"stop": True, "name": "Gate"},
         "geometry": {"type": "Point", "coordinates": [0.0004, 0.0001]}}]},
     r'stop point 1 \("Gate"\) is 45.9 m from the nearest route vertex'),
])
def test_bad_routes_are_plan_errors_naming_what_is_wrong(route: Any, match: str) -> None:
    with pytest.raises(cybercar.PlanError, match=match):
        cybercar.plan(route)


def test_bad_origins_and_files_are_plan_errors(tmp_path: Path) -> None:
    with pytest.raises(cybercar.PlanError, match="latitude 91"):
        cybercar.plan(ROUTE, origin=(91.0, 0.0))
    with pytest.raises(cybercar.PlanError, match="GeoJSON routes only"):
        cybercar.plan(cybercar.example_waypoints(), origin=(40.0, -8.0))
    metric = tmp_path / "w.json"
    metric.write_text('{"waypoints": [{"x": 0, "y": 0}, {"x": 5, "y": 0}]}')
    with pytest.raises(cybercar.PlanError, match="not a GeoJSON route"):
        cybercar.plan(metric)
    with pytest.raises(cybercar.PlanError, match="cannot read"):
        cybercar.plan(tmp_path / "missing.geojson")
