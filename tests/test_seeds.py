"""training.seeds: the statistics over seeds computed from a scores file (IQM with
bootstrap intervals, probability of improvement, performance profile, the median seed),
on scores made here whose answers are known."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("rliable")

from training import seeds

CONDS = ["nominal", "noise"]


def _scores(learned: list[list[float]], baseline: list[list[float]]) -> dict:
    def runs(rows: list[list[float]]) -> dict:
        return {
            str(k): {c: {"success": v, "return": v} for c, v in zip(CONDS, row, strict=True)}
            for k, row in enumerate(rows)
        }

    return {
        "conditions": CONDS,
        "episodes": 10,
        "command": "test",
        "methods": {
            "ppo_x": {"kind": "learned", "runs": runs(learned)},
            seeds.BASELINE: {"kind": "controller", "runs": runs(baseline)},
            "theorem1_robust": {"kind": "controller", "runs": runs(learned)},
        },
    }


def test_report_from_scores(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(seeds, "RESULTS", tmp_path)
    monkeypatch.setattr(seeds, "SCORES", tmp_path / "scores.json")
    # ppo_x: better than the baseline in every run on nominal, worse on noise.
    learned = [[1.0, 0.1], [0.9, 0.2], [0.95, 0.0], [1.0, 0.1], [0.8, 0.3]]
    baseline = [[0.5, 0.9], [0.6, 0.8], [0.5, 0.9], [0.4, 1.0], [0.5, 0.9]]
    (tmp_path / "scores.json").write_text(json.dumps(_scores(learned, baseline)))
    text = seeds.report(reps=200)
    # IQM of the 10 values of ppo_x: the mean of the middle 5 of the sorted values.
    vals = np.sort(np.array(learned).ravel())
    iqm = vals[2:8].mean() if len(vals) % 4 else vals[len(vals) // 4 : -len(vals) // 4].mean()
    from rliable import metrics

    assert abs(metrics.aggregate_iqm(np.array(learned)) - iqm) < 0.05
    assert f"{100 * metrics.aggregate_iqm(np.array(learned)):.1f} %" in text
    # Probability of improvement: 1 on nominal (every run beats every run), 0 on noise.
    row = next(line for line in text.splitlines() if line.startswith("| ppo_x | 1.00"))
    assert "| 0.00 [" in row
    # And over the second baseline, equal to ppo_x run for run: ½ in both conditions.
    over_robust = text.split("over theorem1_robust")[1]
    row = next(line for line in over_robust.splitlines() if line.startswith("| ppo_x |"))
    assert [c.split(" [")[0] for c in row.split(" | ")[1:]] == ["0.50", "0.50"]
    assert (tmp_path / "performance_profile.png").stat().st_size > 1000
    # The median seed by mean success: seed means 0.55, 0.55, 0.475, 0.55, 0.55 → a 0.55.
    med = seeds.median_seed(_scores(learned, baseline), "ppo_x")
    assert np.mean(learned[med]) == pytest.approx(0.55)
    assert f"seed {med} (median, shipped)" in text


def test_median_seed_is_not_the_best() -> None:
    learned = [[0.1, 0.1], [0.9, 0.9], [0.5, 0.5]]
    assert seeds.median_seed(_scores(learned, learned), "ppo_x") == 2


def test_report_is_repeatable(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The main job rebuilds the tables from the kept scores: the bootstrap intervals must
    come out the same whatever NumPy's global generator did before (rliable draws from it,
    not from the ``random_state`` it is given)."""
    monkeypatch.setattr(seeds, "RESULTS", tmp_path)
    monkeypatch.setattr(seeds, "SCORES", tmp_path / "scores.json")
    learned = [[1.0, 0.1], [0.9, 0.2], [0.95, 0.0], [1.0, 0.1], [0.8, 0.3]]
    baseline = [[0.5, 0.9], [0.6, 0.8], [0.5, 0.9], [0.4, 1.0], [0.5, 0.9]]
    (tmp_path / "scores.json").write_text(json.dumps(_scores(learned, baseline)))
    np.random.seed(1)  # noqa: NPY002
    first = seeds.report(reps=200)
    np.random.seed(2)  # noqa: NPY002
    assert seeds.report(reps=200) == first


def test_evaluate_keeps_earlier_learned_methods(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``evaluate --keep`` keeps the learned methods of the scores file that ``--runs``
    does not hold, with the command that evaluated them; evaluates the controllers anew
    (an old one is dropped); and refuses a file of other episodes."""
    from rmp_gym.conditions import CONDITIONS

    monkeypatch.setattr(seeds, "RESULTS", tmp_path)
    monkeypatch.setattr(seeds, "SCORES", tmp_path / "scores.json")
    conds = list(CONDITIONS)
    one = {c: {"success": 0.5, "return": 0.5} for c in conds}
    earlier: dict[str, Any] = {
        "conditions": conds,
        "episodes": 2,
        "command": "python -m training.seeds evaluate --runs old",
        "methods": {
            "ppo_x": {"kind": "learned", "runs": {"0": one}},
            "ppo_y": {"kind": "learned", "command": "an older one", "runs": {"0": one}},
            "theorem1_old": {"kind": "controller", "runs": {"0": one}},
        },
    }
    (tmp_path / "scores.json").write_text(json.dumps(earlier))
    argv = ["evaluate", "--runs", str(tmp_path / "none"), "--episodes", "2", "--blocks", "1"]
    seeds.main([*argv, "--keep"])
    scores = json.loads((tmp_path / "scores.json").read_text())
    assert scores["command"] == "python -m training.seeds evaluate " + " ".join(
        [*argv[1:], "--keep"]
    )
    assert scores["methods"]["ppo_x"]["runs"] == earlier["methods"]["ppo_x"]["runs"]
    assert scores["methods"]["ppo_x"]["command"] == earlier["command"]
    assert scores["methods"]["ppo_y"]["command"] == "an older one"  # carried forward
    assert "theorem1_old" not in scores["methods"]
    assert set(scores["methods"]["theorem1_robust"]["runs"]["0"]) == set(conds)
    text = (tmp_path / "seeds.md").read_text()
    assert "ppo_x kept from `python -m training.seeds evaluate --runs old`" in text
    assert "ppo_y kept from `an older one`" in text
    # Other episodes: refused, and the file is unchanged.
    before = (tmp_path / "scores.json").read_text()
    for other in (["--episodes", "3"], ["--seed", "1"]):
        with pytest.raises(ValueError, match="--keep"):
            seeds.main([*argv, "--keep", *other])
    bad = {**json.loads(before), "conditions": conds[:-1]}
    (tmp_path / "scores.json").write_text(json.dumps(bad))
    with pytest.raises(ValueError, match="--keep"):
        seeds.main([*argv, "--keep"])


def test_profile_legend_names_each_methods_own_line() -> None:
    """Each legend entry of the performance profile is its method's line: the artist
    whose data is that method's profile, in that method's colour from the one map every
    plot shares; every method is in the legend; the y label lies inside the figure."""
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt
    from rliable import library as rly

    from training.common import METHOD_COLORS, method_colors

    rng = np.random.default_rng(0)
    # Seven methods with distinct profiles, two of them not in the shared map.
    names = ["ppo_robust", "sac", "ppo_residual", "ppo_fast", "theorem1_paper", "new_a", "new_b"]
    success = {m: np.clip(rng.uniform(0.1 * i, 1.0, (5, 4)), 0, 1) for i, m in enumerate(names)}
    success["sac"] = np.zeros((5, 4))
    fig = seeds.profile_figure(success, reps=50)
    try:
        ax = fig.axes[0]
        legend = ax.get_legend()
        labels = [t.get_text() for t in legend.get_texts()]
        assert labels == names
        taus = np.linspace(0.0, 1.0, 41)
        profiles, _ = rly.create_performance_profile(success, taus, reps=50)
        colors = method_colors(names)
        assert len(set(colors.values())) == len(names)
        for handle, label in zip(legend.legend_handles, labels, strict=True):
            line = next(ln for ln in ax.lines if ln.get_label() == label)
            assert mcolors.same_color(handle.get_color(), line.get_color()), label
            np.testing.assert_array_equal(line.get_ydata(), profiles[label])
            assert mcolors.same_color(line.get_color(), colors[label]), label
            if label in METHOD_COLORS:
                assert mcolors.same_color(line.get_color(), METHOD_COLORS[label]), label
        fig.canvas.draw()
        box = ax.yaxis.label.get_window_extent(fig.canvas.get_renderer())  # type: ignore[attr-defined]
        assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1
        assert fig.bbox.y0 <= box.y0 and box.y1 <= fig.bbox.y1
    finally:
        plt.close(fig)


def test_every_plot_takes_a_methods_colour_from_one_map(tmp_path: Path) -> None:
    """The envelope and the time plots colour a method as the profile does."""
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    from training import benchmark
    from training.common import METHOD_COLORS

    seen: list[tuple[str, Any]] = []
    real_savefig = plt.Figure.savefig

    def grab(fig: Any, *args: Any, **kwargs: Any) -> None:
        for ax in fig.axes:
            seen.extend((ln.get_label(), ln.get_color()) for ln in ax.lines)
        real_savefig(fig, *args, **kwargs)

    rows = [
        {"policy": p, "magnitude": m, "success": 0.5, "success_lo": 0.4, "success_hi": 0.6}
        for p in ("theorem1_tuned", "ppo_residual")
        for m in (1.0, 2.0)
    ]
    steps = 3
    rec = {
        "states": np.tile(rmp_physics_state(), (steps, 1, 1)),
        "inputs": np.zeros((steps, 1, 7)),
        "t": np.arange(steps) * 0.02,
    }
    cfg = __import__("rmp_gym").EnvConfig().to_dict()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(plt.Figure, "savefig", grab)
        benchmark.envelope_plot(rows, tmp_path / "e.png")
        benchmark.time_plots({"sac": rec, "theorem1_paper": rec}, cfg, tmp_path / "t.png")
    labelled = [(n, c) for n, c in seen if not n.startswith("_")]
    assert {n for n, _ in labelled} == {"theorem1_tuned", "ppo_residual", "sac", "theorem1_paper"}
    for name, color in labelled:
        assert mcolors.same_color(color, METHOD_COLORS[name]), name


def rmp_physics_state() -> np.ndarray:
    from rmp_gym import physics

    return physics.paper_initial_state().to_array().reshape(1, -1)
