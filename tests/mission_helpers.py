"""Small missions for the mission tests: resolution 8, a 0.8 box, a few periods."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def tiny(**changes) -> dict:
    """A navigate mission past one obstacle on a 64^2 grid: about 0.05 s a decision."""
    mission = {
        "name": "tiny",
        "kind": "navigate",
        "seed": 0,
        "solver": {"box": 0.8, "resolution": 8, "reynolds": 100, "stepping": "fast"},
        "swimmer": {"start": [0.4, 0.25], "heading": 90, "sensor": "pressure_skin"},
        "world": {"obstacles": [{"circle": {"centre": [0.4, 0.45], "radius": 0.06}}]},
        "target": [0.45, 0.62],
        "limits": {"periods": 3},
        "output": {"checkpoint_every": 1, "vorticity_every": 2},
    }
    for key, value in changes.items():
        section, _, field = key.partition("__")
        if field:
            mission[section] = {**mission.get(section, {}), field: value}
        elif value is None:
            mission.pop(section, None)
        else:
            mission[section] = value
    return mission


def write(path: Path, mission: dict) -> Path:
    path.write_text(yaml.safe_dump(mission, sort_keys=False))
    return path


def cli(*args, cwd=None, timeout=300) -> subprocess.CompletedProcess:
    """The command line in a fresh interpreter, importing this checkout's packages."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    return subprocess.run([sys.executable, "-m", "jellymission.cli", *map(str, args)], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)
