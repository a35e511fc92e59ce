"""The glove-to-hand map: a 22 x 20 matrix from calibrated sensors to Shadow actuator targets.

File format (Shadow's ``GloveToHandMappings``, PROTOCOLS.md §A7): whitespace-separated
numbers, 22 rows (glove sensors in the 22-order of §A6) x 20 columns (:data:`HAND_COLUMNS`);
``#`` lines and empty lines are skipped. Target ``j = sum_i calibrated_i * M[i][j]``.

The default, ``configs/gloves/maps/thesis_default.txt``, writes the rules of thesis §6.3.1
(THESIS_GUIDE §4.2) as a matrix; its header says how each rule became entries. The J0
columns are Shadow's coupled distal actuators (J1 + J2), which the hand spec exposes as
actuators directly, so no half/half split is needed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from handio.config import config_path
from handio.errors import ConfigError
from handio.gloves import load_glove_layout

HAND_COLUMNS: tuple[str, ...] = (
    "THJ1", "THJ2", "THJ3", "THJ4", "THJ5",
    "FFJ0", "FFJ3", "FFJ4", "MFJ0", "MFJ3", "MFJ4", "RFJ0", "RFJ3", "RFJ4",
    "LFJ0", "LFJ3", "LFJ4", "LFJ5", "WRJ1", "WRJ2",
)  # fmt: skip
"""The 20 columns, Shadow's order; every one is an actuator of ``shadow_e_*``."""

GLOVE_ROWS: tuple[str, ...] = tuple(load_glove_layout("cyberglove_22").sensors)
"""The 22 rows, the 22-sensor wire order of PROTOCOLS.md §A6."""


class GloveToHandMap:
    """A linear map from calibrated glove angles (rad) to actuator targets (rad).

    Args:
        matrix: 22 x 20, rows :data:`GLOVE_ROWS`, columns :data:`HAND_COLUMNS`.
        source: where it came from, for messages.

    Raises:
        ConfigError: not 22 x 20, or not finite.
    """

    def __init__(self, matrix: np.ndarray, source: str = "") -> None:
        m = np.asarray(matrix, dtype=float)
        if m.shape != (len(GLOVE_ROWS), len(HAND_COLUMNS)):
            raise ConfigError(f"{source}: glove-to-hand matrix is {m.shape}, expected (22, 20)")
        if not np.all(np.isfinite(m)):
            raise ConfigError(f"{source}: glove-to-hand matrix has non-finite entries")
        self.matrix = m
        self.source = source

    @classmethod
    def parse(cls, text: str, source: str = "<text>") -> GloveToHandMap:
        """Parse the text format.

        Raises:
            ConfigError: a non-number (line and token named), rows of unequal length, or
                not 22 x 20.
        """
        rows: list[list[float]] = []
        for lineno, line in enumerate(text.splitlines(), 1):
            stripped = line.strip()
            if not stripped or stripped.startswith("#"):
                continue
            row = []
            for token in stripped.split():
                try:
                    row.append(float(token))
                except ValueError:
                    raise ConfigError(
                        f"{source}: line {lineno}: {token!r} is not a number"
                    ) from None
            if rows and len(row) != len(rows[0]):
                raise ConfigError(
                    f"{source}: line {lineno}: {len(row)} columns, earlier rows have {len(rows[0])}"
                )
            rows.append(row)
        if not rows:
            raise ConfigError(f"{source}: no matrix rows")
        return cls(np.array(rows), source)

    @classmethod
    def load(cls, path: str | Path) -> GloveToHandMap:
        """Read a matrix file.

        Raises:
            ConfigError: missing or malformed file.
        """
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ConfigError(f"glove-to-hand map {str(path)!r} does not exist") from None
        return cls.parse(text, str(path))

    def targets(
        self, calibrated: np.ndarray, sensor_names: tuple[str, ...] | list[str]
    ) -> np.ndarray:
        """Actuator targets, rad, in :data:`HAND_COLUMNS` order.

        Args:
            calibrated: angles, rad, shape (..., sensors) in ``sensor_names`` order. Sensors
                of the 22-order that a glove lacks (the DIPs of an 18-sensor glove) count 0.
            sensor_names: the column names.

        Raises:
            ConfigError: a sensor name that is not a row of the map.
        """
        x = np.asarray(calibrated, dtype=float)
        rows = []
        for name in sensor_names:
            if name not in GLOVE_ROWS:
                raise ConfigError(f"sensor {name!r} is not a row of the glove-to-hand map")
            rows.append(GLOVE_ROWS.index(name))
        return x @ self.matrix[rows]

    def target_dict(
        self, calibrated: np.ndarray, sensor_names: tuple[str, ...] | list[str]
    ) -> dict[str, float]:
        """One frame's targets as ``{actuator name: rad}``, ready for ``HandInterface.command``."""
        values = self.targets(np.asarray(calibrated).reshape(-1), sensor_names)
        return dict(zip(HAND_COLUMNS, (float(v) for v in values), strict=True))


def load_hand_map(name_or_path: str | Path = "thesis_default") -> GloveToHandMap:
    """Load a map by built-in name (``configs/gloves/maps/NAME.txt``) or path.

    Raises:
        ConfigError: no such file, or a malformed one.
    """
    text = str(name_or_path)
    if text.endswith(".txt") and Path(text).exists():
        return GloveToHandMap.load(text)
    stem = text if text.endswith(".txt") else f"{text}.txt"
    return GloveToHandMap.load(config_path("gloves", "maps", stem))
