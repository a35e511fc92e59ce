"""The vectorised BioTac model gives the per-sensor loop's values exactly: ``BiotacBank`` (all
fingertips at once) and ``BiotacModel.sample`` against the original scalar implementation, kept
here as the reference, on random seeds and random force sequences."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from backends.biotac import BiotacModel, BiotacValues, palm_words, rotation
from backends.biotac.model import BiotacBank
from backends.biotac.palm import pair_columns


def _count(x: float) -> int:
    return min(max(round(float(x)), 0), 4095)


def _reference_sample(model: BiotacModel, force: float) -> tuple[BiotacValues, tuple[int, int]]:
    """``BiotacModel.sample`` as it was before vectorising (one sensor, scalar Python)."""
    force = max(float(force), 0.0)
    rise = min(model.pdc_per_newton * force, model.pdc_saturation)
    burst = min(400.0 * abs(force - model._last_force), 1500.0)
    model._last_force = force
    n = model.electrode_rest.size
    noise = model.rng.standard_normal(n + 4)
    pac = model.pac_rest + 15.0 * noise[:2]
    if burst:
        pac += burst * np.where(noise[:2] >= 0, 1.0, -1.0)
    elec = model.electrode_rest + model.noise * noise[4:]
    elec[model._pressed] -= min(8.0 * rise / 1.2, 800.0)
    pac0, pac1 = _count(pac[0]), _count(pac[1])
    values = BiotacValues(
        pac=np.array((pac0, pac1)),
        pdc=_count(model.pdc_rest + rise + model.noise * noise[2]),
        tac=_count(model.tac_rest + model.noise * noise[3]),
        tdc=_count(model.tdc_rest),
        electrodes=np.clip(np.rint(elec), 0, 4095).astype(int),
    )
    return values, (pac0, pac1)


def _models(seed: int, k: int, electrodes: int) -> list[BiotacModel]:
    rng = np.random.default_rng(seed)
    return [BiotacModel(rng, electrodes) for _ in range(k)]


def _same(a: BiotacValues, b: BiotacValues) -> bool:
    return (
        np.array_equal(a.pac, b.pac)
        and (a.pdc, a.tac, a.tdc) == (b.pdc, b.tac, b.tdc)
        and np.array_equal(a.electrodes, b.electrodes)
    )


# Forces with repeats and zeros (no burst), steps (bursts), and saturation (> 20 N).
FORCES = st.lists(
    st.lists(st.one_of(st.just(0.0), st.floats(-5.0, 40.0, allow_nan=False)), min_size=5, max_size=5),
    min_size=1,
    max_size=30,
)


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), FORCES, st.sampled_from([19, 24]))
def test_bank_equals_the_per_sensor_loop(seed, forces, electrodes):
    reference, bank_models = _models(seed, 5, electrodes), _models(seed, 5, electrodes)
    bank = BiotacBank(bank_models)
    for row in forces:
        pac, channels = bank.sample(np.array(row))
        for i, (model, force) in enumerate(zip(reference, row)):
            values, pair_ = _reference_sample(model, force)
            assert tuple(pac[i]) == pair_
            assert (channels[i, 0], channels[i, 1], channels[i, 2]) == (values.pdc, values.tac, values.tdc)
            assert np.array_equal(channels[i, 3:], values.electrodes)
    # Both drew the same random numbers: the generators are in the same state afterwards.
    assert reference[0].rng.random() == bank_models[0].rng.random()


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.floats(-5.0, 40.0, allow_nan=False), min_size=1, max_size=30))
def test_model_sample_equals_the_scalar_implementation(seed, forces):
    (reference,), (model,) = _models(seed, 1, 19), _models(seed, 1, 19)
    for force in forces:
        want, want_pac = _reference_sample(reference, force)
        got, got_pac = model.sample(force)
        assert got_pac == want_pac and _same(got, want)


@pytest.mark.parametrize("electrodes", [19, 24])
def test_pair_columns_pick_what_palm_words_send(electrodes):
    rng = np.random.default_rng(3)
    channels = rng.integers(0, 4096, 3 + electrodes)
    values = BiotacValues(
        pac=np.array([0]),
        pdc=int(channels[0]),
        tac=int(channels[1]),
        tdc=int(channels[2]),
        electrodes=channels[3:],
    )
    for kind in (0, *rotation(electrodes)):
        words = palm_words(values, kind, (7, 8))
        valid, columns = pair_columns(kind, electrodes)
        others = [int(channels[c]) if c is not None else 0 for c in columns]
        assert (valid, others[0], others[1]) == (words.valid, words.other0, words.other1)


def test_bank_refuses_models_it_cannot_sample_together():
    with pytest.raises(ValueError, match="at least one"):
        BiotacBank([])
    with pytest.raises(ValueError, match="one random generator"):
        BiotacBank(_models(1, 1, 19) + _models(2, 1, 19))
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError, match="electrode count"):
        BiotacBank([BiotacModel(rng, 19), BiotacModel(rng, 24)])
