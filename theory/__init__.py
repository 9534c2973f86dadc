"""Projection-function theory and the elastic reference (issue 5; not built yet)."""
