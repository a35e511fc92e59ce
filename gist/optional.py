"""Optional dependencies of the pure layer, named by the extra that installs them.

``gist`` imports nothing from ``handio``: a missing package is a :class:`MissingDependency`
(an :class:`ImportError`), which the ``handio`` command line reports as bad input (exit 2)
with the ``pip install`` line to fix it.
"""

from __future__ import annotations

from typing import Any


class MissingDependency(ImportError):
    """An optional package is not installed; the message names the extra that brings it."""


def require_matplotlib() -> Any:
    """Import matplotlib headless (Agg unless a backend was chosen) and return ``pyplot``.

    Raises:
        MissingDependency: matplotlib is not installed.
    """
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingDependency("plots need matplotlib: pip install 'handio[viz]'") from exc
    return plt


def require_cv2() -> Any:
    """Import OpenCV and return ``cv2``.

    Raises:
        MissingDependency: OpenCV is not installed.
    """
    try:
        import cv2
    except ImportError as exc:
        raise MissingDependency(
            "camera tracking needs OpenCV: pip install 'handio[camera]' (opencv-python-headless)"
        ) from exc
    return cv2
