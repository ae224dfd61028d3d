"""Bags: writing, reading, inspecting, recovering; OpenSim exports."""
