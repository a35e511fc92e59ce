"""The one door for handio's ``.npz`` files (trials, state recordings): read, checked, whole.

A file is read with :func:`handio.config.read_bytes` and opened with ``allow_pickle=False``
(an ``.npz`` can hold pickled objects; loading one runs code), every array is decompressed
at once so a corrupt member fails here and not half-way through a check, and the JSON header
is validated with a pydantic model. What can go wrong, a folder, an empty or truncated file, a
header that is not a JSON object, a missing array, arrays whose lengths disagree, becomes one
:class:`~handio.errors.ConfigError` line naming the file.
"""

from __future__ import annotations

import io
import json
import zipfile
import zlib
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from handio.config import one_line, read_bytes, short_repr, validate_model
from handio.errors import ConfigError
from handio.types import WatchdogState

TRIAL_FORMAT = "handio-trial/1"
STATE_FORMAT = "handio-state-recording/1"


def npz_bytes(arrays: Mapping[str, np.ndarray], header: Mapping[str, Any]) -> bytes:
    """The ``.npz`` bytes of ``arrays`` plus ``header`` as JSON in ``__header__``."""
    buf = io.BytesIO()
    # one dict: savez's keyword arguments are the archive's names (mypy reads **arrays as its options)
    named: dict[str, Any] = {"__header__": np.array(json.dumps(header)), **arrays}
    np.savez_compressed(buf, **named)
    return buf.getvalue()


def open_npz(path: Any, fmt: str, what: str) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read every array of an ``.npz`` and its JSON header, checking the header's format.

    Args:
        path: the file.
        fmt: the ``format`` the header must name (:data:`TRIAL_FORMAT`, ...).
        what: what the file should be, for the messages (``"trial file"``).

    Returns:
        ``(arrays, header)``: name -> array (``__header__`` removed), and the header.

    Raises:
        ConfigError: one line naming the file and what is wrong.
    """
    data = read_bytes(path, what)
    if not data:
        raise ConfigError(f"{path}: empty file, not a {fmt} file")
    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as npz:
            if not isinstance(npz, np.lib.npyio.NpzFile):
                raise ConfigError(f"{path}: a single array, not a {fmt} file")
            arrays = {k: npz[k] for k in npz.files}
    except ConfigError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
        raise ConfigError(one_line(f"{path}: not a {fmt} file ({type(exc).__name__}: {exc})")) from None
    head = arrays.pop("__header__", None)
    if head is None or head.shape != () or head.dtype.kind != "U":
        raise ConfigError(f"{path}: not a {fmt} file (no JSON header)")
    try:
        header = json.loads(str(head))
    except ValueError as exc:
        raise ConfigError(one_line(f"{path}: header is not JSON ({exc})")) from None
    if not isinstance(header, dict):
        raise ConfigError(f"{path}: header is {type(header).__name__}, not a JSON object")
    if header.get("format") != fmt:
        raise ConfigError(f"{path}: format {short_repr(header.get('format'))}, expected {fmt!r}")
    for name, array in arrays.items():
        if array.dtype.kind not in "biuf":
            raise ConfigError(f"{path}: array {name!r} holds {array.dtype}, not numbers")
    return arrays, header


def array(arrays: Mapping[str, np.ndarray], name: str, path: Any, shape: tuple[int | None, ...]) -> np.ndarray:
    """``arrays[name]`` checked against ``shape`` (None: any length on that axis).

    Raises:
        ConfigError: the array is missing or has another shape.
    """
    if name not in arrays:
        raise ConfigError(f"{path}: array {name!r} is missing")
    a = arrays[name]
    if a.ndim != len(shape) or any(n is not None and n != m for n, m in zip(shape, a.shape)):
        want = "x".join("N" if n is None else str(n) for n in shape) or "a scalar"
        raise ConfigError(f"{path}: array {name!r} has shape {a.shape}, expected {want}")
    return a


def finite_times(a: np.ndarray, name: str, path: Any) -> np.ndarray:
    """Refuse a time array with a value that is not finite."""
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ConfigError(f"{path}: {name}[{int(bad[0])}] = {float(a[bad[0]])!r} is not finite")
    return a


class TrialHeader(BaseModel):
    """The JSON header of a trial file (``handio.recording.trials.save_trial``)."""

    model_config = ConfigDict(extra="forbid")

    format: Literal["handio-trial/1"]
    n_frames: int = Field(ge=0)
    has_start_state: bool
    stopped_early: bool
    tactile_fingers: list[str]
    world_fingers: list[str]
    gap_fingers: list[str] = Field(default_factory=list)  # trials saved before gaps had none
    watchdog: list[WatchdogState]
    flags: list[list[str]]
    lost_cycles: list[int]
    errors: list[int]
    meta: dict[str, Any] = Field(default_factory=dict)


class _StreamEntry(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str
    sensor: str
    kind: Literal["distance", "position", "image_position", "angle", "rotation", "contact", "force", "level"]


class StateHeader(BaseModel):
    """The JSON header of a state recording (``handio.recording.trials.save_state_recording``)."""

    model_config = ConfigDict(extra="forbid")

    format: Literal["handio-state-recording/1"]
    streams: list[_StreamEntry]
    tactile: list[str]
    tactile_sensor: str
    meta: dict[str, Any] = Field(default_factory=dict)


def trial_header(header: dict[str, Any], path: Any) -> TrialHeader:
    """Validate a trial header (one line naming the field on error)."""
    return validate_model(TrialHeader, header, f"{path}: header")  # type: ignore[no-any-return]


def state_header(header: dict[str, Any], path: Any) -> StateHeader:
    """Validate a state recording header."""
    return validate_model(StateHeader, header, f"{path}: header")  # type: ignore[no-any-return]
