"""Generate the reference page of every registered rmp_gym environment.

Each page has the environment's own description (its module docstring), its spaces, and a
table of every configuration field: its meaning, unit, kind, bound and allowed values
from the core's spec (``rmp_gym.EnvConfig.fields()``, the ``FIELDS`` tables of
``rmp_core::fields``), and its default from the task's preset. Nothing is retyped and no
Rust is parsed, so the page follows the code: the docs build (``mkdocs build``, through
``docs/hooks.py``) regenerates it every time.

Usage::

    python scripts/env_docs.py --out site_envs/    # writes one Markdown page per env

``tests/test_env_docs.py`` checks each bound of the spec against the validator (a value
past it must be rejected, naming the field).
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import re
import textwrap
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]

Field = dict[str, Any]
"""One entry of ``EnvConfig.fields()``: ``path``, ``kind``, ``shape``, ``unit``, ``bound``,
``rule``, ``choices``, ``doc``, ``default``."""


def config_fields() -> list[Field]:
    """The core's spec of every ``EnvConfig`` field, a section's fields after it."""
    from rmp_gym import EnvConfig

    return list(EnvConfig.fields())


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def unit_of(field: Field) -> str:
    """The unit a field states, ``°`` for degrees, ``—`` for a count, ratio or flag."""
    unit = field["unit"]
    return "°" if unit == "deg" else (unit or "—")


def _num(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, float) and x.is_integer() and abs(x) < 1e15:
        return str(int(x))
    return repr(x) if isinstance(x, float) else str(x)


def format_value(v: Any) -> str:
    """A default as a person writes it: scalars, ``[a, b, c]``, ``diag(…)`` or rows."""
    if isinstance(v, list) and v and isinstance(v[0], list):
        n = len(v)
        if all(v[i][j] == 0 for i in range(n) for j in range(n) if i != j):
            d = [v[i][i] for i in range(n)]
            if all(x == d[0] for x in d):
                return f"{_num(d[0])} I" if d[0] != 1 else "I"
            return "diag(" + ", ".join(_num(x) for x in d) + ")"
        return "[" + ", ".join("[" + ", ".join(_num(x) for x in row) + "]" for row in v) + "]"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    if isinstance(v, str):
        return f'"{v}"'
    return _num(v)


def _value(x: float) -> str:
    return "∞" if x == math.inf else ("−∞" if x == -math.inf else _num(x).replace("-", "−"))


def describe(field: Field) -> str:
    """A field's bound as a short phrase (``> 0``, ``in [0, 180]``, ``a rotation``), and
    its rule across fields if it has one (``at most 89 while terminate_on_fall holds``)."""
    bound = _bound_text(field)
    rule = field.get("rule") or ""
    if not rule:
        return bound
    return rule if bound == "—" else f"{bound}; {rule}"


def _bound_text(field: Field) -> str:
    b = field["bound"]
    each = "each component " if field["kind"] == "vector" else ""
    kind = b["kind"]
    if kind == "range":
        lo, hi = _value(b["min"]), _value(b["max"])
        return f"{each}≥ {lo}" if b["max"] == math.inf else f"{each}in [{lo}, {hi}]"
    if kind == "positive":
        return f"{each}> 0" if b["max"] == math.inf else f"{each}in (0, {_value(b['max'])}]"
    if kind == "count":
        return f"in [{b['min']}, {b['max']}]"
    if kind == "finite":
        return f"{each}finite"
    if kind in ("spd", "spd_or_zero"):
        s = "symmetric positive definite, entries at most 10⁹ in size"
        return "zero, or " + s if kind == "spd_or_zero" else s
    if kind == "rotation":
        return "a rotation"
    return "—"


def _get(d: dict[str, Any], path: str) -> Any:
    for part in path.split("."):
        d = d[part]
    return d


def _type_text(field: Field) -> str:
    if field["kind"] == "choice":
        return "one of " + ", ".join(f'`"{c["name"]}"`' for c in field["choices"])
    return {
        "float": "float",
        "int": "int ≥ 0 (u32)",
        "bool": "bool",
        "matrix": "3×3 floats (rows)",
    }.get(field["kind"]) or ("[min, max]" if field["shape"] == (2,) else "3 floats")


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n\n", " ").replace("\n", " ")


def _link_notes(s: str) -> str:
    """The Rust docs cite the paper notes as ``NOTES.md``; on the site they are the
    Errata page (the env pages sit in ``envs/``)."""
    return s.replace("NOTES.md", "[errata](../errata.md)")


_INTRA_LINK = re.compile(r"\[`?((?:[A-Za-z_]\w*::)*[A-Za-z_]\w*(?:\(\))?)`?\](?![(\[])")


def _resolve_link(target: str, fields: list[Field]) -> str:
    """What a rustdoc intra-doc link to ``target`` reads as on the page: a config field's
    path (``[`EnvConfig::obs_noise_std`]``), a choice's name (``[`Phi::Linear`]``), or
    the item's own name in code."""
    parts = target.removesuffix("()").split("::")
    name = parts[-1]
    paths = [f["path"] for f in fields]
    if name in paths:
        return f"`{name}`"
    leaves = [p for p in paths if p.rsplit(".", 1)[-1] == name]
    if len(leaves) == 1:
        return f"`{leaves[0]}`"
    choices = {c["name"] for f in fields for c in f["choices"]}
    if name[:1].isupper() and _snake(name) in choices:
        return f'`"{_snake(name)}"`'
    return f"`{name}`"


def resolve_links(text: str, fields: list[Field]) -> str:
    """Rustdoc's intra-doc links as the page reads them (see :func:`_resolve_link`)."""
    return _INTRA_LINK.sub(lambda m: _resolve_link(m.group(1), fields), text)


def leftover_links(markdown: str) -> list[str]:
    """The ``[`…`]`` (or ``[a::b]``) links of a Markdown page outside its code (fenced
    blocks, inline code spans) that no Markdown link or resolution replaced."""
    text = re.sub(r"```.*?```", "", markdown, flags=re.DOTALL)
    # Left to right, a link or a code span, whichever starts first: a backtick inside a
    # link does not open a code span.
    tokens = re.finditer(
        r"(?P<link>\[(?:`[^`\n]+`|(?:[A-Za-z_]\w*::)+\w+)\](?![(\[]))|`[^`\n]*`", text
    )
    return [m.group("link") for m in tokens if m.group("link")]


def config_reference(defaults: dict[str, Any], fields: list[Field] | None = None) -> str:
    """The Markdown tables of every field of ``EnvConfig``, one per section."""
    fields = fields if fields is not None else config_fields()
    out = [
        "Every keyword of `gymnasium.make`, `gymnasium.make_vec` and `RMPVecEnv` is a field "
        "below; nested dicts are merged into the defaults "
        '(`gym.make(id, start={"max_tilt_deg": 30})`). A value outside its bounds raises '
        "`ValueError` naming the field. Every float must also be finite. Units are SI; "
        "vectors and matrices are in the frame the meaning names ({L}: leg, {P}: proof-mass "
        "assembly).",
        "",
    ]
    top = [f for f in fields if "." not in f["path"]]
    groups: list[tuple[str, str, list[Field]]] = [
        ("Top level", "", [f for f in top if f["kind"] != "section"])
    ]
    for f in top:
        if f["kind"] == "section":
            leaves = [g for g in fields if g["path"].startswith(f["path"] + ".")]
            groups.append((f"`{f['path']}.*`", f["doc"], leaves))
    for title, doc, leaves in groups:
        out += [f"### {title}", ""]
        if doc:
            out += [_link_notes(resolve_links(doc, fields)), ""]
        out += ["| field | meaning | unit | type | default | bounds |", "|---|---|---|---|---|---|"]
        for f in leaves:
            path = f["path"]
            meaning = f["doc"]
            if f["kind"] == "choice":
                meaning += " " + " ".join(
                    f'`"{c["name"]}"`: {" ".join(c["doc"].split(chr(10) * 2)[0].split())}'
                    for c in f["choices"]
                )
            meaning = _link_notes(_cell(resolve_links(meaning, fields)))
            default = _cell(format_value(_get(defaults, path)))
            out.append(
                f"| `{path}` | {meaning} | {unit_of(f)} | {_type_text(f)} "
                f"| `{default}` | {_cell(describe(f))} |"
            )
        out.append("")
    return "\n".join(out)


def _rst_to_md(doc: str) -> str:
    """The env modules' docstrings are Markdown with reST roles and literal blocks: the
    roles become code, and a paragraph ending ``::`` before an indented block ends ``:``
    before a fenced Python block (reST's ``text ::`` form: no colon)."""
    text = re.sub(r":(?:class|func|meth|mod|attr):`([^`]+)`", r"`\1`", inspect.cleandoc(doc))

    def block(m: re.Match[str]) -> str:
        lead = "" if m.group(1).endswith(" ") else ":"
        body = textwrap.dedent(m.group(2)).strip("\n")
        return f"{m.group(1).rstrip()}{lead}\n\n```python\n{body}\n```\n\n"

    return re.sub(r"([^\n]*?)::\n\n((?:(?: {4,}[^\n]*)?\n)+)", block, text)


def env_ids() -> list[str]:
    """Every registered Gymnasium id whose entry point is in rmp_gym."""
    import gymnasium as gym

    import rmp_gym  # noqa: F401  (registers the ids)

    return sorted(k for k, s in gym.registry.items() if str(s.entry_point).startswith("rmp_gym"))


def env_defaults(env_id: str) -> dict[str, Any]:
    """The env's default configuration from the core: its preset
    (``rmp_gym.TASKS``, e.g. ``EnvConfig::swing_up`` for RMPSwingUp-v0) with the registered
    keyword arguments merged in."""
    import gymnasium as gym

    import rmp_gym

    spec = gym.spec(env_id)
    names = {f["path"] for f in config_fields()}
    overrides = {k: v for k, v in spec.kwargs.items() if k in names}
    return rmp_gym.EnvConfig.preset(rmp_gym.TASKS.get(env_id, "balance"), **overrides).to_dict()


def _bounds(space: Any) -> str:
    """A Box's bounds as a person writes them: one interval when every component has the
    same, else the range the components span and where each is listed."""
    import numpy as np

    lo, hi = np.asarray(space.low, dtype=float), np.asarray(space.high, dtype=float)
    if np.all(lo == lo.flat[0]) and np.all(hi == hi.flat[0]):
        return f"[{_num(float(lo.flat[0]))}, {_num(float(hi.flat[0]))}] each"
    return (
        f"per component, within [{_num(float(lo.min()))}, {_num(float(hi.max()))}] "
        "(see [Observation Space](#observation-space))"
    )


def space_table(act: Any, obs: Any) -> str:
    """The spaces as Gymnasium's env pages give them: a table of each space's kind, shape,
    dtype and bounds (a numpy repr of 32 bounds breaks a Markdown line into lists)."""
    rows = ["| space | kind | shape | dtype | bounds |", "|---|---|---|---|---|"]
    for name, space in (("Action space", act), ("Observation space", obs)):
        rows.append(
            f"| {name} | `{type(space).__name__}` | `{tuple(space.shape)}` "
            f"| `{space.dtype}` | {_bounds(space)} |"
        )
    return "\n".join(rows)


def env_page(env_id: str, fields: list[Field] | None = None) -> str:
    """The whole Markdown page of one environment."""
    import gymnasium as gym

    spec = gym.spec(env_id)
    env = gym.make(env_id)
    try:
        module = inspect.getmodule(type(env.unwrapped))
        description = _rst_to_md(module.__doc__ or "") if module else ""
        obs, act = env.observation_space, env.action_space
    finally:
        env.close()
    title, _, body = description.partition("\n")
    defaults = env_defaults(env_id)
    lines = [
        f"# {title or env_id}",
        "",
        "<!-- Generated by scripts/env_docs.py at docs build time; edit the sources. -->",
        "",
        f"`gymnasium.make({env_id!r})` · entry point `{spec.entry_point}` · "
        f"vector entry point `{spec.vector_entry_point}` · "
        f"`max_episode_steps={spec.max_episode_steps}`",
        "",
        space_table(act, obs),
        "",
        body.strip(),
        "",
        "## Configuration reference",
        "",
        config_reference(defaults, fields),
        "",
        "## Defaults as JSON",
        "",
        "`rmp_gym.EnvConfig().to_dict()` (or `env.unwrapped.config`) returns this structure:",
        "",
        "```json",
        json.dumps(defaults, indent=2, ensure_ascii=False),
        "```",
        "",
    ]
    page = "\n".join(lines)
    left = leftover_links(page)
    if left:
        raise ValueError(
            f"{env_id}: unresolved links on its page: {sorted(set(left))}; write them out "
            "in the Rust doc comments, or teach scripts/env_docs.py's resolve_links"
        )
    return page


def page_name(env_id: str) -> str:
    return "envs/" + env_id.lower() + ".md"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="folder for the pages")
    args = ap.parse_args()
    fields = config_fields()
    for env_id in env_ids():
        path = args.out / page_name(env_id)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(env_page(env_id, fields), encoding="utf-8")
        print(path)


if __name__ == "__main__":
    main()
