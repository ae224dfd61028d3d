"""The configuration tree, a scenario, the five stages of one control step, the loop."""
