"""Jittered repeats of a mission. A long mission in the fluid is chaotic: a decision that flips sends the
track elsewhere, so one run is one sample of the trip. Repeat k of a mission starts every bell a little
elsewhere: moved by up to JITTER_D0 (uniform over the disc) and turned by up to JITTER_DEG, each bell by its
own draw from `np.random.default_rng(k)`; repeat 0 is the mission as written. `jellymission evaluate --runs`
and tools/shipped_missions.py --runs both repeat this way, so their repeats are the same starts."""

from __future__ import annotations

import numpy as np

from ..scales import D0

JITTER_D0, JITTER_DEG = 0.05, 2.0  # well inside a maze cell and a period's turn: the same trip, a new sample


def jittered(document: dict, starts, headings, k: int) -> dict:
    """The mission document of repeat k, given every bell's start and heading as the mission resolves them
    (Mission.scene.starts, [b.heading for b in Mission.spec.bells])."""
    if k == 0:
        return document
    rng = np.random.default_rng(k)
    moved = []
    for start, heading in zip(starts, headings):
        radius, angle = JITTER_D0 * D0 * np.sqrt(rng.uniform()), rng.uniform(0.0, 2.0 * np.pi)
        moved.append({"start": [float(start[0] + radius * np.cos(angle)), float(start[1] + radius * np.sin(angle))],
                      "heading": float(heading + rng.uniform(-JITTER_DEG, JITTER_DEG))})
    if "swimmers" in document:
        return {**document, "swimmers": [{**bell, **m} for bell, m in zip(document["swimmers"], moved)]}
    return {**document, "swimmer": {**document.get("swimmer", {}), **moved[0]}}


def repeat(document: dict, k: int, base_dir=".") -> dict:
    """Repeat k of a mission document whose starts may be left to its world (a cave's own start)."""
    if k == 0:
        return document
    from .mission import Mission

    mission = Mission.from_dict(document, base_dir=base_dir)
    return jittered(document, mission.scene.starts, [b.heading for b in mission.spec.bells], k)
