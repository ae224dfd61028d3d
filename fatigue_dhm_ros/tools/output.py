"""A tool's output file: '-' is stdout; one that cannot be written is a FileAccessError
(``cli.main`` prints it as one line naming the path, exit code 2)."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import FileAccessError


def write_output(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` ('-': stdout)."""
    if str(path) == "-":
        sys.stdout.write(text)
        return
    try:
        Path(path).write_text(text, encoding="utf-8")
    except OSError as exc:
        raise FileAccessError.of(exc, "cannot write the output") from exc
