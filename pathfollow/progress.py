"""Progress bars: tqdm on stderr, shown on a terminal (or when asked), never when told not to.

Every long computation takes ``progress``: True shows a bar, False never does, and None (the
default) shows one only when ``sys.stderr`` is a terminal. tqdm's own ``disable=None`` means
the same, but it tests the stream the bar writes to when the bar is made; deciding here, from
``sys.stderr`` at that moment, keeps one rule for every bar (and lets tests that capture
stderr ask for a bar with ``progress=True``).
"""

from __future__ import annotations

import sys
from collections.abc import Iterable
from typing import Any

from tqdm.auto import tqdm

__all__ = ["show_progress", "progress_bar"]


def show_progress(progress: bool | None) -> bool:
    """Whether to draw a bar: ``progress`` if given, else whether stderr is a terminal."""
    if progress is not None:
        return bool(progress)
    isatty = getattr(sys.stderr, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def progress_bar(iterable: Iterable | None = None, *, desc: str, progress: bool | None, **options: Any) -> tqdm:
    """A tqdm bar on ``sys.stderr`` over ``iterable`` (cleared when done unless ``leave=True``)."""
    options.setdefault("leave", False)
    return tqdm(iterable, desc=desc, disable=not show_progress(progress), file=sys.stderr, **options)
