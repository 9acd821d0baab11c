"""The simulator's MCAP logs read back with the official Python reader (`pip install mcap`).

Runs the walk example into a temporary directory and checks topics, schema names,
message counts and simulation timestamps; then checks that a file cut short (a run
that died) is still readable up to its last complete chunk.
"""

import json
import os
import pathlib
import subprocess

import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader
from mcap.records import Message

REPO = pathlib.Path(__file__).resolve().parents[2]
SECONDS = 3.0
RATE_HZ = 30.0

EXPECTED_SCHEMAS = {
    "/tf": "foxglove.FrameTransforms",
    "/scene": "foxglove.SceneUpdate",
    "/route": "foxglove.PosesInFrame",
    "/joint_states": "hexapod.JointStates",
    "/gait": "hexapod.GaitState",
}


@pytest.fixture(scope="module")
def walk_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("walk")
    mcap_path = out / "run.mcap"
    cargo = os.environ.get("CARGO", "cargo")
    proc = subprocess.run(
        [cargo, "run", "--release", "--quiet", "--example", "walk", "--",
         "--gait", "tripod", "--seconds", str(SECONDS), "--json", "--mcap", str(mcap_path)],
        cwd=REPO, check=True, capture_output=True, text=True,
    )
    return mcap_path, json.loads(proc.stdout)


def test_topics_and_schema_names(walk_run):
    path, _ = walk_run
    with open(path, "rb") as f:
        summary = make_reader(f).get_summary()
    topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
    assert topics == EXPECTED_SCHEMAS
    assert all(summary.schemas[c.schema_id].encoding == "jsonschema" for c in summary.channels.values())


def test_message_counts_follow_the_log_rate(walk_run):
    path, summary_json = walk_run
    counts = {}
    last_ns = {}
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            # Simulation time, not wall-clock time: the log starts near zero.
            assert message.log_time <= int(SECONDS * 1e9) + 100_000
            assert message.log_time >= last_ns.get(channel.topic, 0)
            last_ns[channel.topic] = message.log_time
    expected = SECONDS * RATE_HZ
    for topic in ["/tf", "/joint_states", "/gait"]:
        assert abs(counts[topic] - expected) <= 2, (topic, counts[topic])
    # /scene: the robot every log tick (the walk has no maze or toad, so no static scene).
    assert abs(counts["/scene"] - expected) <= 2
    assert "/route" not in counts
    assert summary_json["physics_steps"] == round(SECONDS / summary_json["dt"])


def test_message_contents(walk_run):
    path, _ = walk_run
    with open(path, "rb") as f:
        msgs = {}
        for _, channel, message in make_reader(f).iter_messages():
            msgs.setdefault(channel.topic, json.loads(message.data))
    tf = msgs["/tf"]["transforms"]
    assert tf[0]["parent_frame_id"] == "world" and tf[0]["child_frame_id"] == "base_link"
    assert len(tf) == 19  # world -> base and 18 joints
    assert set(tf[0]["rotation"]) == {"x", "y", "z", "w"}
    robot = msgs["/scene"]["entities"][0]
    assert robot["id"] == "robot" and len(robot["spheres"]) == 6
    js = msgs["/joint_states"]
    assert len(js["name"]) == len(js["position"]) == 18 and js["name"][0] == "lh_coxa_joint"
    legs = msgs["/gait"]["legs"]
    assert [l["leg"] for l in legs] == ["LH", "RH", "LM", "RM", "LF", "RF"]
    assert all(l["limb_state"] in {"s1", "s2", "s3", "s4"} for l in legs)


def test_cut_short_file_reads_up_to_the_last_chunk(walk_run, tmp_path):
    path, _ = walk_run
    data = path.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(len(data) * 0.7)])
    n = 0
    with open(cut, "rb") as f:
        try:
            for record in StreamReader(f).records:
                if isinstance(record, Message):
                    n += 1
        except Exception:  # the torn last record: everything before it was read
            pass
    # Chunks are finished every simulated second: at least the first second survives.
    assert n >= RATE_HZ * 4
