"""The generated pages of the documentation (called by `docs/conf.py` at every build).

- ``cli.md``: the help of ``fdm`` and of every subcommand, from `fdm.cli.parser` (the plug-in
  subcommands included), so the page is what ``fdm COMMAND --help`` prints;
- ``file_format.md``: every table and key of the scene, case and sweep files, from
  `fdm.options`, the list the readers check against;
- ``settings.md``: "Choosing settings for an accuracy", rendered from the stored report data
  by `reporting.pages.settings_guide` (the page ``fdm report settings`` writes).

A file is rewritten only when its text changed.
"""
from __future__ import annotations

import argparse
import os


def _write(path, text):
    old = None
    if os.path.exists(path):
        with open(path) as f:
            old = f.read()
    if old != text:
        with open(path, "w") as f:
            f.write(text)


def cli_page():
    """Markdown of ``fdm --help`` and of each subcommand's help."""
    from fdm.cli import parser

    ap = parser()
    # argparse has no public accessor for its subcommands: the one _SubParsersAction holds them
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    out = ["# Command line\n",
           "Generated from the parser (`fdm.cli.parser`): each block is what `fdm COMMAND --help` prints. "
           "Exit status: 0 success, 2 bad input, 3 failed solve, 4 unusable file or failing file system; "
           "an error is one line on stderr, never a traceback.\n",
           "```text", _help(ap), "```\n"]
    for name, p in sub.choices.items():
        out += [f"## fdm {name}\n", "```text", _help(p), "```\n"]
    return "\n".join(out)


def _help(p):
    os.environ["COLUMNS"] = "100"
    return p.format_help().rstrip()


def _kind(kind):
    if isinstance(kind, tuple):
        return " / ".join(f"`{k}`" for k in kind)
    return {"int>0": "integer > 0", "int>=0": "integer >= 0", "float>0": "number > 0", "float>=0": "number >= 0",
            "float": "number", "bool": "true / false", "str": "string", "vec2": "[x, y]",
            "floats": "list of numbers"}.get(kind, str(kind))


def _table(options):
    rows = ["| key | kind | default | meaning |", "|---|---|---|---|"]
    for key, o in options.items():
        default = "—" if o.default is None else f"`{o.default!r}`".replace("'", '"')
        rows.append(f"| `{key}` | {_kind(o.kind)} | {default} | {o.help} |")
    return "\n".join(rows) + "\n"


def file_format_page():
    """Markdown of every table of the scene, case and sweep files (`fdm.options`)."""
    from fdm import options as O

    out = ["# Scene, case and sweep files\n",
           "Generated from `fdm.options`, the list the readers check every key against: a key not "
           "listed here is refused, and so is a value of the wrong kind (booleans are TOML booleans, "
           "integers integers, numbers finite). Errors name the table and the key.\n",
           "## Scene files (`fdm solve`, `fdm matrix`)\n",
           "A scene is one configuration: a `[domain]`, the fluid and the flow, the particles "
           "(`[[particles]]`, repeated, or a `[random]` table), and optional tables. "
           "An example: `cases/paper_single.toml`.\n"]
    for table, opts in O.SCENE.items():
        head = f"[[{table}]]" if table == "particles" else f"[{table}]"
        out += [f"### `{head}`\n", _table(opts)]
        if table == "domain":
            for kind, keys in O.DOMAINS.items():
                out += [f"`kind = \"{kind}\"` takes:\n", _table(keys)]
    out += ["## Case files (`fdm run`)\n",
            "A case file is a scene file (the tables above) plus a `[run]` table; "
            "an example: `cases/suspension_smoke.toml`.\n",
            "### `[run]`\n", _table(O.RUN),
            "## Sweep files (`fdm sweep`)\n",
            "A sweep file has a `[sweep]` table, a base case (`base = \"case.toml\"` or inline "
            "`[case.*]` tables) and its points: `[[points]]` entries or a `[grid]` of axes, each "
            "setting some of the keys below. An example: `cases/viscosity_curve_table.toml`.\n",
            "### `[sweep]`\n", _table(O.SWEEP),
            "### `[[points]]` and `[grid]`\n", _table(O.SWEEP_POINT)]
    return "\n".join(out)


def settings_page(folder):
    """Render the settings page and its figure into `folder` from the stored report data."""
    from reporting import settings_data
    from reporting.pages import settings_guide

    settings_guide.render(settings_data.analyse(), folder)


def presets_page():
    """Markdown table of the named particle descriptions (`fdm.description.DESCRIPTIONS`)."""
    from fdm.description import DEFAULT, DESCRIPTIONS
    from fdm.lubrication import table_path
    from reporting.pages.particle_description import band_text

    rows = ["| preset | ring: points per element, inset | inner rings | retraction band | near-contact table |",
            "|---|---|---|---|---|"]
    for name, d in DESCRIPTIONS.items():
        inner = ", ".join([f"R - {x:g} h" for x in d.depths] + [f"{x:g} R" for x in d.fractions]) or "-"
        if d.band.crowded is not None:
            tab = f"blends {d.sibling(d.band.alone).name} and {d.sibling(d.band.crowded).name}"
        else:
            tab = os.path.basename(table_path(d)) if os.path.exists(table_path(d)) else "none (not measured)"
        label = f"`{name}`" + (" (default)" if name == DEFAULT else "")
        rows.append(f"| {label} | {d.ring_density:g}, {d.inset:g} h | {inner} | {band_text(d.band)} | {tab} |")
    return "\n".join(rows) + "\n"


def write_generated(folder):
    os.makedirs(folder, exist_ok=True)
    _write(os.path.join(folder, "cli.md"), cli_page())
    _write(os.path.join(folder, "file_format.md"), file_format_page())
    _write(os.path.join(folder, "presets.md"), presets_page())
    settings_page(folder)
