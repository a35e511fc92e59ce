"""Data-glove sensor layouts: wire order, anatomical names and the per-finger channel map.

A layout file (``configs/gloves/*.yaml``, or a user's own file) says three things:

* ``sensors``: the sensor names in the order the glove sends them (CyberGlove III guide, App. C;
  the names are Shadow's ``G_...`` names so the serial driver and the calibration files agree);
* ``raw_bits``: 8 for the classic 8-bit records (values 1..255), 12 for a CyberGlove III
  16-bit stream (values 1..4094);
* ``fingers``: for each finger (TH, FF, MF, RF, LF) the four channels of thesis §3.3.1,
  ``v1`` distal-intermediate, ``v2`` proximal-intermediate, ``v3`` abduction (thumb: rotation),
  ``v4`` metacarpal-proximal (thumb: abduction, sign flipped), each a sensor name and a sign.
  A channel the glove lacks (the DIPs of an 18-sensor glove) is ``null`` and reads as zero.

The model is frozen and forbids unknown keys, so a typo fails with the field's path.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from gist.fingers import FINGERS, FingerName
from handio.config import config_path, load_model


class Channel(BaseModel):
    """One glove sensor feeding one thesis channel ``v_k``, with the sign that aligns it."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    sensor: str = Field(description="sensor name, one of the layout's `sensors`")
    sign: Literal[1, -1] = Field(1, description="+1 keeps the raw direction, -1 flips it")


class FingerChannels(BaseModel):
    """The four channels of one finger (thesis §3.3.1); ``None`` = sensor absent, reads 0."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    v1: Channel | None = Field(description="distal-intermediate (DIP; thumb IP)")
    v2: Channel = Field(description="proximal-intermediate (PIP; thumb MCP), decides open/close")
    v3: Channel | None = Field(description="abduction (thumb: rotation)")
    v4: Channel | None = Field(description="metacarpal-proximal (MCP; thumb: abduction, flipped)")


class GloveLayout(BaseModel):
    """A data-glove's sensor order and its map onto the thesis channels v1..v4 per finger."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    raw_bits: Literal[8, 12] = Field(description="8: values 1..255; 12: CyberGlove III 1..4094")
    sensors: tuple[str, ...] = Field(min_length=1, description="sensor names in wire order")
    # At least one finger: a layout without any reads every recording as an empty gist.
    fingers: dict[FingerName, FingerChannels] = Field(
        min_length=1, description="finger -> its channels; at least one finger"
    )

    @model_validator(mode="after")
    def _check_references(self) -> GloveLayout:
        seen: set[str] = set()
        for i, name in enumerate(self.sensors):
            if not name.strip():
                raise ValueError(f"sensors[{i}]: empty sensor name")
            if name in seen:
                raise ValueError(f"sensors[{i}]: duplicate sensor name {name!r}")
            seen.add(name)
        for finger, chans in self.fingers.items():
            for key in ("v1", "v2", "v3", "v4"):
                chan = getattr(chans, key)
                if chan is not None and chan.sensor not in seen:
                    raise ValueError(
                        f"fingers.{finger}.{key}.sensor: {chan.sensor!r} is not one of the "
                        f"layout's sensors {list(self.sensors)}"
                    )
        return self

    @property
    def raw_max(self) -> int:
        """Largest valid raw value (255 for 8 bits, 4094 for a CyberGlove III; 0 is never sent)."""
        return 255 if self.raw_bits == 8 else 4094

    def channel_map(self) -> dict[str, tuple[tuple[int, int] | None, ...]]:
        """The layout as ``gist.action`` wants it: finger -> 4 x (sensor index, sign) or None."""
        index = {name: i for i, name in enumerate(self.sensors)}
        out: dict[str, tuple[tuple[int, int] | None, ...]] = {}
        for finger in FINGERS:
            chans = self.fingers.get(finger)  # type: ignore[call-overload]
            if chans is None:
                continue
            out[finger] = tuple(
                None if c is None else (index[c.sensor], c.sign) for c in (chans.v1, chans.v2, chans.v3, chans.v4)
            )
        return out


def load_glove_layout(name_or_path: str | Path) -> GloveLayout:
    """Load a glove layout by built-in name (``cyberglove_22``) or by file path.

    Args:
        name_or_path: a built-in layout name (without ``.yaml``), a file under
            ``configs/gloves/`` of ``HANDIO_CONFIG_DIR``, or the path of a user's own file.

    Raises:
        ConfigError: no such layout, not YAML, or a field has a bad value (the message names
            the file, the field path and the value).
    """
    text = str(name_or_path)
    candidate = Path(text)
    if candidate.suffix in (".yaml", ".yml") and (candidate.is_absolute() or candidate.exists()):
        path = config_path(text)
    else:
        stem = text if text.endswith((".yaml", ".yml")) else f"{text}.yaml"
        path = config_path("gloves", stem)
    return load_model(GloveLayout, path)
