"""Object tracks from video by CAMShift (thesis §4.3.2, Fig. 4.12-4.13); needs OpenCV.

OpenCV is an optional extra (``pip install 'handio[camera]'``, which brings
``opencv-python-headless``); it is imported inside :func:`track_camshift`, so this module imports
without it and says what to install when it is missing.

The thesis assigns the object region by hand on the first image, tracks it with CAMShift on the
hue back-projection, and analyses the bounding-box centre in normalised image coordinates, so
that a criterion ("moves at most 5 % in the image") survives a change of camera.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from gist.optional import require_cv2


@dataclass(frozen=True)
class CameraTrack:
    """A tracked object in an image sequence.

    Attributes:
        centres: bounding-box centre per frame, normalised: x / width, y / height, (N, 2) in [0, 1].
        windows: the search window per frame, pixels (x, y, w, h), (N, 4).
        image_size: (width, height), pixels.
    """

    centres: np.ndarray
    windows: np.ndarray
    image_size: tuple[int, int]


def _cv2():  # noqa: ANN202 - returns the cv2 module
    return require_cv2()


def track_camshift(
    frames: Sequence[np.ndarray],
    window: tuple[int, int, int, int],
    *,
    min_saturation: int = 60,
    min_value: int = 32,
    hue_bins: int = 16,
    max_iterations: int = 10,
    epsilon: float = 1.0,
) -> CameraTrack:
    """Track an object with CAMShift from a hand-assigned region of the first frame.

    Args:
        frames: BGR images (H, W, 3), uint8, all the same size.
        window: the object's region in the first frame, pixels (x, y, w, h).
        min_saturation: pixels below this saturation (0..255) are left out of the hue model
            (grey pixels have no reliable hue).
        min_value: pixels darker than this (0..255) are left out.
        hue_bins: bins of the hue histogram.
        max_iterations: CAMShift's iteration limit per frame.
        epsilon: CAMShift's convergence threshold, pixels.

    Raises:
        MissingDependency: OpenCV is not installed.
        ValueError: no frames, frames of different sizes, or a window outside the image.
    """
    cv2 = _cv2()
    if not len(frames):
        raise ValueError("frames: no images")
    h, w = frames[0].shape[:2]
    x, y, ww, wh = (int(v) for v in window)
    if ww <= 0 or wh <= 0 or x < 0 or y < 0 or x + ww > w or y + wh > h:
        raise ValueError(f"window: {window!r} is not inside the {w} x {h} image")
    hsv = cv2.cvtColor(frames[0], cv2.COLOR_BGR2HSV)
    mask = cv2.inRange(hsv, np.array((0, min_saturation, min_value)), np.array((180, 255, 255)))
    roi = (slice(y, y + wh), slice(x, x + ww))
    hist = cv2.calcHist([hsv[roi]], [0], mask[roi], [hue_bins], [0, 180])
    cv2.normalize(hist, hist, 0, 255, cv2.NORM_MINMAX)
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, max_iterations, epsilon)
    track = (x, y, ww, wh)
    centres, windows = [], []
    for i, frame in enumerate(frames):
        if frame.shape[:2] != (h, w):
            raise ValueError(f"frames[{i}]: size {frame.shape[1]} x {frame.shape[0]}, first frame {w} x {h}")
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        valid = cv2.inRange(hsv, np.array((0, min_saturation, min_value)), np.array((180, 255, 255)))
        back = cv2.calcBackProject([hsv], [0], hist, [0, 180], 1) & valid
        box, track = cv2.CamShift(back, track, criteria)
        (cx, cy), _, _ = box
        centres.append((cx / w, cy / h))
        windows.append(track)
    return CameraTrack(np.array(centres, dtype=float), np.array(windows, dtype=int), (w, h))
