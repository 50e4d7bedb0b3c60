"""The MCAP files `cybercar run --mcap` writes, read with the official `mcap` reader and checked
against their own JSON Schemas (jsonschema) and against the run that was asked for."""

import json
import math
from collections import defaultdict

import jsonschema
import pytest
from mcap.reader import make_reader

from cli_helpers import derived_scenario, run_cli

FOXGLOVE = {
    "/tf": "foxglove.FrameTransform",
    "/scene": "foxglove.SceneUpdate",
    "/trail": "foxglove.PosesInFrame",
}
PLAIN = {
    "/reference": "cybercar.Reference",
    "/state": "cybercar.State",
    "/command": "cybercar.Command",
    "/errors": "cybercar.Errors",
    "/controller": "cybercar.Controller",
}
# One scenario of each built-in kind: car trajectory tracking, car path following, AGV, cascade.
KINDS = ["solea-a", "solea-d", "soysal-fig5", "agv-cascade"]


def read_mcap(path):
    """(channels by topic, schemas by id, messages by topic as (log_time, publish_time, decoded))."""
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "the file has a summary section (finish() ran)"
        channels = {c.topic: c for c in summary.channels.values()}
        schemas = dict(summary.schemas)
        messages = defaultdict(list)
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema is not None
            messages[channel.topic].append(
                (message.log_time, message.publish_time, json.loads(message.data))
            )
        stats = summary.statistics
    return channels, schemas, messages, stats


def expected_times(sc, decimate):
    """Log times (ns) of the samples the run logs, then keeps after --decimate N."""
    period = sc.get("period_s", 0.001)
    steps = round(sc["duration_s"] / period)
    logged = list(range(0, steps, sc["log_decimation"]))
    kept = logged[::decimate]
    if kept[-1] != logged[-1]:
        kept.append(logged[-1])
    return [k * period * 1e9 for k in kept]


@pytest.mark.parametrize("builtin", KINDS)
def test_every_message_validates_and_counts_match_the_run(cybercar_bin, tmp_path, builtin):
    sc = derived_scenario(builtin, tmp_path / "sc.toml", duration_s=12.0, log_decimation=4)
    out = tmp_path / "run.mcap"
    decimate = 3
    run_cli(cybercar_bin, "run", str(tmp_path / "sc.toml"), "--mcap", str(out), "--decimate", str(decimate), "--json")
    assert [p.name for p in tmp_path.iterdir() if p.name != "sc.toml"] == ["run.mcap"], "no temp file left"

    channels, schemas, messages, stats = read_mcap(out)
    assert set(channels) == set(FOXGLOVE) | set(PLAIN)
    for topic, name in {**FOXGLOVE, **PLAIN}.items():
        ch = channels[topic]
        schema = schemas[ch.schema_id]
        assert schema.name == name, topic
        assert schema.encoding == "jsonschema", topic
        assert ch.message_encoding == "json", topic
        validator = jsonschema.Draft202012Validator(json.loads(schema.data))
        validator.check_schema(validator.schema)
        for _, _, msg in messages[topic]:
            validator.validate(msg)

    times = expected_times(sc, decimate)
    for topic in ["/tf", *PLAIN]:
        got = [t for t, _, _ in messages[topic]]
        assert len(got) == len(times), topic
        # Simulated time to the nanosecond (the writer rounds t * 1e9; 1 ns covers the rounding).
        assert all(abs(a - b) <= 1 for a, b in zip(got, times)), topic
        assert all(t == p for t, p, _ in messages[topic]), "publish_time = log_time"
        # The message's own timestamp is its log time.
        for t, _, msg in messages[topic]:
            assert msg["timestamp"]["sec"] * 10**9 + msg["timestamp"]["nsec"] == t
    assert len(messages["/scene"]) == 1
    assert 1 <= len(messages["/trail"]) <= 200
    assert stats.message_start_time == 0
    assert abs(stats.message_end_time - times[-1]) <= 1
    assert stats.message_count == sum(len(v) for v in messages.values())


@pytest.mark.parametrize("builtin", ["solea-a", "agv-cascade"])
def test_transforms_trail_and_scene_agree_with_the_state(cybercar_bin, tmp_path, builtin):
    derived_scenario(builtin, tmp_path / "sc.toml", duration_s=8.0, log_decimation=5)
    out = tmp_path / "run.mcap"
    run_cli(cybercar_bin, "run", str(tmp_path / "sc.toml"), "--mcap", str(out))
    _, _, messages, _ = read_mcap(out)
    heading = "theta" if builtin.startswith("solea") else "phi"
    for (t1, _, tf), (t2, _, st) in zip(messages["/tf"], messages["/state"]):
        assert t1 == t2
        assert (tf["parent_frame_id"], tf["child_frame_id"]) == ("world", "base_link")
        assert tf["translation"]["x"] == st["x"] and tf["translation"]["y"] == st["y"]
        q = tf["rotation"]
        # Unit quaternion about z (1e-12: rounding of sin/cos of the half angle).
        assert abs(q["x"]) == 0 and abs(q["y"]) == 0
        assert abs(q["z"] ** 2 + q["w"] ** 2 - 1) < 1e-12
        d = math.remainder(2 * math.atan2(q["z"], q["w"]) - st[heading], 2 * math.pi)
        # 1e-9: atan2 of the f64 half-angle quaternion against the logged heading (rounding ~1e-15,
        # with margin for headings of several turns).
        assert abs(d) < 1e-9
    trail = messages["/trail"]
    last_tf = messages["/tf"][-1][2]["translation"]
    last_pose = trail[-1][2]["poses"][-1]["position"]
    assert (last_pose["x"], last_pose["y"]) == (last_tf["x"], last_tf["y"])
    sizes = [len(m["poses"]) for _, _, m in trail]
    assert sizes == list(range(1, len(trail) + 1)), "the trail grows by one pose per message"
    scene = messages["/scene"][0][2]
    by_id = {e["id"]: e for e in scene["entities"]}
    assert by_id["planned_path"]["lines"][0]["type"] == 0  # LINE_STRIP
    assert len(by_id["planned_path"]["lines"][0]["points"]) > 100
    assert by_id["vehicle"]["frame_id"] == "base_link" and by_id["vehicle"]["frame_locked"]
    assert len(by_id["vehicle"]["cubes"]) == 1


def test_decimation_shrinks_the_file(cybercar_bin, tmp_path):
    derived_scenario("solea-a", tmp_path / "sc.toml", duration_s=15.0, log_decimation=1)
    full, small = tmp_path / "full.mcap", tmp_path / "small.mcap"
    run_cli(cybercar_bin, "run", str(tmp_path / "sc.toml"), "--mcap", str(full))
    run_cli(cybercar_bin, "run", str(tmp_path / "sc.toml"), "--mcap", str(small), "--decimate", "20")
    _, _, m_full, _ = read_mcap(full)
    _, _, m_small, _ = read_mcap(small)
    assert len(m_full["/state"]) == 15000
    assert len(m_small["/state"]) == 750 + 1  # every 20th of 15000 samples, and the last
    assert small.stat().st_size * 5 < full.stat().st_size


def test_mcap_and_figures_in_one_run(cybercar_bin, tmp_path):
    derived_scenario("solea-a", tmp_path / "sc.toml", duration_s=10.0)
    run_cli(cybercar_bin, "run", str(tmp_path / "sc.toml"), "--mcap", str(tmp_path / "r.mcap"), "--figures", str(tmp_path / "figs"))
    assert (tmp_path / "r.mcap").stat().st_size > 0
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == [
        "accelerations.png", "errors.png", "path.png", "steering.png", "velocity.png",
    ]


def test_a_failed_run_leaves_no_file(cybercar_bin, tmp_path):
    out = tmp_path / "missing-dir" / "run.mcap"
    proc = run_cli(cybercar_bin, "run", "solea-a", "--mcap", str(out), check=False)
    assert proc.returncode != 0
    assert "missing-dir" in proc.stderr
    assert not out.exists()
    proc = run_cli(cybercar_bin, "run", "no-such-scenario", "--mcap", str(tmp_path / "x.mcap"), check=False)
    assert proc.returncode == 2
    assert list(tmp_path.iterdir()) == []
