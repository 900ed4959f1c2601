"""Data shipped with wecs-ocp: the paper turbine and the NACA 4415 polar."""
