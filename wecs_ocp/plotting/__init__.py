"""Figures. Built on matplotlib's object API (no pyplot state); callers save them."""
