"""Production runs of suspension dynamics (issue 5). `add_commands` registers `fdm run`."""


def add_commands(sub):
    """Register the run subcommands on the `fdm` CLI (argparse subparsers)."""
