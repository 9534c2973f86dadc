"""Transfer-matrix analysis of the cut packing (issues 3 and 4; not built yet)."""
