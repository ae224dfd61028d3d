"""Classes registered by name, selected by a configuration key (tasks, contacts)."""

from __future__ import annotations


def register(registry: dict[str, type], what: str, kind: str):
    """Class decorator that enters the class into ``registry`` as ``kind`` and sets its
    ``kind``; ValueError naming ``what`` when the name is taken."""
    def add(cls):
        if kind in registry:
            raise ValueError(f"{what} '{kind}' is registered twice")
        registry[kind] = cls
        cls.kind = kind
        return cls
    return add
