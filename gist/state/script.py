"""The state-action gist script (Fig. 4.1): stages with their checking moments and criteria."""

from __future__ import annotations

import difflib
import json
from collections.abc import Mapping
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationInfo,
    field_validator,
)

from gist.action import ActionGist
from gist.state.kinds import Criterion, describe_signals


class MotionAnchor(BaseModel):
    """A checking moment named by a meta motion, as Tab. 6.1 does.

    Tab. 6.1's second moment, "the middle finger completes meta motion 2", is
    ``{finger: MF, label: 2, edge: end}``.

    Attributes:
        finger: the finger.
        label: the meta motion 1..9.
        occurrence: which of that finger's motions with this label (0 = the first).
        edge: ``start`` (the finger is about to start it) or ``end`` (it completes it).
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    finger: Literal["TH", "FF", "MF", "RF", "LF"]
    label: int = Field(ge=1, le=9)
    occurrence: int = Field(default=0, ge=0)
    edge: Literal["start", "end"] = "end"

    def progress(self, action: ActionGist) -> float:
        """The anchor's normalised time in ``action``.

        ``start / n_frames`` for a start, ``(end + 1) / n_frames`` for an end.

        Raises:
            ValueError: the action gist has no such motion.
        """
        matches = [m for m in action.motions.get(self.finger, ()) if m.label == self.label]
        if self.occurrence >= len(matches):
            raise ValueError(
                f"anchor: finger {self.finger} has {len(matches)} meta motions {self.label} in the "
                f"action gist, occurrence {self.occurrence} asked for"
            )
        m = matches[self.occurrence]
        return (m.start if self.edge == "start" else m.end + 1) / action.n_frames


class Stage(BaseModel):
    """One stage: the criteria checked from the previous checking moment to ``end``.

    Attributes:
        end: the checking moment, normalised time in (0, 1].
        checkpoint: the moment in words (Tab. 6.1's first column).
        anchor: the meta motion that defines the moment, or several whose latest edge is the
            moment (Tab. 6.1: "the thumb and the first finger complete meta motion 5 and 7");
            None keeps ``end`` (see :meth:`StateActionGist.resolve`).
        end_time: the moment in the demonstration, s, if known.
        criteria: the criteria of the stage.
    """

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    end: float = Field(gt=0, le=1)
    checkpoint: str = ""
    anchor: MotionAnchor | tuple[MotionAnchor, ...] | None = None
    end_time: float | None = None
    criteria: tuple[Criterion, ...] = ()

    @field_validator("criteria")
    @classmethod
    def _known_signals(cls, criteria: tuple[Criterion, ...], info: ValidationInfo) -> tuple[Criterion, ...]:
        # Only when the loader says which signals exist (validation context ``signals``:
        # name -> kind); a script read on its own may name any signal of its recording.
        known = (info.context or {}).get("signals")
        if known is None:
            return criteria
        for k, c in enumerate(criteria):
            for name in c.signal_names:
                if name not in known:
                    close = difflib.get_close_matches(name, list(known), n=1)
                    hint = f"; did you mean {close[0]!r}?" if close else ""
                    raise ValueError(
                        f"criterion {k} ({c.kind}): signal {name!r} is unknown{hint} (known: {describe_signals(known)})"
                    )
                if known[name] not in c.reads:
                    raise ValueError(
                        f"criterion {k} ({c.kind}): signal {name!r} is a {known[name]} signal; "
                        f"a {c.kind} criterion reads {', '.join(c.reads)}"
                    )
        return criteria

    def anchored_end(self, action: ActionGist) -> float | None:
        """The moment the anchor names in ``action`` (the latest of several), or None.

        Raises:
            ValueError: an anchor names a motion the action gist lacks.
        """
        if self.anchor is None:
            return None
        anchors = self.anchor if isinstance(self.anchor, tuple) else (self.anchor,)
        return max(a.progress(action) for a in anchors)


class StateActionGist(BaseModel):
    """A state-action gist: the script of a manipulation (Fig. 4.1), by extraction or by hand.

    Attributes:
        name: the task's name.
        description: what the task is, and where its criteria come from.
        stages: the stages in time order (increasing ``end``).
        action: the paired action gist in :meth:`gist.action.ActionGist.to_dict` form, if any.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    description: str = ""
    stages: tuple[Stage, ...] = Field(min_length=1)
    action: dict[str, Any] | None = None

    @field_validator("stages")
    @classmethod
    def _increasing(cls, stages: tuple[Stage, ...]) -> tuple[Stage, ...]:
        for k in range(1, len(stages)):
            if not stages[k].end > stages[k - 1].end:
                raise ValueError(
                    f"stages[{k}].end: {stages[k].end!r} must be after stages[{k - 1}].end {stages[k - 1].end!r}"
                )
        return stages

    @field_validator("action")
    @classmethod
    def _plain(cls, action: dict[str, Any] | None) -> dict[str, Any] | None:
        # tuples and lists must compare equal after a trip through YAML or JSON
        return None if action is None else json.loads(json.dumps(action))

    @property
    def ends(self) -> np.ndarray:
        """The stages' checking moments, normalised."""
        return np.array([s.end for s in self.stages])

    def action_gist(self) -> ActionGist | None:
        """The paired :class:`~gist.action.ActionGist`, if the script carries one."""
        return None if self.action is None else ActionGist.from_dict(self.action)

    def resolve(self, action: ActionGist) -> StateActionGist:
        """Put the stages' anchors on ``action``'s timeline and pair the script with it.

        Stages without an anchor keep their ``end``. Interpretation: the checking moments are
        taken in the script's order, so an anchored moment that the gist places at or before
        the previous one (fingers that end a shared motion together, in another order than the
        script lists them) is checked one frame after it.

        Raises:
            ValueError: an anchor names a motion the action gist lacks, or the resolved ends are
                not increasing.
        """
        stages: list[Stage] = []
        previous = 0.0
        for s in self.stages:
            end = s.anchored_end(action)
            if end is not None:
                s = s.model_copy(update={"end": min(1.0, max(end, previous + 1 / action.n_frames))})
            stages.append(s)
            previous = s.end
        data = self.to_dict()
        data["stages"] = [s.model_dump(mode="json") for s in stages]
        return StateActionGist.model_validate({**data, "action": action.to_dict()})

    def to_dict(self) -> dict[str, Any]:
        """Plain data (YAML/JSON-ready), ``kind`` first in each criterion, defaults included."""
        data = self.model_dump(mode="json")
        for stage in data["stages"]:
            stage["criteria"] = [{"kind": c.pop("kind"), **c} for c in stage["criteria"]]
        return data

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> StateActionGist:
        """Inverse of :meth:`to_dict` (and the loader of hand-written task scripts).

        Raises:
            pydantic.ValidationError: a field is missing or bad (the error names its path).
        """
        return cls.model_validate(data)

    def to_yaml(self) -> str:
        """YAML text of :meth:`to_dict`."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, width=100)

    @classmethod
    def from_yaml(cls, text: str) -> StateActionGist:
        """Inverse of :meth:`to_yaml` (JSON text is YAML too)."""
        return cls.from_dict(yaml.safe_load(text))

    def to_json(self, indent: int | None = 2) -> str:
        """JSON text of :meth:`to_dict`."""
        return json.dumps(self.to_dict(), indent=indent)
