"""The docs site as built (``mkdocs build --strict``, here without rustdoc): the env
pages' header gives the spaces in a table (no numpy repr breaking into ordered lists),
no rustdoc intra-doc link or reST ``::`` is left on any page, every public module of the
package has its API page, and the site builds without cargo (a stub for rustdoc)."""

from __future__ import annotations

import importlib.util
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

import rmp_gym
from scripts import env_docs

ROOT = Path(__file__).resolve().parents[1]

if importlib.util.find_spec("mkdocs") is None:
    pytest.skip("mkdocs is not installed (the docs extra)", allow_module_level=True)


def _hooks() -> ModuleType:
    spec = importlib.util.spec_from_file_location("rmp_docs_hooks", ROOT / "docs" / "hooks.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "RMP_DOCS_RUSTDOC": "skip", "NO_MKDOCS_2_WARNING": "1"}
    run = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "rustdoc skipped (RMP_DOCS_RUSTDOC=skip)" in run.stderr
    return out


def _pages(site: Path) -> dict[str, str]:
    return {str(p.relative_to(site)): p.read_text() for p in site.rglob("index.html")}


def _header(html: str) -> str:
    """An env page's header block: from its title to its first section."""
    start = html.index("<h1")
    return html[start : html.index("<h2", start)]


@pytest.mark.parametrize("env_id", env_docs.env_ids())
def test_env_page_header_gives_the_spaces_in_a_table(site: Path, env_id: str) -> None:
    html = (site / env_docs.page_name(env_id).removesuffix(".md") / "index.html").read_text()
    head = _header(html)
    assert "<ol>" not in head and "<li>" not in head
    # No backtick outside code: every code span was closed.
    assert "`" not in re.sub(r"<code>.*?</code>", "", head, flags=re.DOTALL)
    rows = re.findall(r"<tr>(.*?)</tr>", head, re.DOTALL)
    cells = [
        [re.sub(r"<[^>]+>", "", c).strip() for c in re.findall(r"<t[dh]>(.*?)</t[dh]>", r)]
        for r in rows
    ]
    assert cells[0] == ["space", "kind", "shape", "dtype", "bounds"]
    env = __import__("gymnasium").make(env_id)
    want = {"Action space": env.action_space, "Observation space": env.observation_space}
    for name, space in want.items():
        (row,) = [c for c in cells if c[0] == name]
        assert row[1:4] == ["Box", str(tuple(space.shape)), str(space.dtype)]
    (act,) = [c for c in cells if c[0] == "Action space"]
    assert act[4] == "[-1, 1] each"
    (obs,) = [c for c in cells if c[0] == "Observation space"]
    lo, hi = env.observation_space.low.min(), env.observation_space.high.max()
    assert f"[{env_docs._num(float(lo))}, {env_docs._num(float(hi))}]" in obs[4]


def test_no_rustdoc_link_or_rest_marker_is_left(site: Path) -> None:
    pages = _pages(site)
    for name, html in pages.items():
        if name.startswith("rustdoc"):
            continue
        assert not re.findall(r"\[<code>[^<]*</code>\]", html), name
        assert "::</p>" not in html, name
    balance = pages["envs/rmpbalance-v0/index.html"]
    assert "bounds::MAX_DT" not in balance and "bounds::MAX_SUBSTEPS" not in balance
    dt_row = re.search(r"<td><code>dt</code></td>(.*?)</tr>", balance, re.DOTALL)
    assert dt_row and "in [1e−06, 1]" in dt_row.group(1)
    sub_row = re.search(r"<td><code>substeps</code></td>(.*?)</tr>", balance, re.DOTALL)
    assert sub_row and f"in [1, {rmp_gym._rmp_gym.MAX_SUBSTEPS}]" in sub_row.group(1)
    # The package docstring's "registers RMPBalance-v0 and RMPSwingUp-v0::" reads ":".
    assert "<code>RMPSwingUp-v0</code>:</p>" in pages["api/index.html"]


def test_links_resolve_to_paths_and_names() -> None:
    fields = env_docs.config_fields()
    resolve = env_docs.resolve_links
    assert resolve("([`EnvConfig::success`]: tilt)", fields) == "(`success`: tilt)"
    assert resolve("[`TiltSampling::Sphere`]", fields) == '`"sphere"`'
    assert resolve("[`EnvConfig::obs_noise_std`]", fields) == "`obs_noise_std`"
    assert resolve("[`StartDistribution::max_tilt_deg`]", fields) == "`start.max_tilt_deg`"
    assert resolve("[`crate::env::expert_actions`]", fields) == "`expert_actions`"
    assert resolve("a [link](x.md) and [`EnvConfig`]", fields) == "a [link](x.md) and `EnvConfig`"
    assert env_docs.leftover_links("see [`NoSuchThing`]") == ["[`NoSuchThing`]"]


def test_an_unresolved_link_fails_the_build(monkeypatch: pytest.MonkeyPatch) -> None:
    from rmp_gym.envs import rmp_balance

    monkeypatch.setattr(rmp_balance, "__doc__", (rmp_balance.__doc__ or "") + " [`NoSuchThing`]")
    with pytest.raises(ValueError, match="NoSuchThing"):
        env_docs.env_page("RMPBalance-v0")
    hooks = _hooks()
    page: Any = type("P", (), {"file": type("F", (), {"src_uri": "x.md"})()})()
    with pytest.raises(Exception, match="unresolved rustdoc links"):
        hooks.on_page_content("<p>at most [<code>bounds::MAX_DT</code>]</p>", page, None, None)
    assert hooks.on_page_content("<p>Example::</p>", page, None, None) == "<p>Example:</p>"
    assert hooks.on_page_content("<p>Example ::</p>", page, None, None) == "<p>Example</p>"


def public_modules() -> list[str]:
    """The package's public modules as Python sees them (not as the hook reads them)."""
    return sorted(
        m.name for m in pkgutil.iter_modules(rmp_gym.__path__) if not m.name.startswith("_")
    )


def test_every_public_module_has_its_api_page(site: Path) -> None:
    modules = public_modules()
    assert {"policies", "humanoid", "artifacts"} <= set(modules)
    pages = sorted(p.parent.name for p in (site / "api").glob("*/index.html"))
    assert pages == modules
    for m in modules:
        html = (site / "api" / m / "index.html").read_text()
        ids = set(re.findall(r'id="(rmp_gym\.[\w.]+)"', html))
        assert any(i == f"rmp_gym.{m}" or i.startswith(f"rmp_gym.{m}.") for i in ids), m
    policies_page = (site / "api" / "policies" / "index.html").read_text()
    for name in ("load", "make_env", "ShippedPolicy"):
        assert f'id="rmp_gym.policies.{name}"' in policies_page, name


def test_site_builds_without_cargo(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """No cargo on the PATH and no rustdoc built: the site skips it, saying why, and the
    Rust API page's link lands on a stub."""
    hooks = _hooks()
    monkeypatch.delenv("RMP_DOCS_RUSTDOC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # an empty folder: no cargo
    assert "cargo is not on the PATH" in hooks.rustdoc_skipped(False)
    assert hooks.rustdoc_skipped(True) == ""  # a built target/doc is used as it is
    monkeypatch.setenv("RMP_DOCS_RUSTDOC", "skip")
    assert hooks.rustdoc_skipped(True) == "RMP_DOCS_RUSTDOC=skip"


def test_stub_is_linked_from_the_rust_page(site: Path) -> None:
    stub = site / "rustdoc" / "rmp_core" / "index.html"
    assert "cargo doc --no-deps -p rmp_core" in stub.read_text()
    assert 'href="../rustdoc/rmp_core/"' in (site / "rust" / "index.html").read_text()


def test_results_pages_show_the_files_of_results(site: Path) -> None:
    """The results pages link and show ``results/`` as on GitHub (``../results/x`` from
    ``docs/``): every image they show is in the site, and ``results/README.md`` and each
    table of ``results/`` are pages of the site."""
    for page in ("benchmark", "training", "performance", "humanoid", "tasks"):
        html = (site / page / "index.html").read_text()
        images = re.findall(r'<img[^>]*src="([^"]+)"', html)
        assert images or page in ("training", "tasks"), page
        for src in images:
            assert (site / page / src).resolve().is_file(), (page, src)
    tables = sorted(p.relative_to(ROOT / "results") for p in (ROOT / "results").rglob("*.md"))
    for table in tables:
        built = site / "results" / table.with_suffix("") / "index.html"
        if table.name == "README.md":
            built = site / "results" / table.parent / "index.html"
        assert built.is_file(), table
