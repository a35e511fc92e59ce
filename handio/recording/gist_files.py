"""Action gist files (``handio gist extract --json``), read through one checked door.

:func:`load_action_gist` reads the JSON with :func:`handio.config.load_json` and validates it
with :class:`ActionGistFile` (unknown keys, a label outside 1..9, a motion past the last frame,
motions that leave a gap or overlap, times that go back: each refused with file, field and
value on one line) before :class:`gist.action.ActionGist` is built from it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, model_validator

from gist.action import ActionGist, GistParams
from gist.fingers import FingerName
from handio.config import load_json, validate_model
from handio.errors import ConfigError


class _Motion(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    finger: FingerName
    label: int = Field(ge=1, le=9)
    start: int = Field(ge=0)
    end: int = Field(ge=0)
    start_time: float
    end_time: float
    delta: tuple[float, float, float, float]


class ActionGistFile(BaseModel):
    """The JSON form of :meth:`gist.action.ActionGist.to_dict`, checked field by field."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    n_frames: int = Field(ge=2)
    params: dict[str, Any] = Field(default_factory=dict)
    settings: dict[str, Any] | None = None
    """What ``gist extract`` resolved its settings to (rate, noise, seconds and frames): a report."""
    motions: dict[FingerName, list[_Motion]] = Field(min_length=1)

    @model_validator(mode="after")
    def _cover_the_frames(self) -> ActionGistFile:
        # Every finger's motions tile frames 0..n_frames-1 in order (extract_action_gist
        # makes them so); the state side reads frame times off these edges.
        edges: dict[int, float] = {}
        for finger, ms in self.motions.items():
            if not ms:
                raise ValueError(f"motions.{finger}: no motions")
            frame = 0
            for i, m in enumerate(ms):
                where = f"motions.{finger}.{i}"
                if m.finger != finger:
                    raise ValueError(f"{where}.finger: {m.finger!r} under finger {finger!r}")
                if m.start != frame or m.end < m.start:
                    raise ValueError(f"{where}: frames {m.start}..{m.end}, expected to start at frame {frame}")
                if m.end_time < m.start_time:
                    raise ValueError(f"{where}: end_time {m.end_time!r} before start_time {m.start_time!r}")
                for f, t in ((m.start, m.start_time), (m.end, m.end_time)):
                    if edges.setdefault(f, t) != t:
                        raise ValueError(f"{where}: frame {f} at {t!r} s, elsewhere at {edges[f]!r} s")
                frame = m.end + 1
            if frame != self.n_frames:
                raise ValueError(f"motions.{finger}: end at frame {frame - 1}, n_frames is {self.n_frames}")
        ordered = sorted(edges.items())
        for (f0, t0), (f1, t1) in zip(ordered, ordered[1:]):
            if not t1 > t0:
                raise ValueError(f"frame {f1} at {t1!r} s is not after frame {f0} at {t0!r} s")
        return self


def load_action_gist(path: str | Path) -> ActionGist:
    """Read an action gist JSON file (``handio gist extract --json``).

    Raises:
        ConfigError: missing, unreadable, not JSON, or a bad field (one line with the field).
    """
    data = validate_model(ActionGistFile, load_json(path, "action gist"), str(path))
    try:
        GistParams(**data.params)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: params: {exc}") from None
    return ActionGist.from_dict(data.model_dump(exclude={"settings"}))
