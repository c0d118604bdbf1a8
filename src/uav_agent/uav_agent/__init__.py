"""Swarm behaviour model, batch engine, metrics and the UAV agent node."""
