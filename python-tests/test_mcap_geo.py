"""The MCAP of a run on a geographic route (`campus-shuttle`): `/fix` (foxglove.LocationFix)
and `/route` (foxglove.GeoJSON), read with the official `mcap` reader and its protobuf decoder,
and every fix checked against PROJ's conversion (pyproj) of the run's own logged x, y: an
east-north-up frame implementation independent of the writer's (`map_3d`)."""

import json
import math

import pytest
from pyproj import Transformer

from cli_helpers import REPO, run_cli
from test_mcap import kept_indices, log_time_ns, read_mcap, stamp_ns

ROUTE = REPO / "crates" / "cybercar-sim" / "routes" / "campus-shuttle.geojson"


def enu_to_geodetic(lat0, lon0):
    """PROJ's inverse topocentric conversion at (lat0, lon0, h 0) on WGS84: (e, n, u) m ->
    (lon, lat) deg, through geocentric coordinates (`+proj=cart`)."""
    t = Transformer.from_pipeline(
        "+proj=pipeline +step +proj=cart +ellps=WGS84 "
        f"+step +proj=topocentric +ellps=WGS84 +lat_0={lat0!r} +lon_0={lon0!r} +h_0=0"
    )
    return lambda e, n: t.transform(e, n, 0.0, direction="INVERSE")[:2]


@pytest.fixture(scope="module")
def campus_run(cybercar_bin, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("campus")
    out, sig = tmp / "run.mcap", tmp / "signals.json"
    decimate = 7
    run_cli(cybercar_bin, "run", "campus-shuttle", "--mcap", str(out), "--signals", str(sig),
            "--decimate", str(decimate), "--json")
    return read_mcap(out), json.loads(sig.read_text()), decimate


def test_the_fixes_are_the_logged_positions_on_the_map(campus_run):
    (channels, schemas, messages, _), run, decimate = campus_run
    assert schemas[channels["/fix"].schema_id].name == "foxglove.LocationFix"
    assert schemas[channels["/route"].schema_id].name == "foxglove.GeoJSON"
    assert channels["/fix"].message_encoding == "protobuf"
    route = json.loads(ROUTE.read_text())
    lon0, lat0 = route["features"][0]["geometry"]["coordinates"][0]
    to_geo = enu_to_geodetic(lat0, lon0)
    state = next(c for c in run["channels"] if c["topic"] == "/state")
    col = {f: state["data"][i] for i, f in enumerate(state["fields"])}
    kept = kept_indices(len(run["time"]), decimate)
    fixes = messages["/fix"]
    assert [t for t, _, _ in fixes] == [log_time_ns(run["time"][k]) for k in kept]
    worst_lat = worst_lon = worst_heading = 0.0
    for (t, _, fix), k in zip(fixes, kept):
        assert stamp_ns(fix.timestamp) == t
        assert fix.frame_id == "base_link" and fix.altitude == 0.0
        lon, lat = to_geo(col["x"][k], col["y"][k])
        worst_lat = max(worst_lat, abs(fix.latitude - lat))
        worst_lon = max(worst_lon, abs(fix.longitude - lon))
        # Clockwise from north, in [0, 2 pi).
        want = (math.pi / 2 - col["theta"][k]) % (2 * math.pi)
        d = abs(fix.heading - want)
        worst_heading = max(worst_heading, min(d, 2 * math.pi - d))
    print(f"max |lat - PROJ| = {worst_lat:.3e} deg, max |lon - PROJ| = {worst_lon:.3e} deg "
          f"over {len(fixes)} fixes")
    # 1e-9 deg is 0.1 mm on the ground; the two double-precision ECEF round trips differ by
    # rounding only (a few 1e-14 deg measured), far below it.
    assert worst_lat < 1e-9 and worst_lon < 1e-9, (worst_lat, worst_lon)
    assert worst_heading < 1e-12
    # The run starts at the route's first position, the origin.
    first = fixes[0][2]
    assert abs(first.latitude - lat0) < 1e-12 and abs(first.longitude - lon0) < 1e-12
    # And ends within 0.1 m (1e-6 deg) of its last.
    lon_end, lat_end = route["features"][0]["geometry"]["coordinates"][-1]
    last = fixes[-1][2]
    assert abs(last.latitude - lat_end) < 1e-6 and abs(last.longitude - lon_end) < 1e-6


def test_the_route_is_logged_once_with_its_stops(campus_run):
    (_, _, messages, _), run, _ = campus_run
    (t, _, msg), = messages["/route"]
    assert t == messages["/fix"][0][0]
    doc = json.loads(msg.geojson)
    assert doc["type"] == "FeatureCollection"
    line, *stops = doc["features"]
    given = json.loads(ROUTE.read_text())["features"]
    assert line["geometry"] == given[0]["geometry"]
    assert [(s["geometry"], s["properties"]) for s in stops] == \
        [(g["geometry"], g["properties"]) for g in given[1:]]
    assert [s["properties"]["name"] for s in stops] == ["DEEC", "Cantina"]


def test_a_metric_run_has_no_fix_or_route(cybercar_bin, tmp_path):
    out = tmp_path / "run.mcap"
    run_cli(cybercar_bin, "run", "solea-a", "--mcap", str(out), "--decimate", "50")
    channels, _, _, _ = read_mcap(out)
    assert "/fix" not in channels and "/route" not in channels
