"""Triplet path planner: the multi-objective evolutionary planner, the exact lattice reference and the planner node."""
