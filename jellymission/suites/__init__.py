"""Suites: families of seeded mission instances (tuning, held-out and test splits), their file
(schema.py), their generators (families.py) and the one evaluator (evaluate.py, settings.py)."""
