"""The `baxter2048` command. Each subcommand lives in its own module, which provides
`add_arguments(parser)` and `run(args) -> int`; this file only dispatches."""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from baxter2048 import progress

# name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("baxter2048.play", "play one game: the robot end to end, or the engine in the terminal"),
    "evaluate": ("baxter2048.evaluate", "play many games with an agent and report reach rates"),
    "train-digits": ("baxter2048.vision.train", "train the tile classifier from hand-camera renders"),
    "train-dqn": ("baxter2048.policy.train_cli", "train the paper's deep Q-network on the C++ engine"),
    "swipes": ("baxter2048.swipes", "optimize and execute the four iLQR swipes and report"),
    "bench": ("baxter2048.bench", "run the benchmarks and print their figures"),
    "read": ("baxter2048.read", "print the board read from screenshots or photos of the game"),
}


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only the chosen command's module is imported (one command's heavy imports, torch
    or MuJoCo, never slow down another)."""
    parser = argparse.ArgumentParser(
        prog="baxter2048",
        description="A simulated Baxter robot that plays 2048 end to end.",
    )
    verbose_help = "show what is logged: -v the planner's and the loop's expected outcomes (INFO), -vv DEBUG"
    parser.add_argument("-v", "--verbose", action="count", default=0, help=verbose_help)
    # The same flag after the command's name (SUPPRESS: a subcommand without it keeps the one before it).
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", action="count", default=argparse.SUPPRESS, help=verbose_help)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text, parents=[common])
        if name == command:
            module = importlib.import_module(module_name)
            module.add_arguments(p)
            p.set_defaults(_run=module.run)
    return parser


def configure_logging(verbose: int) -> None:
    """Quiet by default: expected outcomes (an iLQR solve that stopped short, which the planner and the
    loop handle) are logged at INFO and shown with -v; warnings and errors always; -vv: DEBUG."""
    logging.basicConfig(format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    logging.getLogger().setLevel({0: logging.WARNING, 1: logging.INFO}.get(verbose, logging.DEBUG))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    progress.configure()  # before a command's module imports tqdm
    command = next((a for a in argv if not a.startswith("-")), None)
    parser = build_parser(command if command in COMMANDS else None)
    args = parser.parse_args(argv)
    configure_logging(args.verbose)
    if args.command is None:
        parser.print_help()
        return 2
    return int(args._run(args) or 0)


if __name__ == "__main__":
    sys.exit(main())
