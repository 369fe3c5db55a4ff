"""The example scripts, run as a user runs them, on the bundled example data."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import sightline

EXAMPLES_DIR = pathlib.Path(__file__).resolve().parents[1] / "examples"


def _run(script: str, *args: str, server) -> str:
    env = dict(os.environ, SIGHTLINE_SERVER=server.address)  # as a user would set it
    done = subprocess.run([sys.executable, str(EXAMPLES_DIR / script), *args],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_recognize_example(server, learned: sightline.Client, examples):
    out = _run("recognize.py", str(examples / "queries/breakfast_partial.json"), server=server)
    lines = out.splitlines()
    assert lines[0].startswith("breakfast_setting  version ")
    assert lines[0].endswith("confidence 66.7%  coverage 4/6")
    assert lines[-1].split() == ["missing", "Cup#1,", "Spoon#1"]


def test_robot_loop_example_completes_both_scenes(server, learned: sightline.Client, examples):
    out = _run("robot_loop.py", str(examples / "worlds/breakfast_kitchen.json"),
               "--environment", "kitchen", server=server)
    last = out.splitlines()[-1]
    assert last.startswith("complete after "), out
    assert "breakfast_setting 100%" in last and "coffee_corner 100%" in last
    assert int(last.split()[2]) <= 30
