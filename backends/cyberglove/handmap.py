"""The glove-to-hand map: a 22 x 20 matrix from calibrated sensors to Shadow actuator targets.

File format (Shadow's ``GloveToHandMappings_generic`` in sr_cyberglove_config): whitespace-separated
numbers, 22 rows (glove sensors in the 22-order of CyberGlove guide App. C) x 20 columns (:data:`HAND_COLUMNS`);
``#`` lines and empty lines are skipped. Target ``j = sum_i calibrated_i * M[i][j]``.

One source of truth: the default map is **generated** from the rules of thesis §6.3.1 in
``configs/glove_to_hand/glove_to_shadow.yaml``, the same file the learner's parameter initialisation
reads (:func:`handio.learning.load_glove_map`), through the glove layout that names each
finger channel's sensor and sign (:meth:`GloveToHandMap.from_rules`): actuator ``a`` fed by
channel ``c`` of finger ``f`` gets ``M[sensor(f, c)][a] = rule sign x layout sign(f, c)``, so
a target moves as the learner's initial change does for the same raw change of a glove whose
calibration has a positive slope. The wrist, which the learner does not move, comes from the
file's ``wrist`` section. :meth:`GloveToHandMap.to_text` writes the generated matrix in
Shadow's format for sr_cyberglove; a lab's own Shadow-format ``.txt`` loads as it is.

The J0 columns are Shadow's coupled distal actuators (J1 + J2), which the hand spec exposes as
actuators directly, so no half/half split is needed.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from handio.config import config_path, load_yaml, read_text
from handio.errors import ConfigError
from handio.gloves import GloveLayout, load_glove_layout

if TYPE_CHECKING:
    from gist.params import BoundKind

HAND_COLUMNS: tuple[str, ...] = (
    "THJ1",
    "THJ2",
    "THJ3",
    "THJ4",
    "THJ5",
    "FFJ0",
    "FFJ3",
    "FFJ4",
    "MFJ0",
    "MFJ3",
    "MFJ4",
    "RFJ0",
    "RFJ3",
    "RFJ4",
    "LFJ0",
    "LFJ3",
    "LFJ4",
    "LFJ5",
    "WRJ1",
    "WRJ2",
)
"""The 20 columns, Shadow's order; every one is an actuator of ``shadow_e_*``."""

GLOVE_ROWS: tuple[str, ...] = tuple(load_glove_layout("cyberglove_22").sensors)
"""The 22 rows, the 22-sensor wire order (the CyberGlove III User and Programmer Guide, Appendix C)."""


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
                    raise ConfigError(f"{source}: line {lineno}: {token!r} is not a number") from None
            if rows and len(row) != len(rows[0]):
                raise ConfigError(f"{source}: line {lineno}: {len(row)} columns, earlier rows have {len(rows[0])}")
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
        return cls.parse(read_text(path, "glove-to-hand map"), str(path))

    @classmethod
    def from_rules(
        cls, data: Mapping[str, object], layout: GloveLayout | None = None, source: str = "<rules>"
    ) -> GloveToHandMap:
        """Generate the matrix from the §6.3.1 rules file's content (``glove_to_shadow.yaml``).

        Args:
            data: the parsed rules: ``fingers`` (as :class:`gist.params.GloveToRobotMap`
                reads it) and ``wrist`` (actuator -> ``{sensor: NAME, sign: +-1}``).
            layout: the glove layout naming each channel's sensor (default ``cyberglove_22``).
            source: where the rules came from, for messages.

        Raises:
            ConfigError: a bad rule, an actuator that is not a column, a channel the layout
                lacks, or a wrist sensor that is not a row.
        """
        from gist.params import GloveToRobotMap

        layout = layout or load_glove_layout("cyberglove_22")
        try:
            rules = GloveToRobotMap.from_dict(data)
        except ValueError as exc:
            raise ConfigError(f"{source}: {exc}") from exc
        m = np.zeros((len(GLOVE_ROWS), len(HAND_COLUMNS)))
        for finger, sources in rules.fingers.items():
            chans = layout.fingers.get(finger)  # type: ignore[call-overload]
            for src in sources:
                if src.actuator not in HAND_COLUMNS:
                    raise ConfigError(f"{source}: fingers.{finger}.{src.actuator} is not a map column")
                for c in src.channels:
                    chan = None if chans is None else getattr(chans, c)
                    if chan is None:
                        continue  # a channel this glove lacks reads 0 (18 sensors: no DIPs)
                    row = GLOVE_ROWS.index(chan.sensor)
                    m[row, HAND_COLUMNS.index(src.actuator)] += src.sign * chan.sign
        wrist = data.get("wrist", {}) if isinstance(data, Mapping) else {}
        if not isinstance(wrist, Mapping):
            raise ConfigError(f"{source}: wrist must be a mapping, got {wrist!r}")
        for actuator, entry in wrist.items():
            if actuator not in HAND_COLUMNS or not isinstance(entry, Mapping):
                raise ConfigError(f"{source}: wrist.{actuator}: {entry!r} is not a map column rule")
            sensor, sign = entry.get("sensor"), entry.get("sign", 1)
            if sensor not in GLOVE_ROWS or sign not in (1, -1):
                raise ConfigError(
                    f"{source}: wrist.{actuator}: sensor {sensor!r} / sign {sign!r}; expected a "
                    "22-order sensor name and +1 or -1"
                )
            m[GLOVE_ROWS.index(str(sensor)), HAND_COLUMNS.index(actuator)] += float(sign)
        return cls(m, source)

    def to_rules(self, template: Any = None, layout: GloveLayout | None = None) -> Any:
        """The learner's rules (:class:`gist.params.GloveToRobotMap`) read from this matrix.

        The inverse of :meth:`from_rules`, so that a lab's own Shadow-format matrix initialises
        the learner as it drives teleoperation. Per actuator of ``template`` (default the
        built-in rules, which also give the actuator order, ``counts_per_degree`` and the
        bound of a column with no entry): its channels are the finger's channels whose sensors
        have an entry, its sign that of entry x layout sign. The learner takes directions only
        (thesis §6.3.1: a good initial value is enough), so entry magnitudes are not kept, and
        entries from sensors that are not the finger's own channels are not read.

        Raises:
            ConfigError: a column whose channels disagree in sign.
        """
        from gist.params import ActuatorSource, GloveToRobotMap

        layout = layout or load_glove_layout("cyberglove_22")
        if template is None:
            template = GloveToRobotMap.from_dict(load_yaml(config_path("glove_to_hand", f"{DEFAULT_MAP}.yaml")))
        fingers = {}
        for finger, sources in template.fingers.items():
            chans = layout.fingers.get(finger)  # type: ignore[call-overload]
            out = []
            for src in sources:
                column = self.matrix[:, HAND_COLUMNS.index(src.actuator)]
                used = []
                for c in ("v1", "v2", "v3", "v4"):
                    chan = None if chans is None else getattr(chans, c)
                    if chan is not None and column[GLOVE_ROWS.index(chan.sensor)] != 0:
                        used.append((c, int(np.sign(column[GLOVE_ROWS.index(chan.sensor)])) * chan.sign))
                signs = {sign for _, sign in used}
                if len(signs) > 1:
                    raise ConfigError(
                        f"{self.source}: column {src.actuator}: channels {used} disagree in sign; "
                        "the learner adds a finger's channels with one sign"
                    )
                if used:
                    bound: BoundKind = "signed" if src.bound == "fixed" else src.bound
                    out.append(ActuatorSource(src.actuator, tuple(c for c, _ in used), signs.pop(), bound))
                else:
                    out.append(ActuatorSource(src.actuator, (), 1, "two_sided" if src.bound == "signed" else src.bound))
            fingers[finger] = tuple(out)
        return GloveToRobotMap(template.counts_per_degree, fingers)

    def to_text(self) -> str:
        """The matrix in Shadow's ``GloveToHandMappings`` text format, rows named in comments."""
        lines = [
            f"# Glove-to-hand map generated from {Path(self.source).name or 'rules'} (handio).",
            "# 22 rows = CyberGlove sensors (22-order); 20 columns = " + " ".join(HAND_COLUMNS),
            "",
        ]
        for name, row in zip(GLOVE_ROWS, self.matrix, strict=True):
            lines.append(f"# {name}")
            lines.append(" ".join(f"{v:4g}" for v in row))
        return "\n".join(lines) + "\n"

    def targets(self, calibrated: np.ndarray, sensor_names: tuple[str, ...] | list[str]) -> np.ndarray:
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

    def target_dict(self, calibrated: np.ndarray, sensor_names: tuple[str, ...] | list[str]) -> dict[str, float]:
        """One frame's targets as ``{actuator name: rad}``, ready for ``HandInterface.command``."""
        values = self.targets(np.asarray(calibrated).reshape(-1), sensor_names)
        return dict(zip(HAND_COLUMNS, (float(v) for v in values), strict=True))


DEFAULT_MAP = "glove_to_shadow"
"""The built-in rules (``configs/glove_to_hand/glove_to_shadow.yaml``), shared with the learner."""


def load_hand_map(name_or_path: str | Path = DEFAULT_MAP, layout: GloveLayout | None = None) -> GloveToHandMap:
    """Load a map: a Shadow-format matrix (``*.txt``) as it is, or rules generated into one.

    Args:
        name_or_path: a ``.txt`` matrix file, a ``.yaml`` rules file, or the name of built-in
            rules (``configs/glove_to_hand/NAME.yaml``, default the thesis's).
        layout: the glove layout for rules (default ``cyberglove_22``).

    Raises:
        ConfigError: no such file, or a malformed one.
    """
    text = str(name_or_path)
    if text.endswith(".txt"):
        return GloveToHandMap.load(text)
    if text.endswith((".yaml", ".yml")):
        path = config_path(text)
    else:
        path = config_path("glove_to_hand", f"{text}.yaml")
    return GloveToHandMap.from_rules(load_yaml(path), layout, str(path))
