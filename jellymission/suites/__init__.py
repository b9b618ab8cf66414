"""Suites: families of seeded mission instances (tuning, held-out and test splits) and their evaluation."""

from .schema import SPLITS, Suite, load_suite

__all__ = ["SPLITS", "Suite", "load_suite"]
