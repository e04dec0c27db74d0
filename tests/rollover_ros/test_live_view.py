"""The live view: ``rollover estimate --live --foxglove`` and ``rollover node --foxglove``
served to a real WebSocket client speaking the Foxglove protocol (subscribe, receive, decode)
on loopback."""

from __future__ import annotations

import json
import re
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect
from websockets.typing import Subprotocol

from fit.model.units import m_to_ft, rad_to_rolls
from ingest.mcap_record import read_record

ROOT = Path(__file__).resolve().parents[2]
CLI = [sys.executable, "-m", "rollover_ros"]
TOPICS = ("/roll_rate", "/roll_angle", "/rollover/estimate", "/rollover/events", "/diagnostics")


def _port(proc: subprocess.Popen[str]) -> int:
    """The port the command says it serves on (it prints it before waiting for a client)."""
    assert proc.stderr is not None
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        if found := re.search(r"ws://127\.0\.0\.1:(\d+)", line):
            return int(found.group(1))
        if not line and proc.poll() is not None:
            break
    raise AssertionError("the command never said where it serves")


def _receive(port: int, topics: tuple[str, ...] = TOPICS) -> dict[str, list[dict[str, Any]]]:
    """Subscribe to ``topics`` once they are advertised and decode each message until the
    server closes."""
    got: dict[str, list[dict[str, Any]]] = {}
    with connect(f"ws://127.0.0.1:{port}", subprotocols=[Subprotocol("foxglove.sdk.v1")],
                 open_timeout=20) as ws:
        channels: dict[str, int] = {}
        while not set(topics) <= set(channels):
            msg = ws.recv(timeout=20)
            if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                channels |= {c["topic"]: c["id"] for c in json.loads(msg)["channels"]}
        subs = dict(enumerate(topics, start=1))
        ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": sid, "channelId": channels[topic]} for sid, topic in subs.items()]}))
        try:
            while True:
                msg = ws.recv(timeout=30)
                if isinstance(msg, bytes) and msg[0] == 0x01:  # message data
                    sid, _log_ns = struct.unpack_from("<IQ", msg, 1)
                    got.setdefault(subs[sid], []).append(json.loads(msg[13:]))
        except ConnectionClosed:
            pass
    return got


def test_a_foxglove_client_sees_the_whole_run() -> None:
    bag = ROOT / "bags" / "S3.mcap"
    proc = subprocess.Popen([*CLI, "estimate", str(bag), "--live", "--foxglove", "0",
                             "--rate", "8", "--json"], cwd=ROOT, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        got = _receive(_port(proc))
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    record = read_record(bag)
    assert record.roll_rate is not None
    # every roll-rate sample fed is on /roll_rate (from the subscription on: the client
    # subscribed before the run started, so all)
    assert len(got["/roll_rate"]) == int(record.roll_rate.usable.sum())
    estimates = got["/rollover/estimate"]
    summary = json.loads(out)
    assert len(estimates) > 400
    assert {e["phase"] for e in estimates} >= {"airborne", "sliding", "rolling", "rest"}
    last = estimates[-1]
    assert last["phase"] == "rest"
    # the last estimate is the one the command reports, in the paper's units
    assert record.rest_distance_m is not None and record.total_roll_rad is not None
    assert last["df_ft"] == pytest.approx(m_to_ft(record.rest_distance_m), rel=0.05)
    assert last["thetaf_rolls"] == pytest.approx(rad_to_rolls(record.total_roll_rad), abs=0.1)
    assert last["df_lo_ft"] < last["df_ft"] < last["df_hi_ft"]
    assert summary["estimates"] == len(estimates)
    assert summary["last"]["df_m"] == pytest.approx(last["df_m"], rel=1e-12)
    # before roll initiation there is no prediction: JSON null, never NaN
    assert estimates[0]["df_ft"] is None
    assert {e["event"] for e in got["/rollover/events"]} == {
        "roll initiation", "first contact", "peak roll rate"}
    assert got["/diagnostics"] and "outlier" in got["/diagnostics"][0]["skipped"]
    # every path of the shipped layout names a channel and a field its messages carry
    layout = json.loads((ROOT / "docs" / "foxglove_layout.json").read_text())
    for panel in layout["configById"].values():
        for path in [p["value"] for p in panel.get("paths", [])] + [panel.get("topicPath")]:
            if path is None:
                continue
            topic, _, field = path.partition(".")
            assert topic in got, path
            assert not field or field in got[topic][-1], path


def test_live_needs_foxglove_and_an_output_otherwise() -> None:
    bag = str(ROOT / "bags" / "S3.mcap")
    for args, said in ((["--live"], "--live and --foxglove go together"),
                       ([], "-o OUT.mcap")):
        run = subprocess.run([*CLI, "estimate", bag, *args], cwd=ROOT, text=True,
                             capture_output=True, timeout=120)
        assert run.returncode != 0 and said in run.stderr
        assert "Traceback" not in run.stderr


def test_the_node_serves_the_live_view_to_foxglove(monkeypatch: pytest.MonkeyPatch) -> None:
    # rollover node --foxglove: a real WebSocket client subscribed to the node's live view
    # while a record is replayed to the node over ROS 2 (loopback only)
    import os
    import random
    import threading

    monkeypatch.setenv("FASTDDS_DEFAULT_PROFILES_FILE",
                       str(ROOT / "rollover_ros" / "config" / "fastdds_loopback.xml"))
    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.randint(10, 200)))
    bag = ROOT / "bags" / "S3.mcap"
    node = subprocess.Popen([*CLI, "node", "--from-record", str(bag), "--foxglove", "0"],
                            cwd=ROOT, text=True, env=dict(os.environ),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    got: dict[str, list[dict[str, Any]]] = {}
    try:
        port = _port(node)
        client = threading.Thread(target=lambda: got.update(_receive(port, ("/roll_rate",
                                  "/rollover/estimate", "/rollover/events", "/diagnostics"))))
        client.start()
        time.sleep(2.0)  # subscribed, and the node matched on ROS 2
        # at twice real time (2 kHz): the node with its live view keeps up on a loaded 2-core
        # machine (its capacity is bench/bench_node.py's to measure, not this test's)
        replay = subprocess.run([*CLI, "replay", str(bag), "--topic", "/roll_rate", "--rate",
                                 "2"], cwd=ROOT, env=dict(os.environ), capture_output=True,
                                text=True, timeout=120)
        assert replay.returncode == 0, replay.stderr
        time.sleep(1.0)
    finally:
        node.terminate()  # the server stops with the node: the client's connection closes
        _, err = node.communicate(timeout=30)
    client.join(timeout=60)
    record = read_record(bag)
    assert record.roll_rate is not None and record.total_roll_rad is not None
    assert len(got.get("/roll_rate", [])) == record.roll_rate.t_s.size, err[-2000:]
    estimates = got["/rollover/estimate"]
    assert estimates[-1]["phase"] == "rest"
    assert estimates[-1]["thetaf_rolls"] == pytest.approx(rad_to_rolls(record.total_roll_rad),
                                                          abs=0.1)
    assert {e["event"] for e in got["/rollover/events"]} >= {"roll initiation",
                                                             "peak roll rate"}
    assert got["/diagnostics"]


def test_replay_serves_the_live_view_at_its_pace(monkeypatch: pytest.MonkeyPatch) -> None:
    import os
    import random

    monkeypatch.setenv("ROS_DOMAIN_ID", str(random.randint(10, 200)))
    bag = ROOT / "bags" / "S3.mcap"
    proc = subprocess.Popen([*CLI, "replay", str(bag), "--foxglove", "0", "--rate", "8",
                             "--wait-for", "0"], cwd=ROOT, text=True, env=dict(os.environ),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        got = _receive(_port(proc), ("/roll_rate", "/rollover/estimate", "/rollover/events"))
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    record = read_record(bag)
    assert record.roll_rate is not None and record.total_roll_rad is not None
    assert len(got["/roll_rate"]) == int(record.roll_rate.usable.sum())
    assert got["/rollover/estimate"][-1]["phase"] == "rest"
    assert got["/rollover/estimate"][-1]["thetaf_rolls"] == pytest.approx(
        rad_to_rolls(record.total_roll_rad), abs=0.1)
    assert re.search(r"replayed \d+ messages", err)
