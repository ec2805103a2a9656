"""``road demo``: the whole graph (sim, ViT judge explained by the rules, a driver) in one command."""

import re
import subprocess
import sys
from pathlib import Path

import cv2

REPO = Path(__file__).resolve().parents[1]


def test_demo_prints_each_episode_judges_its_crashes_and_draws_one(tmp_path):
    # The aggressive driver makes the crashes; seed 7 crashes in the first episodes (deterministic).
    result = subprocess.run([sys.executable, "-m", "road.cli", "demo", "--scenario", "intersection",
                             "--driver", "aggressive", "--episodes", "3", "--kg-uri", "memory", "--out", str(tmp_path)],
                            capture_output=True, text=True, timeout=600, cwd=REPO)
    assert result.returncode == 0, result.stderr[-3000:]
    out = result.stdout
    assert "== intersection: sim + judge + scripted aggressive driver, 3 episodes ==" in out
    episodes = re.findall(r"^\[intersection\] episode (\d+): (\w+) after (\d+) steps$", out, re.MULTILINE)
    assert [int(number) for number, _, _ in episodes] == [0, 1, 2]
    crashes = [outcome for _, outcome, _ in episodes if outcome == "crash"]
    assert crashes, f"no crash in the demo's episodes: {episodes}"
    verdicts = re.findall(r"^    verdict: ego (primary|shared|secondary) responsibility \(ratio [\d.]+, vit p=[\d.]+\); "
                          r"rules: \w+ \((primary|shared|secondary)\)", out, re.MULTILINE)
    assert len(verdicts) == len(crashes), out
    row = re.search(r"^\| intersection / scripted aggressive driver \| 3 \| (.+) \|$", out, re.MULTILINE)
    assert row, out
    strip = tmp_path / "collision_intersection.png"
    assert f"key frames of one collision with its verdict: {strip}" in out
    image = cv2.imread(str(strip))
    assert image is not None and image.shape[1] in (256, 512, 768, 1024) and image.shape[0] > 256  # 1-4 frames + text
