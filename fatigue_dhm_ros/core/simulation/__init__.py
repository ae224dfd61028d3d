"""Physics: Pinocchio contact dynamics, external wrenches, motor noise."""
