"""Small helpers the study modules share: JSON-safe numbers and a new Axes."""

from __future__ import annotations

from typing import Optional

import numpy as np


def finite(x) -> Optional[float]:
    """float(x), or None for None, NaN or inf (JSON)."""
    if x is None:
        return None
    x = float(x)
    return x if np.isfinite(x) else None


def percent(x, ref) -> Optional[float]:
    """100 (x/ref - 1), or None when either is missing or ref is 0."""
    x, ref = finite(x), finite(ref)
    return None if x is None or ref is None or ref == 0 else 100.0 * (x / ref - 1.0)


def axes(ax, figsize):
    """ax, or the Axes of a new figure of that size."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=figsize)[1]
