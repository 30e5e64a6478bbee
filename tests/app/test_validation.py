"""The validation records of a report: options, hold rates, and the protocol they name."""

from __future__ import annotations

import argparse

import pytest

from graspqp.app import cli
from graspqp.app.validation import ValidationOptions, validation_options, validation_summary
from graspqp.physics import PRESETS, PoseNoise


def _trial(converged: bool, closure: bool) -> dict:
    return {"converged": converged, "final": {"closure": {"is_force_closure": closure}}}


def _record(success: bool, probability: float | None = None) -> dict:
    return {"success": success, "success_probability": probability}


def test_hold_rates_overall_among_converged_and_among_force_closure() -> None:
    trials = [_trial(True, True), _trial(True, False), _trial(False, True), _trial(False, False)]
    records = [_record(True, 0.5), _record(False, 0.0), _record(False, 1.0), _record(True, 0.5)]
    summary = validation_summary(trials, records, 1.5)
    assert (summary["validated"], summary["held"], summary["hold_rate"]) == (4, 2, 0.5)
    assert (summary["converged"], summary["held_converged"], summary["hold_rate_converged"]) == (2, 1, 0.5)
    assert (summary["force_closure"], summary["held_force_closure"], summary["hold_rate_force_closure"]) == (2, 1, 0.5)
    assert summary["mean_success_probability"] == 0.5 and summary["wall_time"] == 1.5
    none = validation_summary([_trial(False, False)], [_record(True)], 0.0)
    assert none["hold_rate_converged"] is None and none["hold_rate_force_closure"] is None
    assert none["mean_success_probability"] is None


def test_options_name_the_preset_its_mass_and_the_noise() -> None:
    assert ValidationOptions().protocol() is PRESETS["graspqp"]
    heavier = ValidationOptions("dexgraspbench", mass=0.5).protocol()
    assert heavier.mass == 0.5 and heavier.max_drift_absolute == PRESETS["dexgraspbench"].max_drift_absolute
    args = argparse.Namespace(preset="graspqp", mass=None, noise_samples=3, noise_mm=1.5, noise_deg=4.0, seed=7)
    assert validation_options(args).noise == PoseNoise(samples=3, translation=0.0015, rotation=4.0, seed=7)
    refine = argparse.Namespace(preset="graspqp", mass=None)  # refine --validate: no noise options
    assert validation_options(refine).noise is None


def test_the_parser_spells_the_physics_presets_and_noise_defaults() -> None:
    assert cli.PRESET_NAMES == tuple(PRESETS)
    defaults = PoseNoise()
    assert (cli.DEFAULT_NOISE_MM, cli.DEFAULT_NOISE_DEG) == pytest.approx((defaults.translation * 1000, defaults.rotation))
