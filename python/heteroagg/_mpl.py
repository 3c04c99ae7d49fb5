"""Lazy matplotlib import shared by the plotting modules."""

from __future__ import annotations

import os
import sys


def pyplot():
    """Import matplotlib.pyplot, selecting the Agg backend on Linux without a display."""
    import matplotlib

    headless = sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    )
    if headless and "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt
