"""Sphinx directives that build the parameter tables from the code, so they cannot drift.

``.. pysed-options:: FluidOptions`` renders one row per field of the C++ option struct of that
name: the field, its default (read from a default-constructed ``pysed._core`` object, i.e. what a
user gets), and its description, unit, allowed range and reason, taken from the ``///`` comments at
its declaration in ``libsed/include/libsed/**/*.hpp``. A field without a comment, or a Python
object field the header does not declare, is a build error (the docs build with -W).

``.. pysed-preset-table::`` renders the presets' differences from the defaults, ``.. pysed-settings-table::``
the fields each numerical setting ("paper", "accurate", "fast") changes.
"""
from __future__ import annotations

import math
import os
import re

from docutils import nodes
from docutils.parsers.rst import Directive

HERE = os.path.dirname(os.path.abspath(__file__))
INCLUDE = os.path.normpath(os.path.join(HERE, "..", "..", "libsed", "include", "libsed"))


def struct_fields(name: str) -> dict[str, str]:
    """name -> description of the fields of ``struct name`` in the headers."""
    for root, _, files in os.walk(INCLUDE):
        for f in sorted(files):
            if not f.endswith(".hpp"):
                continue
            text = open(os.path.join(root, f)).read()
            m = re.search(r"^struct\s+" + re.escape(name) + r"\s*\{", text, re.M)
            if not m:
                continue
            body = text[m.end():]
            depth, end = 1, 0
            for k, ch in enumerate(body):
                depth += ch == "{"
                depth -= ch == "}"
                if depth == 0:
                    end = k
                    break
            return _parse_body(body[:end])
    raise ValueError(f"pysed-options: struct {name} not found under {INCLUDE}")


def _strip_templates(code: str) -> str:
    out, depth = [], 0
    for ch in code:
        depth += ch == "<"
        if depth == 0:
            out.append(ch)
        depth -= ch == ">" and depth > 0
    return "".join(out)


def _split_top(code: str) -> list[str]:
    parts, depth, cur = [], 0, []
    for ch in code:
        depth += ch in "(<{"
        depth -= ch in ")>}"
        if ch == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return parts


def _declared_names(code: str) -> list[str]:
    """The field names of one declaration line (``double a = 0, b = 1;``), [] for anything else."""
    code = code.strip()
    if not code.endswith(";") or code.startswith(("using", "return", "static", "friend", "template", "}")):
        return []
    code = code[:-1]
    names = []
    for k, piece in enumerate(_split_top(code)):
        decl = piece.split("=")[0]
        if "(" in _strip_templates(decl):  # a function declaration, not a field
            return []
        words = re.findall(r"\w+", _strip_templates(decl))
        if (k == 0 and len(words) < 2) or not words:
            return []
        names.append(words[-1])
    return names


def _parse_body(body: str) -> dict[str, str]:
    fields, comment, depth = {}, [], 0
    for line in body.splitlines():
        s = line.strip()
        if depth == 0 and s.startswith("///") and not s.startswith("///<"):
            comment.append(s[3:].strip())
            continue
        code, _, trailing = line.partition("///<")
        code = code.split("//")[0]
        if depth == 0:
            names = _declared_names(code)
            if names:
                text = " ".join(comment + ([trailing.strip()] if trailing.strip() else []))
                for n in names:
                    fields[n] = text
        depth += code.count("{") - code.count("}")
        comment = [] if (s and not s.startswith("//")) or not s else comment
    return fields


def _fmt(value) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return "unset (NaN)"
        return f"{value:g}"
    if type(value).__module__.endswith("_core"):
        return f"(see {type(value).__name__})"
    return repr(value)


class OptionsTable(Directive):
    required_arguments = 1
    has_content = False

    def run(self):
        from pysed import _core
        name = self.arguments[0]
        obj = getattr(_core, name)()
        described = struct_fields(name)
        fields = [f for f in dir(obj) if not f.startswith("_") and not callable(getattr(obj, f))]
        missing = [f for f in fields if f not in described]
        if missing:
            raise self.error(f"pysed-options {name}: the header has no declaration for {', '.join(missing)}")
        undocumented = [f for f in fields if not described[f]]
        if undocumented:
            raise self.error(f"pysed-options {name}: no /// comment at the declaration of {', '.join(undocumented)}")
        order = [f for f in described if f in fields]
        table = nodes.table()
        group = nodes.tgroup(cols=3)
        table += group
        for width in (18, 14, 68):
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        group += head
        head += self._row(["field", "default", "meaning, unit, allowed range, reason"])
        body = nodes.tbody()
        group += body
        for f in order:
            body += self._row([f, _fmt(getattr(obj, f)), described[f]])
        return [table]

    @staticmethod
    def _row(cells):
        row = nodes.row()
        for k, text in enumerate(cells):
            entry = nodes.entry()
            entry += nodes.paragraph(text=text) if k else nodes.paragraph("", "", nodes.literal(text=text))
            row += entry
        return row


class PresetTable(Directive):
    has_content = False

    def run(self):
        from pysed import _core, scenes
        from pysed._options import to_dict

        def flat(d, prefix=""):
            out = {}
            for k, v in d.items():
                if isinstance(v, dict):
                    out.update(flat(v, f"{prefix}{k}."))
                else:
                    out[f"{prefix}{k}"] = v
            return out
        names = scenes.names()
        rows = {n: {s: flat(to_dict(scenes.preset(n, shields=0.1, size=s))) for s in scenes.sizes()} for n in names}
        default = flat(to_dict(_core.Scene()))
        keys = sorted({k for n in names for s in rows[n] for k, v in rows[n][s].items()
                       if k in default and _fmt(v) != _fmt(default[k]) and not k.endswith("shields")
                       and k not in ("preset", "size", "settings")})
        table = nodes.table()
        group = nodes.tgroup(cols=1 + 2 * len(names))
        table += group
        for _ in range(1 + 2 * len(names)):
            group += nodes.colspec(colwidth=10)
        head = nodes.thead()
        group += head
        head += OptionsTable._row(["field", *[f"{n} ({s})" for n in names for s in scenes.sizes()]])
        body = nodes.tbody()
        group += body
        for k in keys:
            body += OptionsTable._row([k, *[_fmt(rows[n][s][k]) for n in names for s in scenes.sizes()]])
        return [table]


class SettingsTable(Directive):
    """The fields each numerical setting of the presets ("paper", "accurate", "fast") changes, from
    the presets themselves: paper-water and paper-air at the paper's size, at their reference Shields
    numbers (a setting a preset refuses shows as a dash)."""
    has_content = False

    def run(self):
        from pysed import _core, scenes
        from pysed._options import to_dict

        def flat(d, prefix=""):
            out = {}
            for k, v in d.items():
                out.update(flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
            return out
        cases = [("paper-water", 0.3), ("paper-air", 0.01)]
        levels = scenes.settings_names()
        rows = {}
        for name, shields in cases:
            for level in levels:
                try:
                    rows[name, level] = flat(to_dict(scenes.preset(name, shields=shields, size="paper", settings=level)))
                except _core.ParameterError:
                    rows[name, level] = None
        keys = sorted({k for (name, level), r in rows.items() if r is not None for k in r
                       if k != "settings" and _fmt(r[k]) != _fmt(rows[name, "paper"][k])})
        columns = [(name, level) for name, _ in cases for level in levels]
        table = nodes.table()
        group = nodes.tgroup(cols=1 + len(columns))
        table += group
        for _ in range(1 + len(columns)):
            group += nodes.colspec(colwidth=10)
        head = nodes.thead()
        group += head
        head += OptionsTable._row(["field", *[f"{n} {level}" for n, level in columns]])
        body = nodes.tbody()
        group += body
        for k in keys:
            body += OptionsTable._row([k, *[_fmt(rows[c][k]) if rows[c] is not None else "-" for c in columns]])
        return [table]


def setup(app):
    app.add_directive("pysed-options", OptionsTable)
    app.add_directive("pysed-preset-table", PresetTable)
    app.add_directive("pysed-settings-table", SettingsTable)
    return {"version": "1", "parallel_read_safe": True}
