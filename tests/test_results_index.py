"""``results/README.md`` indexes every file of ``results/``: each tracked file has its row,
each row names a file that is there, and the script of each row's command names the file
it is said to write (or the command writes it with ``--out``). A result that no script
writes, or one that nothing lists, fails here."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "results"
INDEX = RESULTS / "README.md"
ROW = re.compile(r"^\| `(?P<file>[^`]+)` \| (?P<what>[^|]+) \| (?P<by>.+) \|$")
COMMAND = re.compile(r"`python -m (?P<module>[\w.]+)(?P<args>[^`]*)`")


def _rows() -> dict[str, str]:
    rows = {}
    for line in INDEX.read_text(encoding="utf-8").splitlines():
        m = ROW.match(line)
        if m:
            assert m["file"] not in rows, f"{m['file']} is listed twice"
            rows[m["file"]] = m["by"]
    return rows


def _tracked() -> set[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "results"], cwd=ROOT, capture_output=True, text=True, check=True
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout")
    return {str(Path(p).relative_to("results")) for p in out.split()} - {"README.md"}


def test_every_result_file_is_listed_and_every_row_exists() -> None:
    rows, tracked = _rows(), _tracked()
    assert sorted(tracked - set(rows)) == [], "files in results/ that the index does not list"
    assert sorted(set(rows) - tracked) == [], "rows of the index that name no file"


def test_each_row_names_the_command_whose_script_writes_it() -> None:
    for name, by in _rows().items():
        commands = list(COMMAND.finditer(by))
        assert commands, f"{name}: no `python -m ...` command"
        module = commands[0]["module"]
        script = ROOT / (module.replace(".", "/") + ".py")
        assert script.is_file(), f"{name}: {module} is no script of this repository"
        written = Path(name).name in script.read_text(encoding="utf-8")
        assert written or f"--out results/{name}" in commands[0]["args"], (
            f"{name}: {script.relative_to(ROOT)} does not name it"
        )
