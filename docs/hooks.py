"""MkDocs hooks: generate the environment pages and bring in rmp_core's rustdoc.

- One page per registered rmp_gym environment id (``scripts/env_docs.py``): its
  description, spaces and the reference of every configuration field, read from the Rust
  sources and the core's defaults at build time, so the page cannot drift from the code.
- ``architecture.md``: the repository's ``ARCHITECTURE.md``, one source for both.
- ``rustdoc/``: the output of ``cargo doc --no-deps -p rmp_core`` (run here if
  ``target/doc/rmp_core`` is missing), so that the Rust API page can link to it.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import env_docs  # noqa: E402


def on_config(config: Any) -> Any:
    pages = [{env_id: env_docs.page_name(env_id)} for env_id in env_docs.env_ids()]
    for entry in config["nav"]:
        if isinstance(entry, dict) and "Environments" in entry:
            entry["Environments"] = pages
    return config


def on_files(files: Files, config: Any) -> Files:
    src = env_docs.parse_rust()
    for env_id in env_docs.env_ids():
        page = env_docs.env_page(env_id, src)
        files.append(File.generated(config, env_docs.page_name(env_id), content=page))
    arch = (ROOT / "ARCHITECTURE.md").read_text(encoding="utf-8")
    files.append(File.generated(config, "architecture.md", content=arch))
    doc = ROOT / "target" / "doc"
    if not (doc / "rmp_core" / "index.html").exists():
        subprocess.run(["cargo", "doc", "--no-deps", "-p", "rmp_core"], cwd=ROOT, check=True)
    for path in sorted(doc.rglob("*")):
        if path.is_file() and not path.name.startswith(".") and path.suffix not in (".lock", ".md"):
            uri = "rustdoc/" + path.relative_to(doc).as_posix()
            files.append(File.generated(config, uri, abs_src_path=str(path)))
    return files
