"""The sweep on Ray Tune (issue 9, section 6), as a smoke test: ``python -m
training.sweep`` runs 2 trials of a few thousand steps on an embedded Ray, each writing
the run directory of ``training.train`` and reporting its evaluations to Tune; the same
command with ``--resume`` restores the Tune experiment and retrains nothing; a finished
run directory is skipped by any sweep, one of another config is never overwritten, and an
interrupted one is trained again."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip(
    "ray.tune", reason="ray[tune] is not installed (pip install 'rmp-gym[sweep]' or '[test]')"
)

from training import sweep

pytestmark = pytest.mark.serial

REPO = Path(__file__).resolve().parent.parent
FILES = ("model.zip", "vecnormalize.npz", "config.yml", "summary.json", "curve.json")
TIMEOUT_S = 240  # a hung Ray start fails the test instead of CI


def _argv(runs: Path) -> list[str]:
    argv = ["--configs", "training/configs/ppo.yml", "--seeds", "0", "1", "--runs", str(runs)]
    argv += ["--timesteps", "2048", "--n-envs", "4", "--num-cpus", "2", "--no-verbose"]
    return [*argv, "--set", "eval_freq=1024", "--set", "n_eval_episodes=2"]


def _sweep(argv: list[str]) -> subprocess.CompletedProcess[str]:
    r = subprocess.run(
        [sys.executable, "-m", "training.sweep", *argv],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
    )
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    return r


@pytest.fixture(scope="module")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    runs = tmp_path_factory.mktemp("sweep") / "runs"
    return runs, _sweep(_argv(runs)).stdout


def test_two_trials_write_run_dirs_and_report_to_tune(swept: tuple[Path, str]) -> None:
    runs, out = swept
    for seed in (0, 1):
        run = runs / f"ppo_seed{seed}"
        for name in FILES:
            assert (run / name).is_file(), f"{run / name} missing"
        meta = yaml.safe_load((run / "config.yml").read_text())
        assert (meta["algo"], meta["seed"], meta["config"]["n_timesteps"]) == ("ppo", seed, 2048)
        assert json.loads((run / "summary.json").read_text())["timesteps"] == 2048
        # Tune got each evaluation (steps 1024 and 2048) and the final summary.
        results = runs / "_tune" / "sweep" / f"ppo_seed{seed}" / "result.json"
        reports = [json.loads(line) for line in results.read_text().splitlines()]
        assert [r["env_steps"] for r in reports] == [1024, 2048, 2048]
        assert [r["finished"] for r in reports] == [False, False, True]
        assert all(0.0 <= r["success"] <= 1.0 for r in reports)
        assert "trained" in out
    # training.seeds finds them as one method's seeds.
    from training.seeds import seed_runs

    assert sorted(seed_runs(runs)["ppo"]) == [0, 1]


def test_resume_restores_the_experiment_and_retrains_nothing(swept: tuple[Path, str]) -> None:
    runs, _ = swept
    stamps = {p: p.stat().st_mtime_ns for p in runs.glob("ppo_seed*/*") if p.is_file()}
    out = _sweep([*_argv(runs), "--resume"]).stdout
    assert "resuming the Tune experiment" in out
    assert "2 trials, 0 failed" in out
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    # Without --resume the experiment is not silently started again (refused before Ray
    # starts: in this process).
    with pytest.raises(SystemExit, match="--resume"):
        sweep.sweep(sweep.parser().parse_args(_argv(runs)))


def test_a_finished_run_dir_is_skipped_and_another_config_refused(
    swept: tuple[Path, str],
) -> None:
    runs, _ = swept
    args = sweep.parser().parse_args(_argv(runs))
    spec = sweep.trials(args)[0]
    stamp = (Path(spec["run_dir"]) / "model.zip").stat().st_mtime_ns
    reports: list[dict] = []
    final = sweep.execute(spec, reports.append)  # in this process: no Ray, and no training
    assert final["skipped"] and final["finished"] and final["env_steps"] == 2048
    assert [r["env_steps"] for r in reports] == [1024, 2048, 2048]
    assert (Path(spec["run_dir"]) / "model.zip").stat().st_mtime_ns == stamp
    other = sweep.trials(sweep.parser().parse_args([*_argv(runs), "--timesteps", "4096"]))[0]
    assert other["run_dir"] == spec["run_dir"]
    with pytest.raises(RuntimeError, match="another config"):
        sweep.execute(other, reports.append)
    assert (Path(spec["run_dir"]) / "model.zip").stat().st_mtime_ns == stamp


def test_an_interrupted_run_dir_is_trained_again(tmp_path: Path) -> None:
    args = sweep.parser().parse_args([*_argv(tmp_path / "runs"), "--seeds", "0"])
    [spec] = sweep.trials(args)
    run = Path(spec["run_dir"])
    run.mkdir(parents=True)
    (run / "config.yml").write_text("interrupted: true\n")  # training.train had begun
    (run / "model.zip").write_bytes(b"a stale checkpoint")
    reports: list[dict] = []
    final = sweep.execute(spec, reports.append)
    assert final["finished"] and not final["skipped"]
    assert [r["env_steps"] for r in reports] == [1024, 2048, 2048]
    assert yaml.safe_load((run / "config.yml").read_text())["algo"] == "ppo"
    assert (run / "model.zip").stat().st_size > 1000
    assert json.loads((run / "summary.json").read_text())["timesteps"] == 2048


def test_grid_points_and_method_names() -> None:
    assert sweep.grid_points([]) == [[]]
    pts = sweep.grid_points(["hyperparams.learning_rate=3e-4,5e-4", "n_envs=128,256"])
    assert len(pts) == 4 and pts[0] == ["hyperparams.learning_rate=3e-4", "n_envs=128"]
    name = sweep.method_name(Path("training/configs/ppo_fast.yml"), pts[3])
    assert name == "ppo_fast+learning_rate=5e-4+n_envs=256"
    from training.seeds import RUN_DIR

    m = RUN_DIR.match(f"{name}_seed3")
    assert m is not None and (m["method"], m["seed"]) == (name, "3")
    with pytest.raises(ValueError, match="KEY=V1"):
        sweep.grid_points(["n_envs"])
