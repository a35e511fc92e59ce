"""A BioTac signal model for emulators: resting values plus the response to a contact force.

Magnitudes follow PROTOCOLS Part 2 B4 and C2 (resting PDC ~2600, PAC centred ~2040 with noise
~15, electrodes ~1900-3200 each with its own baseline; a press raises PDC and lowers the
electrodes nearest the contact, with a PAC burst on make and break). The force-to-count gains
are the project's choice, not measurements: ``pdc_per_newton`` counts per N, saturating at
``pdc_saturation`` counts above rest.
"""

from __future__ import annotations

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
        force = max(float(force), 0.0)
        rise = min(self.pdc_per_newton * force, self.pdc_saturation)
        burst = min(400.0 * abs(force - self._last_force), 1500.0)
        self._last_force = force
        n = self.electrode_rest.size
        noise = self.rng.standard_normal(n + 4)
        pac = self.pac_rest + 15.0 * noise[:2]
        if burst:
            pac += burst * np.where(noise[:2] >= 0, 1.0, -1.0)
        elec = self.electrode_rest + self.noise * noise[4:]
        elec[self._pressed] -= min(8.0 * rise / 1.2, 800.0)
        pac0, pac1 = _count(pac[0]), _count(pac[1])
        values = BiotacValues(
            pac=np.array((pac0, pac1)),
            pdc=_count(self.pdc_rest + rise + self.noise * noise[2]),
            tac=_count(self.tac_rest + self.noise * noise[3]),
            tdc=_count(self.tdc_rest),
            electrodes=np.clip(np.rint(elec), 0, 4095).astype(int),
        )
        return values, (pac0, pac1)


def _count(x: float) -> int:
    return min(max(round(float(x)), 0), 4095)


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
