"""Steady operating points (trim), linearisation, modal analysis, multi-blade transform."""
