"""Physical constants used by more than one model, each defined once with its source."""

G = 9.81
"""m/s², standard gravity: the value Anderson et al. 2007 normalise joint strength with
(T = C1·m·g·H, as RBDL's Millard2016TorqueMuscle does) and the human model's gravity."""
