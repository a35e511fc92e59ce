"""A BioTac signal model for emulators: resting values plus the response to a contact force.

Magnitudes follow SynTouch's BioTac SP Product Manual and real BioTac logs (resting PDC ~2600,
PAC centred ~2040 with noise ~15, electrodes ~1900-3200 each with its own baseline; a press raises PDC and lowers the
electrodes nearest the contact, with a PAC burst on make and break). The force-to-count gains
are the project's choice, not measurements: ``pdc_per_newton`` counts per N, saturating at
``pdc_saturation`` counts above rest.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from backends.biotac.spi import PAC, PDC, TAC, TDC, BiotacValues, encode_word, odd_parity_ok


class BiotacModel:
    """One simulated BioTac.

    Args:
        rng: random source (seed it for reproducible tests).
        electrodes: 19 or 24.
        pdc_per_newton: PDC counts per newton of normal force.
        pdc_saturation: the largest PDC rise, counts.
        noise: standard deviation of PDC/electrode noise, counts.
    """

    def __init__(
        self,
        rng: np.random.Generator,
        electrodes: int = 19,
        *,
        pdc_per_newton: float = 60.0,
        pdc_saturation: float = 1200.0,
        noise: float = 1.5,
    ) -> None:
        self.rng = rng
        self.pdc_rest = float(rng.uniform(2580, 2700))
        self.pac_rest = float(rng.uniform(2020, 2060))
        self.tdc_rest = float(rng.uniform(2560, 3110))
        self.tac_rest = float(rng.uniform(2000, 2150))
        self.electrode_rest = rng.uniform(1900, 3200, size=electrodes)
        # The electrodes a fingertip press thins the fluid over: a fixed handful per sensor.
        self._pressed = rng.choice(electrodes, size=5, replace=False)
        self.pdc_per_newton = pdc_per_newton
        self.pdc_saturation = pdc_saturation
        self.noise = noise
        self._last_force = 0.0

    def sample(self, force: float) -> tuple[BiotacValues, tuple[int, int]]:
        """Values for a normal force (N) now, and the two PAC samples of this instant."""
        pac, channels = BiotacBank([self]).sample(np.array([force], dtype=float))
        values = BiotacValues(
            pac=pac[0].copy(),
            pdc=int(channels[0, 0]),
            tac=int(channels[0, 1]),
            tdc=int(channels[0, 2]),
            electrodes=channels[0, 3:].copy(),
        )
        return values, (int(pac[0, 0]), int(pac[0, 1]))


class BiotacBank:
    """Several :class:`BiotacModel` sampled together with array operations (one emulator cycle
    for every fingertip in a handful of numpy calls instead of a Python loop per tip).

    It draws the same random numbers in the same order as sampling the models one by one (one
    ``standard_normal`` block, row per model, fills exactly as the per-model draws would), so
    its outputs are the per-model outputs, value for value. The models must share one random
    generator (as the emulators build them) and one electrode count.

    Args:
        models: the sensors, in sampling order.

    Raises:
        ValueError: no models, models on different generators, or mixed electrode counts.
    """

    def __init__(self, models: Sequence[BiotacModel]) -> None:
        if not models:
            raise ValueError("BiotacBank needs at least one model")
        if any(m.rng is not models[0].rng for m in models):
            raise ValueError("BiotacBank: the models must share one random generator")
        n = models[0].electrode_rest.size
        if any(m.electrode_rest.size != n for m in models):
            raise ValueError("BiotacBank: the models must have the same electrode count")
        self.models = tuple(models)
        self.rng = models[0].rng
        self.electrodes = n
        self._pdc_rest = np.array([m.pdc_rest for m in models])
        self._pac_rest = np.array([m.pac_rest for m in models])[:, None]
        self._tdc_rest = np.array([m.tdc_rest for m in models])
        self._tac_rest = np.array([m.tac_rest for m in models])
        self._electrode_rest = np.stack([m.electrode_rest for m in models])
        self._pressed = np.zeros((len(models), n), dtype=bool)
        for i, m in enumerate(models):
            self._pressed[i, m._pressed] = True
        self._gain = np.array([m.pdc_per_newton for m in models])
        self._saturation = np.array([m.pdc_saturation for m in models])
        self._noise = np.array([m.noise for m in models])[:, None]

    def sample(self, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every sensor's values for its normal force now.

        Args:
            forces: normal force per model, N, shape (k,).

        Returns:
            ``pac``: the two PAC samples of this instant, int counts, shape (k, 2); and
            ``channels``: PDC, TAC, TDC then the electrodes, int counts, shape (k, 3 + n).
        """
        force = np.maximum(np.asarray(forces, dtype=float), 0.0)
        rise = np.minimum(self._gain * force, self._saturation)
        last = np.array([m._last_force for m in self.models])
        burst = np.minimum(400.0 * np.abs(force - last), 1500.0)[:, None]
        for m, f in zip(self.models, force.tolist()):
            m._last_force = f
        noise = self.rng.standard_normal((len(self.models), self.electrodes + 4))
        # Adding a zero burst leaves the value bit for bit as the unconditional code had it.
        pac = self._pac_rest + 15.0 * noise[:, :2] + burst * np.where(noise[:, :2] >= 0, 1.0, -1.0)
        elec = self._electrode_rest + self._noise * noise[:, 4:]
        elec -= np.where(self._pressed, np.minimum(8.0 * rise / 1.2, 800.0)[:, None], 0.0)
        slow = np.empty((len(self.models), 3 + self.electrodes))
        slow[:, 0] = self._pdc_rest + rise + self._noise[:, 0] * noise[:, 2]
        slow[:, 1] = self._tac_rest + self._noise[:, 0] * noise[:, 3]
        slow[:, 2] = self._tdc_rest
        slow[:, 3:] = elec
        # np.rint rounds half to even, as Python's round() does.
        channels = np.clip(np.rint(slow), 0, 4095).astype(int)
        return np.clip(np.rint(pac), 0, 4095).astype(int), channels


class EmulatedSpi:
    """A :class:`~backends.biotac.spi.SpiTransport` answering like BioTacs on an SPI adapter.

    Each transfer decodes the command byte (a parity failure answers the parity error word
    0xA545, an unknown channel 0xA558, as the firmware does) and answers every sensor's current
    value of that channel from its :class:`BiotacModel`.

    Args:
        n_sensors: BioTacs on the select lines.
        seed: random seed of the models and the faults.
        electrodes: 19 or 24.
        flip_rate: probability that one bit of an answer is flipped (a parity failure).
        dead: indices of sensors that answer 0xFFFF (absent or unpowered).
    """

    def __init__(
        self,
        n_sensors: int = 5,
        seed: int = 0,
        electrodes: int = 19,
        *,
        flip_rate: float = 0.0,
        dead: tuple[int, ...] = (),
    ) -> None:
        self.rng = np.random.default_rng(seed)
        self.models = [BiotacModel(self.rng, electrodes) for _ in range(n_sensors)]
        self.forces = [0.0] * n_sensors
        self.flip_rate = flip_rate
        self.dead = set(dead)
        self.electrodes = electrodes

    @property
    def n_sensors(self) -> int:
        """BioTacs on the select lines."""
        return len(self.models)

    def transfer(self, command: bytes) -> list[bytes]:
        """Answer one 2-byte sampling command from every sensor."""
        cmd = command[0]
        if not odd_parity_ok(cmd):
            return [b"\xa5\x45"] * self.n_sensors
        channel = (cmd & 0x7F) >> 1
        answers = []
        for i, (model, force) in enumerate(zip(self.models, self.forces)):
            if i in self.dead:
                answers.append(b"\xff\xff")
                continue
            values, pac = model.sample(force)
            if channel == PAC:
                value = pac[0]
            elif channel in (PDC, TAC, TDC):
                value = {PDC: values.pdc, TAC: values.tac, TDC: values.tdc}[channel]
            elif 17 <= channel < 17 + self.electrodes:
                value = int(values.electrodes[channel - 17])
            else:
                answers.append(b"\xa5\x58")
                continue
            word = bytearray(encode_word(value))
            if self.flip_rate and self.rng.random() < self.flip_rate:
                bit = int(self.rng.integers(16))
                word[bit // 8] ^= 1 << (bit % 8)
            answers.append(bytes(word))
        return answers
