"""Benchmarks of wecs-ocp: ``python -m benchmarks`` runs them all into one report (see report.py)."""
