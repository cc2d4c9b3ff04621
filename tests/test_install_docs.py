"""The installs people do: the ``render`` and ``zoo`` extras hold what saving frames and
videos and rl-baselines3-zoo need, the install page says how (the zoo command the same
as the zoo module's and the hyperparameter file's), and the CPU-only PyTorch install is
documented (it cannot run here: these machines reach only PyPI)."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
INSTALL = ROOT / "docs" / "install.md"
CPU_INDEX = "https://download.pytorch.org/whl/cpu"


def extras() -> dict[str, list[str]]:
    if sys.version_info < (3, 11):
        pytest.skip("tomllib is Python 3.11's")
    import tomllib

    data = tomllib.loads((ROOT / "pyproject.toml").read_text())
    return dict(data["project"]["optional-dependencies"])


def names(requirements: list[str]) -> set[str]:
    return {
        re.split(r"[<>=\[ ;]", r, maxsplit=1)[0].lower().replace("-", "_") for r in requirements
    }


def test_render_and_zoo_extras() -> None:
    got = extras()
    assert names(got["render"]) >= {"pillow", "moviepy"}
    assert names(got["zoo"]) >= {"rl_zoo3", "stable_baselines3"}
    # What the test extra (this venv) installs for them imports.
    for module in ("PIL", "moviepy", "rl_zoo3"):
        assert importlib.util.find_spec(module) is not None, module


def _zoo_command(text: str) -> str:
    m = re.search(r"python -m rl_zoo3\.train [^\n\\]*(?:\\{1,2}\n\s*[^\n]+)?", text)
    assert m, "no rl_zoo3 command"
    return " ".join(m.group(0).replace("\\", " ").split())


def test_install_page_documents_the_zoo_command() -> None:
    page = INSTALL.read_text()
    assert '".[zoo]"' in page and '".[render]"' in page
    command = _zoo_command(page)
    assert command == (
        "python -m rl_zoo3.train --algo ppo --env RMPBalance-v0 --gym-packages rmp_gym "
        "--conf-file training/hyperparams/ppo.yml"
    )
    # One command everywhere it is written.
    assert _zoo_command((ROOT / "rmp_gym/python/rmp_gym/zoo.py").read_text()) == command
    comment = (ROOT / "training/hyperparams/ppo.yml").read_text()
    assert _zoo_command(re.sub(r"^#\s?", "", comment, flags=re.MULTILINE)) == command
    assert (ROOT / "training/hyperparams/ppo.yml").is_file()


def test_cpu_torch_install_is_documented_as_untested() -> None:
    for path in (INSTALL, ROOT / "README.md"):
        text = path.read_text()
        assert f"pip install torch --index-url {CPU_INDEX}" in text, path
        assert "untested" in text, path
    # setup.sh stays on the registry's wheel.
    assert CPU_INDEX not in (ROOT / "scripts" / "setup.sh").read_text()


@pytest.mark.skipif(importlib.util.find_spec("moviepy") is None, reason="needs moviepy")
def test_install_page_video_snippet_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The page's RecordVideo example, run as written, records an episode's video."""
    page = INSTALL.read_text()
    section = page.split("## Saving frames and videos", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.DOTALL)
    assert code
    monkeypatch.chdir(tmp_path)
    scope: dict[str, object] = {}
    exec(code.group(1), scope)
    env = scope["env"]
    env.reset(seed=0)  # type: ignore[attr-defined]
    for _ in range(5):
        env.step(env.action_space.sample())  # type: ignore[attr-defined]
    env.close()  # type: ignore[attr-defined]
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 0
