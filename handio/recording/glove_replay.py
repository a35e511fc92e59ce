"""What a glove emulator replays, by name or file: the caller's half of the emulator.

:class:`backends.cyberglove.frames.FrameSource` holds frames; a backend imports only the handio
core, so the sources that need more (a recording file read through
:mod:`handio.recording.glove_files`, a synthetic demonstration of :mod:`gist.synth`, the
calibration poses of :mod:`handio.teleop.calibrate`) are built here, above it, and handed to
:class:`~backends.cyberglove.emulator.GloveEmulator` by the CLI or a test.
"""

from __future__ import annotations

from backends.cyberglove.frames import FrameSource
from handio.errors import ConfigError
from handio.gloves import load_glove_layout
from handio.recording.glove_files import load_glove_recording

_LAYOUTS = ("cyberglove_22", "cyberglove_18", "cyberglove3_22")


def load_frame_source(spec: str) -> FrameSource:
    """A source by name: ``ramp``, ``synth:SCENARIO[:SEED]``, ``poses[:SEED[:DEAD,...]]`` or a
    recording path.

    ``poses`` is the calibration sequence of ``handio calibrate`` at its default timing and
    100 Hz, with gains and offsets drawn from SEED and the named sensors dead. A recording is
    read with :func:`handio.recording.glove_files.load_glove_recording` using the 22-sensor
    layout, or the 18-sensor one (or the CyberGlove III's) where that one fits the file.

    Raises:
        ConfigError: a bad recording file.
        ValueError: an unknown synthetic scenario.
    """
    if spec == "ramp":
        return FrameSource.ramp()
    if spec == "poses" or spec.startswith("poses:"):
        from handio.teleop.calibrate import emulated_poses

        parts = spec.split(":")
        seed = int(parts[1]) if len(parts) > 1 and parts[1] else 0
        dead = tuple(n for n in parts[2].split(",") if n) if len(parts) > 2 else ()
        return emulated_poses(seed=seed, dead=dead).source
    if spec.startswith("synth:"):
        from gist.synth import generate

        parts = spec.split(":")
        seed = int(parts[2]) if len(parts) > 2 else 0
        demo = generate(parts[1], seed=seed)[0]
        return FrameSource.from_counts(demo.raw, demo.sensor_names, demo.raw_bits, spec)
    last: ConfigError | None = None
    for layout_name in _LAYOUTS:
        layout = load_glove_layout(layout_name)
        try:
            rec = load_glove_recording(spec, layout)
        except ConfigError as exc:
            last = exc
            continue
        return FrameSource.from_counts(rec.raw, rec.sensor_names, layout.raw_bits, spec)
    assert last is not None
    raise last
