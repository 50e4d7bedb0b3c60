"""`cybercar run --mcap -` and `--signals -`: the output on stdout, exactly the file's bytes, with
the metrics on stderr; the MCAP from stdout read with the official `mcap` reader."""

import io
import json
import subprocess

from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from cli_helpers import derived_scenario


def run_bytes(exe, *args):
    """Runs the binary; returns (exit code, stdout bytes, stderr text)."""
    done = subprocess.run([str(exe), *args], capture_output=True, timeout=600)
    return done.returncode, done.stdout, done.stderr.decode()


def test_mcap_on_stdout_is_the_files_bytes_and_reads_with_the_official_reader(cybercar_bin,
                                                                              tmp_path):
    sc = tmp_path / "sc.toml"
    derived_scenario("solea-a", sc, duration_s=5.0, log_decimation=10)
    code, out, err = run_bytes(cybercar_bin, "run", str(sc), "--mcap", "-")
    assert code == 0, err
    assert "scenario solea-a" in err and "overall_rms_accel_m_s2" in err, "metrics on stderr"
    assert "wrote - (stdout):" in err
    code, _, err = run_bytes(cybercar_bin, "run", str(sc), "--mcap", str(tmp_path / "a.mcap"))
    assert code == 0, err
    assert out == (tmp_path / "a.mcap").read_bytes(), "stdout holds exactly the file's bytes"
    reader = make_reader(io.BytesIO(out), decoder_factories=[DecoderFactory()])
    summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    decoded = [(ch.topic, msg.log_time, m)
               for _, ch, msg, m in reader.iter_decoded_messages(log_time_order=False)]
    assert len(decoded) == summary.statistics.message_count
    state = [(t, m) for topic, t, m in decoded if topic == "/state"]
    # 5 s logged every 10th 1 ms step: 500 samples at 0, 10, ..., 4990 ms.
    assert [t for t, _ in state] == [k * 10_000_000 for k in range(500)]
    assert all(m.timestamp.seconds * 10**9 + m.timestamp.nanos == t for t, m in state)


def test_signals_on_stdout_parse_as_the_files_json(cybercar_bin, tmp_path):
    sc = tmp_path / "sc.toml"
    derived_scenario("solea-a", sc, duration_s=2.0, log_decimation=10)
    code, out, err = run_bytes(cybercar_bin, "run", str(sc), "--signals", "-", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["scenario"] == "solea-a" and len(doc["time"]) == 200
    # On stderr: "wrote - (stdout)", then --json's object.
    assert err.splitlines()[0] == "wrote - (stdout)"
    assert json.loads(err.splitlines()[1])["scenario"] == "solea-a"
    code, _, err = run_bytes(cybercar_bin, "run", str(sc), "--signals", str(tmp_path / "s.json"))
    assert code == 0, err
    assert out == (tmp_path / "s.json").read_bytes()


def test_only_one_output_can_take_stdout(cybercar_bin):
    code, out, err = run_bytes(cybercar_bin, "run", "solea-a", "--mcap", "-", "--signals", "-")
    assert code == 2 and out == b""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "only one output can go to stdout" in lines[0], err
