"""``rmp_gym.evaluation``: the benchmark's episodes and metrics as a library. ``evaluate``
gives the rows the benchmark writes (``results/benchmark.csv``), refuses bad input by
name, and counts its episodes for a progress bar."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Any

import pytest

import rmp_gym
from rmp_gym import evaluation
from rmp_gym.conditions import CONDITIONS, SWINGUP_CONDITIONS

ROOT = Path(__file__).resolve().parents[1]


def _benchmark_row(policy: str, condition: str) -> dict[str, str]:
    with (ROOT / "results" / "benchmark.csv").open() as f:
        for r in csv.DictReader(f):
            if r["policy"] == policy and r["condition"] == condition:
                return r
    raise KeyError((policy, condition))


def test_rows_are_run_episodes_summarized() -> None:
    pols: dict[str, Any] = {"theorem1": rmp_gym.Theorem1Policy, "zero": evaluation.ZeroPolicy()}
    table = evaluation.evaluate(pols, conditions=["nominal", "pushes"], episodes=12, seed=5)
    assert [(r["condition"], r["policy"]) for r in table] == [
        ("nominal", "theorem1"),
        ("nominal", "zero"),
        ("pushes", "theorem1"),
        ("pushes", "zero"),
    ]
    for r in table:
        _, overrides, paper = CONDITIONS[r["condition"]]
        ep, _ = evaluation.run_episodes(pols[r["policy"]], overrides, 12, 5, paper)
        want = evaluation.summarize(r["policy"], r["condition"], ep)
        assert r.keys() == want.keys()
        for k, v in want.items():
            assert r[k] == v or (isinstance(v, float) and math.isnan(v) and math.isnan(r[k])), k
    assert table.row("zero", "pushes")["success"] == 0.0
    assert table.markdown() == evaluation.markdown(table)


def test_the_docstring_example_is_the_benchmarks_row(tmp_path: Path) -> None:
    """The module's example, a shipped policy under noise on 200 episodes, gives the
    success that ``results/benchmark.csv`` records for it; and ``to_csv`` writes the
    benchmark's columns."""
    pytest.importorskip("stable_baselines3")
    from rmp_gym import policies

    table = evaluation.evaluate(
        {"mine": policies.load("ppo_fast")}, "RMPBalance-v0", conditions=["noise"], episodes=200
    )
    want = _benchmark_row("ppo_fast", "noise")
    assert table.row("mine", "noise")["success"] == float(want["success"])
    assert f"{table.row('mine', 'noise')['success']:.2f}" in evaluation.__doc__  # type: ignore[operator]
    table.to_csv(tmp_path / "t.csv")
    with (tmp_path / "t.csv").open() as f:
        assert next(csv.reader(f)) == list(want)


def test_a_single_policy_is_named_by_its_type_and_the_swingup_has_its_conditions() -> None:
    table = evaluation.evaluate(
        rmp_gym.Theorem1Policy, "RMPSwingUp-v0", conditions=["swingup_nominal"], episodes=4
    )
    assert [r["policy"] for r in table] == ["Theorem1Policy"]
    assert evaluation.conditions_of("RMPSwingUp-v0") is SWINGUP_CONDITIONS
    assert evaluation.conditions_of("RMPBalance-v0") is CONDITIONS
    assert not set(SWINGUP_CONDITIONS) & set(CONDITIONS)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"env_id": "CartPole-v1"}, "env_id"),
        ({"conditions": ["swingup_nominal"]}, "conditions"),
        ({"conditions": ["nope"]}, "conditions"),
        ({"episodes": 0}, "episodes"),
        ({"episodes": 2.5}, "episodes"),
        ({"episodes": True}, "episodes"),
        ({"episodes": 2**30}, "episodes"),
        ({"threads": 0}, "threads"),
        ({"seed": -1}, "seed"),
        ({"seed": "0"}, "seed"),
    ],
)
def test_bad_input_names_its_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ValueError, match=rf"^{field}: "):
        evaluation.evaluate(evaluation.ZeroPolicy(), **kwargs)


def test_progress_counts_every_episode() -> None:
    counts: list[int] = []
    evaluation.evaluate(
        evaluation.ZeroPolicy(),
        conditions=["nominal", "noise"],
        episodes=7,
        progress=counts.append,
    )
    assert sum(counts) == 14
