"""The benchmark's conditions now ship with the package: :mod:`rmp_gym.conditions` is
their one source (this module re-exports it for ``python -m training.benchmark``)."""

from rmp_gym.conditions import CONDITIONS, SWINGUP_CONDITIONS, push_envelope_condition

__all__ = ["CONDITIONS", "SWINGUP_CONDITIONS", "push_envelope_condition"]
