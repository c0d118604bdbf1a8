"""Genetic vehicle router with triplet costs bought from the planner pool."""
