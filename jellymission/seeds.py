"""Which seeds are for what. Every seeded mission the project makes takes its seed from one of these ranges,
and no two ranges share a seed, so a controller is never reported on a mission it was tuned or trained on.
(Campaign episodes draw from numpy's default_rng([campaign seed, episode]), a stream of their own.)"""

from __future__ import annotations

# a suite's splits (missions/suites/*.yaml): each split's seeds lie in its range
TEST = range(1000, 2000)  # reported on, met only once
HELD_OUT = range(2000, 3000)  # to choose between tuned variants
TUNING = range(10000, 20000)  # to tune controllers on (the heading rule's thresholds: 10000-10003)
SPLITS = {"test": TEST, "held_out": HELD_OUT, "tuning": TUNING}
# what learning draws from the suite's families, outside every split
COURSES = range(30000, 40000)  # the route policy's training courses in the period map's world (dyna.courses_first)
FINETUNE = range(40000, 50000)  # fine-tuning's episodes in the fluid (finetune.first_seed)

RANGES = {**SPLITS, "courses": COURSES, "finetune": FINETUNE}


def outside(use: str, first: int, count: int) -> str | None:
    """Why seeds first .. first + count - 1 do not fit the range of `use`, or None when they do."""
    r = RANGES[use]
    if r.start <= first and first + count <= r.stop:
        return None
    return f"{use.replace('_', '-')} seeds {first}-{first + count - 1} leave {r.start}-{r.stop - 1}, the range for them"
