"""The ``cyberglove://`` URL options with their bounds, and the CyberGlove III's record rates."""

from __future__ import annotations

from pydantic import Field

from handio.registry import URLOptions

III_RATES = {round(30 * fm / div, 3): (fm, div) for fm in range(1, 5) for div in range(1, 10)}
"""CyberGlove III record rates, Hz -> (multiplier, USB divider): 30 fps x multiplier / divider."""


class CyberGloveOptions(URLOptions):
    """``cyberglove://PORT?...`` options with their bounds (the constructor's numbers meet them too)."""

    port: str | None = Field(default=None, min_length=1, description="serial port (default: the URL's target)")
    mode: str = Field(default="ii", description="ii or iii (any case)")
    sensors: int | None = Field(default=None, ge=0, le=22, description="18 or 22; 0 or absent: ask the glove")
    poll: bool = False
    timestamp: bool = False
    status: bool = False
    rate: float | None = Field(default=None, ge=1.0, le=1000.0, description="records per second")
    fps: int = Field(default=30, ge=1, le=120, description="III time-code frame rate")
    baud: int = Field(default=115200, ge=300, le=4_000_000, description="bit/s")
    layout: str | None = Field(default=None, min_length=1)
    reconnect: int = Field(default=3, ge=0, le=1000, description="attempts")
    reconnect_interval: float = Field(default=0.5, ge=0.0, le=60.0, description="s")
    init_timeout: float = Field(default=1.0, ge=1e-3, le=60.0, description="s")
    configure: bool = True
