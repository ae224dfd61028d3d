"""Geometry for viewers: TF transforms and markers from the published state."""
