"""The README is one screen that keeps its promises: at most 200 lines, its two commands
exist, its quick-start code runs as written, every relative link resolves, and its headline
table is the benchmark's own numbers (``results/benchmark.csv``, rewritten by the main job),
so that a rerun that changes them fails here until the README follows."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
CONDITIONS = ("nominal", "saturation", "pushes", "mismatch", "noise")
#: The headline table's rows: the policy of each row of ``benchmark.csv``, by its label.
HEADLINE = {
    "`ppo_residual` (PPO over Theorem 1)": "ppo_residual",
    "`ppo_robust` (PPO)": "ppo_robust",
    "`ppo_fast` (PPO, nominal only)": "ppo_fast",
    "Theorem 1, paper's gains": "theorem1_paper",
    "Theorem 1, robust gains": "theorem1_robust",
    "LQR": "lqr",
    "MPPI over LQR (first 40 episodes)": "mppi",
}


def _text() -> str:
    return README.read_text(encoding="utf-8")


def headline_table() -> list[str]:
    """The headline table as the README must print it, from ``results/benchmark.csv``."""
    with (ROOT / "results" / "benchmark.csv").open() as f:
        rows = {(r["policy"], r["condition"]): r for r in csv.DictReader(f)}

    def cell(policy: str, condition: str) -> str:
        r = rows[policy, condition]
        lo, mid, hi = (100 * float(r[k]) for k in ("success_lo", "success", "success_hi"))
        return f"{mid:.1f} [{lo:.1f}, {hi:.1f}]"

    lines = ["| policy | " + " | ".join(CONDITIONS) + " |", "|---|" + "---|" * len(CONDITIONS)]
    for label, policy in HEADLINE.items():
        lines.append(f"| {label} | " + " | ".join(cell(policy, c) for c in CONDITIONS) + " |")
    return lines


def test_readme_is_one_screen() -> None:
    assert len(_text().splitlines()) <= 200


def test_headline_table_is_the_benchmarks() -> None:
    want = headline_table()
    lines = _text().splitlines()
    start = lines.index(want[0]) if want[0] in lines else -1
    got = lines[start : start + len(want)] if start >= 0 else []
    assert got == want, "the README's headline table should read:\n" + "\n".join(want)


def test_the_two_commands_are_there() -> None:
    text = _text()
    for command, path in (
        ("bash scripts/main_job.sh", "scripts/main_job.sh"),
        ("bash .ci/run", ".ci/run"),
    ):
        assert f"`{command}`" in text
        assert (ROOT / path).is_file()


def test_relative_links_resolve() -> None:
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", _text()):
        if "://" not in target:
            assert (ROOT / target).exists(), target


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_quick_start_runs_as_written() -> None:
    pytest.importorskip("torch")
    block = re.search(r"## Quick start\n\n```python\n(.*?)```", _text(), re.DOTALL)
    assert block
    scope: dict[str, object] = {}
    exec(block.group(1), scope)
    frame = scope["frame"]
    assert getattr(frame, "shape", None) == (480, 480, 3)
    venv = scope["venv"]
    assert venv.num_envs == 256  # type: ignore[attr-defined]
    venv.close()  # type: ignore[attr-defined]
    scope["env"].close()  # type: ignore[attr-defined]


def test_usage_page_ppo_snippet_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The usage page's SB3 recipe runs as written (one rollout instead of 4 M frames) and
    saves what ``training.benchmark --model ... --vecnormalize ...`` reads."""
    pytest.importorskip("stable_baselines3")
    page = (ROOT / "docs" / "usage.md").read_text(encoding="utf-8")
    code = next(b for b in re.findall(r"```python\n(.*?)```", page, re.DOTALL) if "PPO(" in b)
    assert "model.learn(4_000_000)" in code
    monkeypatch.chdir(tmp_path)
    exec(code.replace("model.learn(4_000_000)", "model.learn(1)"), {})
    from rmp_gym import artifacts

    assert artifacts.load_normalization(tmp_path / "ppo_rmp_vecnormalize.npz") is not None
    assert (tmp_path / "ppo_rmp.zip").stat().st_size > 0
