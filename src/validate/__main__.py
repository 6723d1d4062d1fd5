"""Command line: `python -m validate example3a` runs the chain, prints the verdict, exits.

Exit status: 0 when every check passes, 1 when any fails, 2 for bad usage or bad input
(one line on stderr, no traceback, no output file written).

Each subcommand is one `_add_<name>` function that registers its arguments and sets
`handler`; handlers return the exit status and raise ValidateError for bad input.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

from validate.errors import ValidateError
from validate.scenario import Scenario, load_named

EXIT_PASS, EXIT_FAIL, EXIT_BAD_INPUT = 0, 1, 2


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m validate",
        description="Validate a simulator against the textbook two-link arm: closed-form "
        "torques (3.14)/(3.21), Pinocchio's RNEA, MuJoCo's inverse dynamics, and MuJoCo "
        "tracking the commanded straight path.",
        epilog="Exit status: 0 all checks pass, 1 a check fails, 2 bad usage or input.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_example3a(commands)
    return parser


def _add_run_options(cmd: argparse.ArgumentParser, *, default_name: str) -> None:
    """Options shared by every command that runs a scenario."""
    cmd.add_argument(
        "--model", type=Path, help="MJCF file of the arm (default: the shipped models/twolink.xml)"
    )
    cmd.add_argument(
        "--elbow", choices=("pos", "neg"), help="IK branch: pos (theta2 >= 0) or neg (theta2 <= 0)"
    )
    cmd.add_argument(
        "--dt",
        type=_positive_float,
        metavar="SECONDS",
        help="timestep; must divide the switch time",
    )
    cmd.add_argument(
        "--integrator", choices=("euler", "implicitfast", "rk4"), help="MuJoCo integrator"
    )
    cmd.add_argument(
        "--out", type=Path, default=Path("reports"), metavar="DIR",
        help="output folder (default: reports)",
    )  # fmt: skip
    cmd.add_argument(
        "--json", type=Path, metavar="PATH", help=f"results file (default: DIR/{default_name}.json)"
    )


def _add_example3a(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "example3a",
        help="the book's Example 3A: x = 1.5 m, y from 0 to 1.0 m in 1 s",
        description="Run Example 3A end to end: model audit, torques three ways, MuJoCo "
        "tracking; print the checks and the book-style table; write the JSON results.",
    )
    _add_run_options(cmd, default_name="example3a")
    cmd.set_defaults(handler=_example3a)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.handler(args))
    except ValidateError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _example3a(args: argparse.Namespace) -> int:
    return _run_scenario(load_named("example3a"), args)


def _run_scenario(base: Scenario, args: argparse.Namespace) -> int:
    # Heavy imports (MuJoCo, Pinocchio) only once the arguments are known to be sane.
    from validate import files, pipeline, text_report

    sc = base.with_options(elbow=args.elbow, dt=args.dt, integrator=args.integrator)
    model_path = args.model if args.model is not None else pipeline.default_model_path()
    json_path = args.json if args.json is not None else args.out / f"{sc.name}.json"
    _refuse_clobber(json_path, protected=[model_path])
    files.ensure_writable_dir(json_path.parent)

    results = pipeline.run(sc, model_path=model_path)

    files.write_atomic(json_path, results.to_json())
    print(text_report.render(results))
    print(f"\nwrote {json_path}")
    return EXIT_PASS if results.passed else EXIT_FAIL


def _refuse_clobber(target: Path, *, protected: list[Path]) -> None:
    """Output may replace an earlier results file, never anything else of the user's."""
    if target.is_dir():
        raise ValidateError(f"--json {target} is a directory; give a file path")
    for p in protected:
        if p.exists() and target.exists() and target.resolve() == p.resolve():
            raise ValidateError(f"--json {target} is the input file {p}; choose another path")
    if target.exists():
        try:
            old = json.loads(target.read_text("utf-8"))
            ours = isinstance(old, dict) and "checks" in old and "passed" in old
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            ours = False
        if not ours:
            raise ValidateError(
                f"refusing to overwrite {target}: it is not a validate results file; "
                "choose another --json path or move it away"
            )


if __name__ == "__main__":
    sys.exit(main())
