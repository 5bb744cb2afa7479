"""A colour per segment, shared by the adapters and the plots (no matplotlib needed)."""

from __future__ import annotations

import numpy as np

__all__ = ["PALETTE", "NO_LABEL_COLOR", "label_colors"]

#: Twelve well separated colours (RGB in 0..1); labels beyond cycle through them.
PALETTE = np.array([
    (0.122, 0.467, 0.706), (1.000, 0.498, 0.055), (0.173, 0.627, 0.173),
    (0.839, 0.153, 0.157), (0.580, 0.404, 0.741), (0.549, 0.337, 0.294),
    (0.890, 0.467, 0.761), (0.737, 0.741, 0.133), (0.090, 0.745, 0.812),
    (0.682, 0.780, 0.910), (1.000, 0.733, 0.471), (0.596, 0.875, 0.541),
], dtype=np.float64)
#: Colour of ``NO_LABEL`` (unreferenced vertices).
NO_LABEL_COLOR = np.array((0.6, 0.6, 0.6), dtype=np.float64)


def label_colors(labels: np.ndarray, alpha: float = 1.0) -> np.ndarray:
    """RGBA colours in 0..1, shape ``(len(labels), 4)``, one per label value."""
    labels = np.asarray(labels).astype(np.int64)
    rgb = PALETTE[np.mod(labels, len(PALETTE))]
    rgb[labels == 0xFFFFFFFF] = NO_LABEL_COLOR
    return np.concatenate([rgb, np.full((len(labels), 1), float(alpha))], axis=1)
