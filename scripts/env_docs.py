"""Generate the reference page of every registered rmp_gym environment.

Each page has the environment's own description (its module docstring), its spaces, and a
table of every configuration field: meaning and unit from the Rust doc comments of the
config structs (``rmp_core/src/**.rs``), bounds from their ``validate()`` methods, allowed
values from the enums, and the default from the core at run time. Nothing is retyped, so
the page follows the code: the docs build (``mkdocs build``, through ``docs/hooks.py``)
regenerates it every time.

Usage::

    python scripts/env_docs.py --out site_envs/    # writes one Markdown page per env

The bounds are read from the source, and ``tests/test_env_docs.py`` checks each of them
against the validator (a value past it must be rejected, naming the field).
"""

from __future__ import annotations

import argparse
import inspect
import json
import re
import textwrap
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CORE_SRC = ROOT / "rmp_core" / "src"
ROOT_STRUCT = "EnvConfig"


# ---------------------------------------------------------------- Rust source model
@dataclass
class RustField:
    name: str
    type: str
    doc: str


@dataclass
class RustStruct:
    name: str
    doc: str
    fields: list[RustField]
    default_doc: str = ""


@dataclass
class RustVariant:
    name: str  # serde name
    doc: str
    default: bool


@dataclass
class RustEnum:
    name: str
    doc: str
    variants: list[RustVariant]


@dataclass
class Check:
    """One rule of a ``validate()`` method, for the field path ``path`` (``a.b``)."""

    path: str
    kind: str  # positive | nonneg | range | finite | spd | rotation | rule
    args: tuple[str, ...] = ()
    text: str = ""  # for kind == "rule": the error's own explanation
    per_component: bool = False
    condition: str = ""  # the enclosing `if`, when the check applies only then


@dataclass
class RustSource:
    structs: dict[str, RustStruct] = field(default_factory=dict)
    enums: dict[str, RustEnum] = field(default_factory=dict)
    checks: list[Check] = field(default_factory=list)
    consts: dict[str, str] = field(default_factory=dict)


_DOC = re.compile(r"^\s*///\s?(.*)$")
_ATTR = re.compile(r"^\s*#\[")
_STRUCT = re.compile(r"^\s*pub struct (\w+)(?:<[^>]*>)?\s*\{")
_ENUM = re.compile(r"^\s*pub enum (\w+)\s*\{")
_PUB_FIELD = re.compile(r"^\s*pub (\w+): (.+),\s*$")
_VARIANT = re.compile(r"^\s*(\w+),\s*$")
_IMPL_DEFAULT = re.compile(r"^\s*impl Default for (\w+)")
_CONST = re.compile(r"^\s*pub const (\w+): \w+ = ([^;]+);")


def _snake(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).lower()


def _join_doc(lines: list[str]) -> str:
    """Doc-comment lines as one paragraph string (blank lines become paragraph breaks)."""
    paras: list[str] = []
    cur: list[str] = []
    for line in lines:
        if line.strip():
            cur.append(line.strip())
        elif cur:
            paras.append(" ".join(cur))
            cur = []
    if cur:
        paras.append(" ".join(cur))
    # Examples belong to rustdoc, not to a field table.
    kept = []
    for p in paras:
        if p.startswith("# Example"):
            break
        kept.append(p)
    return "\n\n".join(kept)


def _matching_brace(text: str, open_at: int) -> int:
    depth = 0
    for i in range(open_at, len(text)):
        if text[i] == "{":
            depth += 1
        elif text[i] == "}":
            depth -= 1
            if depth == 0:
                return i
    raise ValueError("unbalanced braces")


def _split_args(s: str) -> list[str]:
    out: list[str] = []
    cur: list[str] = []
    depth = 0
    for ch in s:
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        if ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    if "".join(cur).strip():
        out.append("".join(cur).strip())
    return out


def _call_args(text: str, open_paren: int) -> tuple[list[str], int]:
    depth = 0
    for i in range(open_paren, len(text)):
        if text[i] == "(":
            depth += 1
        elif text[i] == ")":
            depth -= 1
            if depth == 0:
                return _split_args(text[open_paren + 1 : i]), i
    raise ValueError("unbalanced parentheses")


def _field_name(arg: str) -> tuple[str, bool] | None:
    """The field path in a check's first argument: ``"a.b"`` or ``&format!("a.b[{i}]")``."""
    m = re.fullmatch(r'&?(?:format!\()?"([^"]+)"\)?', arg.strip())
    if not m:
        return None
    name = m.group(1)
    per_component = bool(re.search(r"\[\{\w*\}\]$", name))
    return re.sub(r"\[\{\w*\}\]$", "", name), per_component


_CHECK_FNS = {
    "error::positive": "positive",
    "error::in_range": "range",
    "error::count_in": "range",
    "error::finite": "finite",
    "error::spd": "spd",
    "error::rotation": "rotation",
}


def _parse_helpers(text: str) -> dict[str, tuple[str, tuple[str, ...]]]:
    """Local one-line check helpers, e.g. ``fn nonneg(field, v) { error::in_range(field, v,
    0.0, f64::MAX) }``: name -> (kind, extra args)."""
    helpers = {}
    for m in re.finditer(
        r"fn (\w+)\(field: &str, v: f64\) -> Result<\(\)> \{\s*"
        r"(error::\w+)\(field, v(?:, ([^)]*))?\)\s*\}",
        text,
    ):
        name, fn, extra = m.group(1), m.group(2), m.group(3) or ""
        if fn in _CHECK_FNS:
            args = tuple(a.strip() for a in extra.split(",") if a.strip())
            helpers[name] = (_CHECK_FNS[fn], args)
    return helpers


def _if_blocks(body: str) -> list[tuple[int, int, str]]:
    blocks = []
    for m in re.finditer(r"\bif (.+?) \{", body):
        end = _matching_brace(body, m.end() - 1)
        blocks.append((m.end(), end, m.group(1).strip()))
    return blocks


def _parse_validate(body: str, helpers: dict[str, tuple[str, tuple[str, ...]]]) -> list[Check]:
    checks: list[Check] = []
    fns = {**_CHECK_FNS, **{h: h for h in helpers}}

    def make(fn: str, name: str, per: bool, args: list[str], cond: str = "") -> Check:
        if fn in helpers:
            kind, extra = helpers[fn]
            return Check(name, kind, extra, per_component=per, condition=cond)
        return Check(name, fns[fn], tuple(args[2:]), per_component=per, condition=cond)

    # `for (f, v) in [("a.b", x), ...] { check(f, v)?; }`
    loops = list(re.finditer(r"for \(f, v\) in \[", body))
    spans = []
    for m in loops:
        close = body.index("]", m.end())
        while body[close + 1 :].lstrip()[:1] != "{":  # `]` inside the items
            close = body.index("]", close + 1)
        names = re.findall(r'\(\s*"([^"]+)"', body[m.end() : close])
        brace = body.index("{", close)
        end = _matching_brace(body, brace)
        inner = body[brace + 1 : end]
        for fn_m in re.finditer(r"([\w:]+)\(f, v\)", inner):
            for n in names:
                checks.append(make(fn_m.group(1), n, False, []))
        spans.append((m.start(), end))

    ifs = _if_blocks(body)

    def condition_at(pos: int) -> str:
        inner = [c for (a, b, c) in ifs if a <= pos <= b]
        return inner[-1] if inner else ""

    for fn in sorted(fns, key=len, reverse=True):
        for m in re.finditer(re.escape(fn) + r"\(", body):
            if any(a <= m.start() <= b for a, b in spans):
                continue
            if m.start() > 0 and (body[m.start() - 1].isalnum() or body[m.start() - 1] in "_:"):
                continue
            args, _ = _call_args(body, m.end() - 1)
            got = _field_name(args[0]) if args else None
            if got is None:
                continue
            checks.append(make(fn, got[0], got[1], args, condition_at(m.start())))

    for m in re.finditer(
        r'RmpError::Invalid\s*\{\s*field:\s*(?:"([^"]+)"|format!\("([^"]+)"[^)]*\))\.into\(\),\s*'
        r'why:\s*(?:"([^"]*)"\.into\(\)|format!\(\s*"([^"]*)")',
        body,
    ):
        name = m.group(1) or m.group(2)
        why = m.group(3) if m.group(3) is not None else m.group(4)
        why = re.sub(r"\s*(=|,?\s*got)\s*\{[^}]*\}", "", why).strip()
        per = bool(re.search(r"\[\{\w*\}\]$", name))
        checks.append(Check(re.sub(r"\[\{\w*\}\]$", "", name), "rule", text=why, per_component=per))
    return checks


def parse_rust(src: Path = CORE_SRC) -> RustSource:
    """Structs, enums (with their doc comments), ``validate()`` checks and ``pub const``s
    of every ``.rs`` file under ``src``."""
    out = RustSource()
    for path in sorted(src.rglob("*.rs")):
        text = path.read_text(encoding="utf-8")
        lines = text.splitlines()
        helpers = _parse_helpers(text)
        doc: list[str] = []
        i = 0
        while i < len(lines):
            line = lines[i]
            if m := _DOC.match(line):
                doc.append(m.group(1))
            elif _ATTR.match(line):
                pass
            elif m := _STRUCT.match(line):
                fields, fdoc, j = [], [], i + 1
                while not lines[j].strip().startswith("}"):
                    if dm := _DOC.match(lines[j]):
                        fdoc.append(dm.group(1))
                    elif fm := _PUB_FIELD.match(lines[j]):
                        fields.append(RustField(fm.group(1), fm.group(2).strip(), _join_doc(fdoc)))
                        fdoc = []
                    elif not _ATTR.match(lines[j]):
                        fdoc = []
                    j += 1
                out.structs.setdefault(m.group(1), RustStruct(m.group(1), _join_doc(doc), fields))
                doc, i = [], j
            elif m := _ENUM.match(line):
                variants, vdoc, default, j = [], [], False, i + 1
                while not lines[j].strip().startswith("}"):
                    if dm := _DOC.match(lines[j]):
                        vdoc.append(dm.group(1))
                    elif lines[j].strip() == "#[default]":
                        default = True
                    elif vm := _VARIANT.match(lines[j]):
                        variants.append(RustVariant(_snake(vm.group(1)), _join_doc(vdoc), default))
                        vdoc, default = [], False
                    j += 1
                out.enums.setdefault(m.group(1), RustEnum(m.group(1), _join_doc(doc), variants))
                doc, i = [], j
            elif m := _IMPL_DEFAULT.match(line):
                # the doc comment of its `fn default()`
                j, ddoc = i + 1, []
                while j < len(lines) and not lines[j].strip().startswith("fn default"):
                    if dm := _DOC.match(lines[j]):
                        ddoc.append(dm.group(1))
                    j += 1
                if m.group(1) in out.structs:
                    out.structs[m.group(1)].default_doc = _join_doc(ddoc)
                else:
                    out.structs[m.group(1)] = RustStruct(m.group(1), "", [], _join_doc(ddoc))
                doc, i = [], j
            elif m := _CONST.match(line):
                out.consts[m.group(1)] = m.group(2).strip()
                doc = []
            else:
                doc = []
            i += 1
        for m in re.finditer(r"pub fn validate\(&self[^)]*\) -> Result<\(\)> \{", text):
            end = _matching_brace(text, m.end() - 1)
            out.checks.extend(_parse_validate(text[m.end() : end], helpers))
    return out


# ---------------------------------------------------------------- the page
_UNIT = re.compile(
    r"\((kg·m²|kg|N·m·s/rad|N·m|N·s/m|N·s|N/m|N|m/s²|m/s|m|rad/s|s|degrees)\)(?:[:,.;]|\s|$)"
)


def unit_of(doc: str) -> str:
    """The unit a doc comment states as ``(unit)``, or ``—`` for a count, ratio or flag."""
    m = _UNIT.search(doc)
    return "°" if m and m.group(1) == "degrees" else (m.group(1) if m else "—")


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


def _expr(e: str, consts: dict[str, str]) -> str:
    e = re.sub(r"(\.into\(\)|\s+as\s+\w+)$", "", e.strip())
    if e.startswith("-") and not re.fullmatch(r"-[\d.e-]+", e):
        return "−" + _expr(e[1:], consts).strip("`")
    name = e.split("::")[-1]
    if name in consts:  # a named bound (`bounds::MAX_SUBSTEPS`, `OMEGA_LIMIT`): its value
        return _expr(consts[name].replace("_", ""), consts)
    if e in ("f64::MAX", "f64::INFINITY"):
        return "∞"
    if re.fullmatch(r"-?\d+(\.\d+)?(e-?\d+)?", e):
        return _num(float(e))
    e = re.sub(r"^(self|params)\.", lambda m: "params." if m.group(1) == "params" else "", e)
    return f"`{e}`"


def describe(check: Check, consts: dict[str, str]) -> str:
    """A check as a short bound: ``> 0``, ``in [0, 89]``, ``symmetric positive definite``."""
    each = "each component " if check.per_component else ""
    if check.kind == "positive":
        s = f"{each}> 0"
    elif check.kind == "range":
        lo, hi = (_expr(a, consts) for a in check.args[:2])
        s = f"{each}≥ {lo}" if hi == "∞" else f"{each}in [{lo}, {hi}]"
    elif check.kind == "finite":
        s = f"{each}finite"
    elif check.kind == "spd":
        bound = _expr("MAX_MATRIX_ENTRY", consts) if "MAX_MATRIX_ENTRY" in consts else ""
        s = "symmetric positive definite" + (f", entries at most {bound} in size" if bound else "")
    elif check.kind == "rotation":
        tol = consts.get(check.args[0].split("::")[-1], check.args[0]) if check.args else ""
        s = f"a rotation (orthogonal to {tol}, det 1)" if tol else "a rotation"
    else:
        s = check.text
    if check.condition:
        cond = re.sub(r"^self\.", "", check.condition)
        if re.fullmatch(r"(\w+) != Matrix3::zeros\(\)", cond):
            s = f"zero, or {s}"
        else:
            s = f"when `{cond}`: {s}"
    return s


def _leaves(prefix: str, struct: RustStruct, src: RustSource) -> list[tuple[str, RustField]]:
    out = []
    for f in struct.fields:
        path = f"{prefix}{f.name}"
        if f.type in src.structs and src.structs[f.type].fields:
            out.extend(_leaves(path + ".", src.structs[f.type], src))
        else:
            out.append((path, f))
    return out


def _get(d: dict[str, Any], path: str) -> Any:
    for part in path.split("."):
        d = d[part]
    return d


def _type_text(f: RustField, src: RustSource) -> str:
    if f.type in src.enums:
        return "one of " + ", ".join(f'`"{v.name}"`' for v in src.enums[f.type].variants)
    return {
        "f64": "float",
        "u32": "int ≥ 0 (u32)",
        "bool": "bool",
        "Vector3<f64>": "3 floats",
        "Matrix3<f64>": "3×3 floats (rows)",
        "[f64; 2]": "[min, max]",
    }.get(f.type, f"`{f.type}`")


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n\n", " ").replace("\n", " ")


def _link_notes(s: str) -> str:
    """The Rust docs cite the paper notes as ``NOTES.md``; on the site they are the
    Errata page (the env pages sit in ``envs/``)."""
    return s.replace("NOTES.md", "[errata](../errata.md)")


_INTRA_LINK = re.compile(r"\[`?((?:[A-Za-z_]\w*::)*[A-Za-z_]\w*(?:\(\))?)`?\](?![(\[])")


def _section_paths(src: RustSource) -> dict[str, str]:
    """Each config struct's field path (``SuccessCriteria`` -> ``success``), by the root
    struct's fields."""
    out = {ROOT_STRUCT: ""}
    for f in src.structs[ROOT_STRUCT].fields:
        if f.type in src.structs:
            out.setdefault(f.type, f.name)
    return out


def _resolve_link(target: str, src: RustSource) -> str | None:
    """What a rustdoc intra-doc link to ``target`` reads as on the page, or ``None`` for a
    target this generator does not know (the page then refuses to build)."""
    parts = target.removesuffix("()").split("::")
    if parts[0] in ("crate", "self", "super"):
        parts = parts[1:]
    name = parts[-1]
    if name in src.consts:  # a named bound (`bounds::MAX_DT`): its value
        return _expr(name, src.consts)
    sections = _section_paths(src)
    if len(parts) == 1 and name in sections:  # a config struct: its section
        return f"`{sections[name]}`" if sections[name] else f"`{name}`"
    if len(parts) >= 2 and parts[-2] in src.structs:
        owner = src.structs[parts[-2]]
        if any(f.name == name for f in owner.fields) and parts[-2] in sections:
            prefix = sections[parts[-2]]
            return f"`{prefix}.{name}`" if prefix else f"`{name}`"
        return f"`{parts[-2]}::{name}`"  # a method or associated item: its Rust name
    if len(parts) >= 2 and parts[-2] in src.enums:
        variant = _snake(name)
        if any(v.name == variant for v in src.enums[parts[-2]].variants):
            return f'`"{variant}"`'
    if name in src.structs or name in src.enums or (len(parts) > 1 and name.islower()):
        return f"`{name}`"  # another Rust item (a struct, an enum, a function): its name
    return None


def resolve_links(text: str, src: RustSource) -> str:
    """Rustdoc's intra-doc links (``[`bounds::MAX_DT`]``, ``[`SuccessCriteria`]``,
    ``[`TiltSampling::Sphere`]``) as the page reads them: a constant's value, a config
    field's or section's path, a variant's serde name, another item's name in code. An
    unknown target is left as it is, for :func:`check_no_links` to refuse."""

    def sub(m: re.Match[str]) -> str:
        got = _resolve_link(m.group(1), src)
        return m.group(0) if got is None else got

    return _INTRA_LINK.sub(sub, text)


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


def config_reference(defaults: dict[str, Any], src: RustSource | None = None) -> str:
    """The Markdown tables of every field of ``EnvConfig``, one per sub-struct."""
    src = src or parse_rust()
    root = src.structs[ROOT_STRUCT]
    by_path: dict[str, list[Check]] = {}
    for c in src.checks:
        by_path.setdefault(c.path, []).append(c)
    out = [
        "Every keyword of `gymnasium.make`, `gymnasium.make_vec` and `RMPVecEnv` is a field "
        "below; nested dicts are merged into the defaults "
        '(`gym.make(id, start={"max_tilt_deg": 30})`). A value outside its bounds raises '
        "`ValueError` naming the field. Every float must also be finite. Units are SI; "
        "vectors and matrices are in the frame the meaning names ({L}: leg, {P}: proof-mass "
        "assembly).",
        "",
    ]
    sections: list[tuple[str, str, str, list[tuple[str, RustField]]]] = [
        ("Top level", root.doc, root.default_doc, []),
    ]
    for f in root.fields:
        if f.type in src.structs and src.structs[f.type].fields:
            st = src.structs[f.type]
            sections.append((f"`{f.name}.*`", f"{f.doc} {st.doc}".strip(), st.default_doc, []))
            sections[-1][3].extend(_leaves(f"{f.name}.", st, src))
        else:
            sections[0][3].append((f.name, f))
    for title, doc, default_doc, leaves in sections:
        out += [f"### {title}", ""]
        if doc:
            out += [_link_notes(resolve_links(doc, src)), ""]
        if default_doc:
            out += [f"Defaults: {_link_notes(resolve_links(default_doc, src))}", ""]
        group = title.strip("`").removesuffix(".*")
        if group in by_path:
            rules = "; ".join(describe(c, src.consts) for c in by_path[group])
            out += [f"Bounds on the whole group: {rules}.", ""]
        out += ["| field | meaning | unit | type | default | bounds |", "|---|---|---|---|---|---|"]
        for path, f in leaves:
            meaning = f.doc
            if f.type in src.enums:
                meaning += " " + " ".join(
                    f'`"{v.name}"`: {v.doc.split(chr(10))[0]}' for v in src.enums[f.type].variants
                )
            bounds = "; ".join(describe(c, src.consts) for c in by_path.get(path, [])) or "—"
            meaning = _link_notes(_cell(resolve_links(meaning, src)))
            default = _cell(format_value(_get(defaults, path)))
            out.append(
                f"| `{path}` | {meaning} | {unit_of(f.doc)} | {_type_text(f, src)} "
                f"| `{default}` | {_cell(bounds)} |"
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
    keyword arguments merged in by ``rmp_gym.preset_config``."""
    import gymnasium as gym

    import rmp_gym

    spec = gym.spec(env_id)
    base = rmp_gym.default_config()
    overrides = {k: v for k, v in spec.kwargs.items() if k in base}
    return rmp_gym.preset_config(rmp_gym.TASKS.get(env_id, "balance"), **overrides)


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


def env_page(env_id: str, src: RustSource | None = None) -> str:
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
        config_reference(defaults, src),
        "",
        "## Defaults as JSON",
        "",
        "`rmp_gym.make_config()` (or `env.unwrapped.config`) returns this structure:",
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
            f"{env_id}: unresolved rustdoc links on its page: {sorted(set(left))}; teach "
            "scripts/env_docs.py's resolve_links their targets, or write them out"
        )
    return page


def page_name(env_id: str) -> str:
    return "envs/" + env_id.lower() + ".md"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True, help="folder for the pages")
    args = ap.parse_args()
    src = parse_rust()
    for env_id in env_ids():
        path = args.out / page_name(env_id)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(env_page(env_id, src), encoding="utf-8")
        print(path)


if __name__ == "__main__":
    main()
