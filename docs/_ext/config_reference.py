"""Sphinx directives that render reference pages from the code that defines them.

``.. dobadrc-config-reference::``   every table and key of the configuration file, from
                                    :func:`dobadrc.config.config_tables`
                                    (the tables the parser accepts and takes defaults from);
``.. dobadrc-crane-scenario::``     every field of the crane scenario file, from the
                                    :class:`~dobadrc.experiments.crane.CraneScenario`
                                    dataclass its parser fills;
``.. dobadrc-commands::``           every command's ``--help``, from the CLI's parser.
"""

from __future__ import annotations

import dataclasses
import math
import os

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles


def _toml(value) -> str:
    """A default as the TOML a user would write (or the described default)."""
    from dobadrc.config._keys import REQUIRED, Note

    if value is REQUIRED:
        return "*required*"
    if value is None:
        return "*absent*"
    if isinstance(value, Note):
        return f"*{value}*"
    if isinstance(value, bool):
        return f"``{str(value).lower()}``"
    if isinstance(value, str):
        return f'``"{value}"``'
    if isinstance(value, float) and math.isfinite(value):
        return f"``{value!r}``"
    if isinstance(value, (tuple, list)):
        return "``[" + ", ".join(repr(v) for v in value) + "]``"
    if dataclasses.is_dataclass(value):
        fields = dataclasses.fields(value)
        inner = ", ".join(f"{f.name} = {getattr(value, f.name)!r}" for f in fields)
        return f"``{{{inner}}}``"
    return f"``{value!r}``"


def _escape(text: str) -> str:
    """Plain text for a table cell: ``|`` would start a substitution."""
    return text if "``" in text else text.replace("|", "\\|")


def _table(rows, header, widths) -> list:
    out = [".. list-table::", "   :header-rows: 1", f"   :widths: {widths}", ""]
    for row in [header, *rows]:
        out.append(f"   * - {row[0]}")
        out.extend(f"     - {_escape(cell)}" for cell in row[1:])
    return out + [""]


class _Generated(SphinxDirective):
    has_content = False

    def lines(self) -> list:  # pragma: no cover - overridden
        raise NotImplementedError

    def run(self):
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(self.lines(), source="generated"), node)
        return node.children


class ConfigReference(_Generated):
    def lines(self):
        from dobadrc.config import config_tables

        out = []
        for t in config_tables():
            title = f"``{t.path}``" if t.id != "top" else "Top level"
            out += [title, "~" * len(title), "", t.doc, ""]
            rows = [(f"``{k.name}``", k.type, _toml(k.default), k.doc) for k in t.keys]
            out += _table(rows, ("key", "type", "default", "meaning"), "14 16 18 52")
        return out


class CraneScenarioReference(_Generated):
    def lines(self):
        from dobadrc.experiments.crane._scenario_file import file_fields

        rows = []
        for f in file_fields():
            value = f.default if f.default is not dataclasses.MISSING else f.default_factory()
            shown = "*Table I*" if f.name in ("crane", "nominal") else _toml(value)
            rows.append((f"``{f.name}``", shown, f.metadata["doc"]))
        return _table(rows, ("key", "default", "meaning"), "16 30 54")


class Commands(_Generated):
    def lines(self):
        from dobadrc.cli import build_parser

        os.environ["COLUMNS"] = "100"  # argparse wraps help to the terminal width
        parser = build_parser()
        sub = next(a for a in parser._actions if a.dest == "command")
        out = []
        for name, p in sub.choices.items():
            title = f"``dobadrc {name}``"
            text = p.format_help().replace("\t", " ")
            out += [title, "-" * len(title), "", ".. code-block:: text", ""]
            out += ["   " + line for line in text.splitlines()] + [""]
        return out


def setup(app):
    app.add_directive("dobadrc-config-reference", ConfigReference)
    app.add_directive("dobadrc-crane-scenario", CraneScenarioReference)
    app.add_directive("dobadrc-commands", Commands)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
