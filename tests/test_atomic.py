"""road_runtime.atomic: a writer killed at any moment leaves the old file or the new one, never a torn one."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from road_runtime import atomic

SIZE = 8 << 20
"""Bytes per version: large enough that a kill lands inside a write most of the time."""

ALTERNATING_WRITER = f"""
import sys
from road_runtime import atomic
path = sys.argv[1]
versions = [bytes([ord("a")]) * {SIZE}, bytes([ord("b")]) * {SIZE}]
atomic.write_bytes(path, versions[0])
print("first written", flush=True)
index = 1
while True:
    atomic.write_bytes(path, versions[index % 2])
    index += 1
"""


def test_a_writer_killed_mid_write_leaves_one_whole_version(tmp_path):
    target = tmp_path / "table.csv"
    for delay_s in (0.05, 0.13, 0.31):
        writer = subprocess.Popen([sys.executable, "-c", ALTERNATING_WRITER, str(target)], stdout=subprocess.PIPE,
                                  text=True, env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
        try:
            assert writer.stdout.readline().strip() == "first written"
            time.sleep(delay_s)
        finally:
            writer.send_signal(signal.SIGKILL)
            writer.wait()
        data = target.read_bytes()
        assert len(data) == SIZE and data in (b"a" * SIZE, b"b" * SIZE), "a killed writer left a torn file"


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "run" / "checkpoint.json"
    atomic.write_json(target, {"num_timesteps": 10})
    with pytest.raises(TypeError):
        atomic.write_json(target, {"num_timesteps": object()})  # fails while encoding
    with pytest.raises(TypeError, match="pickle"):
        atomic.torch_save({"unpicklable": threading.Lock()}, target)  # fails while serialising
    assert json.loads(target.read_text()) == {"num_timesteps": 10}
    assert sorted(p.name for p in target.parent.iterdir()) == ["checkpoint.json"]


def test_writes_create_folders_and_copies_and_hashes_are_exact(tmp_path):
    data = os.urandom(3 << 20)  # more than one 1 MB hashing block
    source = tmp_path / "policy.pt"
    atomic.write_bytes(source, data)
    copy = atomic.copy_file(source, tmp_path / "models" / "deep" / "policy.pt")
    assert copy.read_bytes() == data
    assert atomic.sha256(copy) == hashlib.sha256(data).hexdigest()
    atomic.write_json(tmp_path / "m.json", {"b": 1, "a": [1, 2]})
    assert (tmp_path / "m.json").read_text() == '{\n  "a": [\n    1,\n    2\n  ],\n  "b": 1\n}\n'


def test_figures_and_images_are_written_in_their_suffixs_format(tmp_path):
    import cv2
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    figure, axis = plt.subplots(figsize=(2, 2))
    axis.plot([0, 1], [1, 0])
    png = atomic.write_figure(figure, tmp_path / "plots" / "curve.png", dpi=50)
    svg = atomic.write_figure(figure, tmp_path / "plots" / "curve.svg")
    plt.close(figure)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and b"<svg" in svg.read_bytes()[:500]

    image = np.zeros((12, 20, 3), np.uint8)
    image[:, :, 2] = 255  # red in OpenCV's BGR order
    written = atomic.write_image(tmp_path / "strip.png", image)
    assert np.array_equal(cv2.imread(str(written)), image)
    with pytest.raises(ValueError, match="cannot encode"):
        atomic.write_image(tmp_path / "strip.nosuchformat", image)
    assert not (tmp_path / "strip.nosuchformat").exists()
