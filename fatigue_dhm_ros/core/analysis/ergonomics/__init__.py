"""Posture-based ergonomic scores: RULA, REBA, EN 1005-4 zones (docs/guide/ergonomics.md).

``tables`` holds the published tables; ``mapping`` turns the model's coordinates into the
methods' body-part angles; ``rula``, ``reba``, ``en1005`` score them; ``assess`` scores a run.
"""
