"""Numerics on recorded runs: indicators, task cycles, envelopes, ergonomics."""
