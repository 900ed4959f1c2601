"""Flexible structure: Rayleigh beams (blades, tower) and the rigid hub (paper §2.2)."""
