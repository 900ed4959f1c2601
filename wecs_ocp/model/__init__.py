"""Component sub-models (CasADi, bond-graph style) and their assembly."""
