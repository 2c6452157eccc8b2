"""Validation cases of Sections 5 and 7 (issue 4). `add_commands` registers `fdm case` and
`fdm report` on the CLI."""


def add_commands(sub):
    """Register the case subcommands on the `fdm` CLI (argparse subparsers)."""
