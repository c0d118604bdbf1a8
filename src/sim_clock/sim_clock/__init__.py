"""Sim clock: /clock and the tick/ack synchronisation protocol."""
