"""The statistics every evaluation reports, in one place: bootstrap intervals, paired differences and
the compact table cells they are printed in (suites/evaluate.py)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

BOOTSTRAP = 10_000


def bootstrap(values, stat: Callable = np.median, seed: int = 0, draws: int = BOOTSTRAP) -> tuple[float, float]:
    """The 95% percentile-bootstrap interval of stat(values); (nan, nan) for no values."""
    values = np.asarray(values, dtype=float)
    if len(values) == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    resampled = stat(values[rng.integers(0, len(values), (draws, len(values)))], axis=1)
    return float(np.percentile(resampled, 2.5)), float(np.percentile(resampled, 97.5))


def paired(times: Mapping, baseline: Mapping, keys) -> dict:
    """Mean of times[k] - baseline[k] over `keys` (the instances both have), with its 95% bootstrap
    interval and the mean relative difference; None entries where there are no keys."""
    keys = list(keys)
    diff = np.array([times[k] - baseline[k] for k in keys], dtype=float)
    base = np.array([baseline[k] for k in keys], dtype=float)
    return {"layouts": len(keys), "mean_diff_T": float(diff.mean()) if len(diff) else None,
            "ci95_T": bootstrap(diff, np.mean) if len(diff) else None,
            "mean_relative": float(np.mean(diff / base)) if len(diff) else None}


def ci_cell(interval) -> str:
    """A table cell for an interval: 'lo-hi', or '-' for none."""
    return "-" if not interval else f"{interval[0]:.1f}-{interval[1]:.1f}"


def median_cell(median, interval) -> str:
    return "-" if median is None else f"{median:.2f} ({ci_cell(interval)})"


def paired_cell(entry: dict | None) -> str:
    return "-" if not entry or entry["mean_diff_T"] is None else \
        f"{entry['mean_diff_T']:+.2f} ({ci_cell(entry['ci95_T'])}, {entry['layouts']})"


def table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"
