"""The Gaussian MRF of the action gist (thesis §3.3.1-3.3.2): Eq. 3.1's single meta motion
similarity under the conditions of Fig. 3.4, and Eq. 3.2's influence and its argmax.

Split from :mod:`gist.action`, which re-exports every name here. Arrays are per frame;
sigma counts frames (:mod:`gist.units` turns seconds into frames).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from gist.idle import IDLE

# Quadrant of each kinetic label (Fig. 3.4): the required
# sign of v3 (abduction) and v4 (MCP); a zero value satisfies both signs.
_V3_SIGN = np.array([+1, -1, -1, +1, +1, -1, -1, +1])
_V4_SIGN = np.array([+1, +1, -1, -1, +1, +1, -1, -1])
_CLOSING = np.array([-1, -1, -1, -1, +1, +1, +1, +1])
_SIGNS = np.array([-1, 0, 1])
_CONDITION_TABLE = np.array(
    [
        (c == _CLOSING) & ((a == 0) | (a == _V3_SIGN)) & ((b == 0) | (b == _V4_SIGN))
        for c in _SIGNS
        for a in _SIGNS
        for b in _SIGNS
    ]
)
"""``C^j`` for each (open/close, v3, v4) sign triple, indexed ``9 (c+1) + 3 (s3+1) + (s4+1)``."""

_CONDITION_TABLE_T = np.ascontiguousarray(_CONDITION_TABLE.T, dtype=np.float32)
"""The table labels x patterns, float32 (:func:`_kinetic_labels_fft`)."""


def _sign_pattern(v: np.ndarray) -> np.ndarray:
    """Row of :data:`_CONDITION_TABLE` for each frame: the (open/close, v3, v4) signs."""
    close = np.sign(np.where(v[:, 1] != 0, v[:, 1], v[:, 0])).astype(np.int8)
    s3 = np.sign(v[:, 2]).astype(np.int8)
    s4 = np.sign(v[:, 3]).astype(np.int8)
    return (close + 1) * 9 + (s3 + 1) * 3 + (s4 + 1)


def condition_matrix(v: np.ndarray) -> np.ndarray:
    """The conditions ``C^j`` of the eight kinetic meta motions (Fig. 3.4), frames x 8.

    Open/close is the sign of v2, or of v1 where v2 = 0; a frame where both are 0 matches no
    kinetic label. The quadrant needs ``v3 >= 0`` (labels 1, 4, 5, 8) or ``<= 0`` (2, 3, 6, 7)
    and ``v4 >= 0`` (1, 2, 5, 6) or ``<= 0`` (3, 4, 7, 8); zero satisfies both, so a frame
    may match several labels.
    """
    # 27 sign patterns, each one row of the table: a lookup instead of 8 comparisons a frame
    return _CONDITION_TABLE[_sign_pattern(v)]


def single_similarity(v: np.ndarray, eps: float = 0.05) -> np.ndarray:
    """Eq. 3.1: ``I[i, j] = sum_k |v_i^k| + eps`` where ``C^j`` holds, else 0 (frames x 8)."""
    return condition_matrix(v) * (np.abs(v).sum(axis=1, keepdims=True) + eps)


def gaussian_kernel(sigma: float, truncate: float = 8.0) -> np.ndarray:
    """The density ``G(t, i, sigma)`` of Eq. 3.2 sampled at ``t - i = -r..r``, r = truncate*sigma."""
    radius = max(1, int(np.ceil(truncate * sigma)))
    d = np.arange(-radius, radius + 1, dtype=float)
    return np.exp(-(d**2) / (2 * sigma**2)) / (sigma * np.sqrt(2 * np.pi))


def mrf_influence(intensity: np.ndarray, sigma: float, truncate: float = 8.0) -> np.ndarray:
    """Eq. 3.2: ``P[i, j] = sum_t I[t, j] G(t, i, sigma)`` as a truncated convolution.

    The thesis's neighbourhood is the whole sequence; beyond ``truncate * sigma`` frames the
    Gaussian is below floating resolution, so the result equals the full O(N^2) sum to
    floating tolerance at O(N sigma) cost. Frames outside the recording contribute nothing.

    The direct sum is evaluated as dense matrix products: the frames are cut into blocks of
    ``B`` outputs, each needing ``B + 2r`` inputs, and one banded ``B x (B + 2r)`` matrix of
    kernel values multiplies all blocks and columns at once. That does about
    ``(B + 2r) / (2r + 1)`` times the multiply-adds of a plain filter, but at BLAS speed, so
    an hour of 100 Hz data is several times faster than ``scipy.ndimage.correlate1d``; it
    stays an exact float64 sum (no FFT rounding, zeros stay zeros). Rows are processed in
    chunks to bound the temporary memory.

    Args:
        intensity: ``I``, frames x labels (any number of label columns).
        sigma: Gaussian standard deviation, frames.
        truncate: cut-off, in units of sigma.
    """
    intensity = np.asarray(intensity, dtype=float)
    kernel = gaussian_kernel(sigma, truncate)
    n, cols = intensity.shape
    r = (kernel.size - 1) // 2
    if r > _FFT_RADIUS and n > 4 * r:
        return _influence_fft(intensity, kernel)
    block = max(64, 2 * r)
    band = np.zeros((block, block + 2 * r))
    for i in range(block):
        band[i, i : i + 2 * r + 1] = kernel
    out = np.empty((n, cols))
    chunk = block * max(1, 32768 // block)
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        n_blocks = -(-(hi - lo) // block)
        padded = np.zeros((n_blocks * block + 2 * r, cols))
        src_lo, src_hi = max(0, lo - r), min(n, lo + n_blocks * block + r)
        padded[src_lo - (lo - r) : src_hi - (lo - r)] = intensity[src_lo:src_hi]
        windows = sliding_window_view(padded, (block + 2 * r, cols))[::block, 0]
        stacked = windows.transpose(1, 0, 2).reshape(block + 2 * r, n_blocks * cols)
        res = (band @ stacked).reshape(block, n_blocks, cols).transpose(1, 0, 2)
        out[lo:hi] = res.reshape(n_blocks * block, cols)[: hi - lo]
    return out


_FFT_RADIUS = 48
"""Kernel radius, frames, above which :func:`mrf_influence` convolves by FFT: the banded
product costs O(r) per frame, the FFT O(log r); at 100 Hz a sigma of 0.2 s is r = 80."""


def _influence_fft(intensity: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Eq. 3.2 by FFT convolution, in float32 (``scipy.fft``), frames x labels float32.

    float32 halves the cost, and the labels need only the order of the influences: their
    error, about 1e-7 of the largest value *of the recording*, is far below the differences
    that decide a label wherever a motion is near; in the kernel's far tails (influence
    below about 1e-4 of the largest) the order may differ from the exact sum, on frames the
    idle pass then labels from the glove's stillness alone
    (``tests/gist/test_action.py::test_fft_labels_match_the_direct_sum_of_eq_3_2``);
    :func:`labels_from_influence` counts float32 influences within a relative 1e-5 as tied.
    The FFT leaves rounding residue where the direct sum is exactly 0; values below 1e-6 of
    the largest are therefore set to 0, so that "no evidence" (all zero) stays exact.
    """
    from scipy import fft

    n, r = intensity.shape[0], (kernel.size - 1) // 2
    size = fft.next_fast_len(n + kernel.size - 1, real=True)
    # transposed: each label's frames contiguous, the transform runs along memory
    spectrum = fft.rfft(np.ascontiguousarray(intensity.T, dtype=np.float32), size, axis=-1)
    spectrum *= fft.rfft(kernel.astype(np.float32), size)
    out = fft.irfft(spectrum, size, axis=-1)[:, r : r + n].T
    del spectrum
    top = float(np.abs(out).max(initial=0.0))
    out[out < 1e-6 * top] = 0.0
    return out


def labels_from_influence(p: np.ndarray) -> np.ndarray:
    """``argmax_j P[i, j]`` + 1 over the kinetic columns, idle where there is no evidence.

    Labels whose influence is within a relative 1e-12 (float32 input: 1e-5) of the largest
    count as tied, and the
    first of them wins: a frame with a zero v3 or v4 matches two labels with equal intensity
    (Fig. 3.4), and the summation order of a matrix product must not break that tie.
    A frame with no kinetic evidence within the kernel's reach (``P`` all zero) gets label 9:
    nothing moved near it.

    Args:
        p: influence, frames x 8.
    """
    top = p.max(axis=1, keepdims=True)
    rel = 1e-5 if p.dtype == np.float32 else 1e-12  # float32: the FFT path's rounding
    labels = (np.argmax(p >= top * (1.0 - rel), axis=1) + 1).astype(np.int8)
    labels[top[:, 0] <= 0.0] = IDLE
    return labels


def kinetic_labels(v: np.ndarray, sigma: float, eps: float = 0.05, truncate: float = 8.0) -> np.ndarray:
    """First pass: ``argmax_j P[i, j]`` over the kinetic labels 1..8 (int array); see
    :func:`labels_from_influence` for ties and frames without evidence.

    For a wide kernel on a long recording (the FFT path of :func:`mrf_influence`) the same
    labels come from :func:`_kinetic_labels_fft`, which keeps every array labels x frames.
    """
    radius = max(1, int(np.ceil(truncate * sigma)))
    if radius > _FFT_RADIUS and v.shape[0] > 4 * radius:
        return _kinetic_labels_fft(v, gaussian_kernel(sigma, truncate), eps)
    return labels_from_influence(mrf_influence(single_similarity(v, eps), sigma, truncate))


def _kinetic_labels_fft(v: np.ndarray, kernel: np.ndarray, eps: float) -> np.ndarray:
    """:func:`labels_from_influence` of :func:`_influence_fft`, computed labels x frames.

    The same float32 numbers as the frames x labels path, so the same labels (a test checks
    it): Eq. 3.1's intensity is written straight into the transposed, contiguous float32
    layout the transform runs along (a table lookup of the frame's sign pattern times its
    amplitude), the kernel's spectrum is computed once per recording, and the argmax is
    eight passes over contiguous rows instead of a reduction across them.
    """
    from scipy import fft

    n, r = v.shape[0], (kernel.size - 1) // 2
    size = fft.next_fast_len(n + kernel.size - 1, real=True)
    amplitude = (np.abs(v).sum(axis=1) + eps).astype(np.float32)
    # labels x frames, float32, written into the zero-padded buffer the transform reads
    intensity = np.zeros((_CONDITION_TABLE_T.shape[0], size), dtype=np.float32)
    # mode "clip": the indices are 0..26 by construction, and "raise" would buffer the output
    np.take(_CONDITION_TABLE_T, _sign_pattern(v), axis=1, out=intensity[:, :n], mode="clip")
    intensity[:, :n] *= amplitude
    spectrum = fft.rfft(intensity, axis=-1)
    del intensity
    spectrum *= _kernel_spectrum_of(kernel, size)
    p = fft.irfft(spectrum, size, axis=-1)[:, r : r + n]
    del spectrum
    top = max(float(p.max(initial=0.0)), -float(p.min(initial=0.0)))
    p[p < 1e-6 * top] = 0.0
    best = p.max(axis=0)
    tied = best * np.float32(1.0 - 1e-5)
    labels = np.full(n, IDLE, dtype=np.int8)
    for j in range(p.shape[0] - 1, -1, -1):  # the first tied label wins, as in argmax
        labels[p[j] >= tied] = j + 1
    labels[best <= 0.0] = IDLE
    return labels


def _kernel_spectrum_of(kernel: np.ndarray, size: int) -> np.ndarray:
    """``rfft`` of the float32 kernel at ``size`` points, computed once for all fingers."""
    return _spectrum_cache(kernel.tobytes(), size)


@lru_cache(maxsize=8)
def _spectrum_cache(kernel_bytes: bytes, size: int) -> np.ndarray:
    from scipy import fft

    return fft.rfft(np.frombuffer(kernel_bytes, dtype=float).astype(np.float32), size)
