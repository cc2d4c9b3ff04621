"""ARCHITECTURE.md's layer table is the code's: every module of ``rmp_core/src`` and of the
Python package is in it, and no core module's code uses a layer listed below its own."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "rmp_core" / "src"
PACKAGE = ROOT / "rmp_gym" / "python" / "rmp_gym"


def _rows() -> list[tuple[str, str, str]]:
    """The layer table's rows: (layer, where, what it holds)."""
    text = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    table = text[text.index("| layer | where |") : text.index("The core has no Python")]
    out = []
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        if len(cells) >= 3:
            out.append((cells[0], cells[1], " | ".join(cells[2:])))
    return out


def _core_layers() -> dict[str, int]:
    """Each core module (a top-level file or folder of ``rmp_core/src``): its layer's row."""
    layers: dict[str, int] = {}
    for i, (_, where, _) in enumerate(_rows()):
        if "rmp_core/src" not in where:
            continue
        for name in re.findall(r"([a-z_]+)(?:\.rs|/)`?", where.replace("rmp_core/src/", "")):
            if (CORE / f"{name}.rs").exists() or (CORE / name).is_dir():
                layers[name] = i
    return layers


def test_every_core_module_has_its_layer() -> None:
    modules = {p.stem for p in CORE.glob("*.rs")} | {p.name for p in CORE.iterdir() if p.is_dir()}
    assert sorted(modules - {"lib"} - set(_core_layers())) == []


def test_no_core_module_uses_a_layer_below_its_own() -> None:
    layers = _core_layers()
    wrong = []
    for path in CORE.rglob("*.rs"):
        top = path.relative_to(CORE).parts[0].removesuffix(".rs")
        if top not in layers:
            continue
        code = path.read_text(encoding="utf-8").split("#[cfg(test)]")[0]
        code = "\n".join(line for line in code.splitlines() if not line.lstrip().startswith("//"))
        for used in set(re.findall(r"crate::([a-z_]+)", code)):
            if used in layers and layers[used] > layers[top]:
                wrong.append(f"{path.relative_to(CORE)} uses {used}")
    assert wrong == []


def test_every_python_module_is_named() -> None:
    (row,) = [where + what for name, where, what in _rows() if name == "Python package"]
    modules = [p.name for p in PACKAGE.glob("*.py")]
    modules += [f"{p.parent.name}/" for p in PACKAGE.glob("*/__init__.py")]
    assert sorted(m for m in modules if f"`{m}`" not in row) == []
