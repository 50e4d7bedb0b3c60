"""`cybercar.simulate(..., live=True)`: the run served from Python over Foxglove's WebSocket
protocol by the SDK's server, read with a plain `websockets` client speaking the SDK's subprotocol
(`foxglove.sdk.v1`), its protobuf messages decoded from the advertised schemas with
`mcap-protobuf-support`."""

import asyncio
import base64
import json
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest
import websockets
from mcap.records import Schema
from mcap_protobuf.decoder import DecoderFactory

import cybercar

SUBPROTOCOL = "foxglove.sdk.v1"
# Binary server opcodes of the protocol: message data, time.
MESSAGE_DATA, TIME = 0x01, 0x02
# Generous bounds for a loaded 2-core machine (the runs themselves take well under a second).
TIMEOUT_S = 60


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def short_run(duration_s: float, log_decimation: int) -> Dict[str, Any]:
    sc = cybercar.scenario("solea-a")
    sc["duration_s"] = duration_s
    sc["log_decimation"] = log_decimation
    return sc


async def connect(port: int) -> Any:
    """Connects once the server listens (it starts after the run, in another thread)."""
    deadline = time.monotonic() + TIMEOUT_S
    while True:
        try:
            return await websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL],
                                            max_size=None)
        except OSError:
            if time.monotonic() > deadline:
                raise
            await asyncio.sleep(0.05)


async def watch(port: int, topics: List[str]) -> Tuple[Dict[str, Any], Dict[str, List[Any]],
                                                       List[int], float]:
    """Subscribes to `topics` in one request and reads until the server closes. Returns (server
    info, {topic: [(log_time, decoded, received_at)]}, [time broadcasts], subscribe time)."""
    decoders = DecoderFactory()
    ws = await connect(port)
    async with ws:
        assert ws.subprotocol == SUBPROTOCOL
        info = json.loads(await asyncio.wait_for(ws.recv(), TIMEOUT_S))
        assert info["op"] == "serverInfo"
        adv = json.loads(await asyncio.wait_for(ws.recv(), TIMEOUT_S))
        assert adv["op"] == "advertise"
        channels = {c["topic"]: c for c in adv["channels"]}
        subs, decode = {}, {}
        for i, topic in enumerate(topics, start=1):
            c = channels[topic]
            assert (c["encoding"], c["schemaEncoding"]) == ("protobuf", "protobuf")
            schema = Schema(id=i, name=c["schemaName"], encoding="protobuf",
                            data=base64.b64decode(c["schema"]))
            subs[i] = topic
            decode[i] = decoders.decoder_for("protobuf", schema)
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()]}))
        subscribed_at = time.monotonic()
        got: Dict[str, List[Any]] = {t: [] for t in topics}
        times = []
        try:
            while True:
                m = await asyncio.wait_for(ws.recv(), TIMEOUT_S)
                if not isinstance(m, bytes):
                    continue
                if m[0] == MESSAGE_DATA:
                    sub, log_time = struct.unpack_from("<IQ", m, 1)
                    got[subs[sub]].append((log_time, decode[sub](m[13:]), time.monotonic()))
                elif m[0] == TIME:
                    times.append(struct.unpack_from("<Q", m, 1)[0])
        except websockets.exceptions.ConnectionClosed:
            pass
    return info, got, times, subscribed_at


def simulate_in_thread(**kwargs: Any) -> Tuple[threading.Thread, Dict[str, Any]]:
    out: Dict[str, Any] = {}

    def target() -> None:
        try:
            out["run"] = cybercar.simulate(**kwargs)
        except BaseException as e:  # handed to the test thread
            out["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    return t, out


def test_live_from_python_sends_every_sample_at_simulated_time(tmp_path: Any) -> None:
    speed = 4.0
    port = free_port()
    thread, out = simulate_in_thread(scenario=short_run(3.0, 10), live=True, port=port,
                                     speed=speed, mcap=tmp_path / "run.mcap")
    info, got, times, subscribed_at = asyncio.run(watch(port, ["/tf", "/state"]))
    thread.join(TIMEOUT_S)
    assert "error" not in out, out.get("error")
    run = out["run"]
    assert "time" in info["capabilities"]
    # Log time is simulated time, t * 1e9 rounded to the ns.
    expected = [round(t * 1e9) for t in run.time]
    for topic in ["/tf", "/state"]:
        log_times = [t for t, _, _ in got[topic]]
        assert log_times == expected, topic
        assert all(a < b for a, b in zip(log_times, log_times[1:])), f"{topic} advances"
        assert all(m.timestamp.seconds * 10**9 + m.timestamp.nanos == t
                   for t, m, _ in got[topic]), topic
    # The messages are the run's: /state's x and /tf's translation are the returned signals.
    assert np.array_equal([m.x for _, m, _ in got["/state"]], run.signals["state.x"])
    assert np.array_equal([m.translation.y for _, m, _ in got["/tf"]], run.signals["state.y"])
    # The server's clock is the simulated time, ending at the last sample.
    assert times and times[-1] == expected[-1]
    assert all(a <= b for a, b in zip(times, times[1:]))
    # Paced: no sample goes out before its wall time (subscription + t / speed), whatever the load.
    span_s = (expected[-1] - expected[0]) * 1e-9
    assert got["/state"][-1][2] - subscribed_at >= span_s / speed
    assert (tmp_path / "run.mcap").stat().st_size > 0, "mcap= written after the live view"


def test_a_port_in_use_raises_live_view_error_naming_it() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(cybercar.LiveViewError, match=f"127.0.0.1:{port}") as e:
            cybercar.simulate(short_run(0.5, 10), live=True, port=port)
    assert isinstance(e.value, OSError) and isinstance(e.value, cybercar.CybercarError)


@pytest.mark.parametrize("kwargs", [{"speed": -1.0}, {"speed": float("nan")}, {"port": 70000},
                                    {"decimate": 0}])
def test_bad_live_options_are_config_errors(kwargs: Dict[str, Any]) -> None:
    name = next(iter(kwargs))
    with pytest.raises(cybercar.ConfigError, match=name):
        cybercar.simulate(short_run(0.5, 10), live=True, **kwargs)


def test_ctrl_c_stops_the_live_view() -> None:
    # No client subscribes, so the view would wait for ever: SIGINT must end it.
    code = ("import cybercar\n"
            "sc = cybercar.scenario('solea-a'); sc['duration_s'] = 0.5\n"
            f"cybercar.simulate(sc, live=True, port={free_port()})\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    assert proc.stderr is not None
    line = proc.stderr.readline()
    assert "live view: ws://127.0.0.1:" in line, line
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=TIMEOUT_S)
    # Python's handler raises KeyboardInterrupt within the wait's poll interval (50 ms).
    assert time.monotonic() - sent < 5.0
    assert proc.returncode != 0 and "KeyboardInterrupt" in err, err


def test_mcap_keyword_writes_the_file(tmp_path: Any) -> None:
    from mcap.reader import make_reader

    path = tmp_path / "run.mcap"
    run = cybercar.simulate(short_run(1.0, 10), mcap=path, decimate=2)
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None
    topics = {c.topic: c.id for c in summary.channels.values()}
    # Every 2nd sample and the last, on /state.
    kept = len(range(0, len(run.time), 2)) + (1 if (len(run.time) - 1) % 2 else 0)
    assert summary.statistics.channel_message_counts[topics["/state"]] == kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"], "no temporary file left"


def test_an_unwritable_mcap_path_raises_simulation_error_naming_it(tmp_path: Any) -> None:
    target = tmp_path / "missing" / "run.mcap"
    with pytest.raises(cybercar.SimulationError, match=str(target)):
        cybercar.simulate(short_run(0.5, 10), mcap=target)
    assert not (tmp_path / "missing").exists()
