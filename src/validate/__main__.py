"""Command line: `python -m validate example3a` runs the chain, prints the verdict, exits.

Exit status: 0 when every check passes, 1 when any fails, 2 for bad usage or bad input
(one line on stderr, no traceback, no output file written).

Each subcommand is one `_add_<name>` function that registers its arguments and a
`handler` that calls the command's function in :mod:`validate.app`.
"""

from __future__ import annotations

import argparse
import math
import shlex
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from validate import app, cli_track
from validate.app import EXIT_BAD_INPUT
from validate.arrays import MAX_ROWS
from validate.checks import tolerances
from validate.errors import ValidateError
from validate.task.scenario import ELBOWS, INTEGRATORS, load_named


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive finite number")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line, like every other refusal of the CLI.

    Each error points to the --help of the parser that raised it; so that a command's
    unknown option points to that command's --help, each command's parser refuses its own
    unknown arguments (argparse would hand them up to the top level, whose --help does
    not list the command's options).
    """

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"error: {message}; see `{self.prog} --help`\n")

    def add_subparsers(self, **kwargs: Any) -> Any:
        kwargs.setdefault("parser_class", _CommandParser)
        return super().add_subparsers(**kwargs)


class _CommandParser(_Parser):
    """The parser of one command (e.g. `example3a`): unknown arguments are its error."""

    def parse_known_args(self, *args: Any, **kwargs: Any) -> Any:
        namespace, extras = super().parse_known_args(*args, **kwargs)
        if extras:
            self.error(f"unrecognized arguments: {' '.join(extras)}")
        return namespace, extras


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="python -m validate",
        description="Validate a simulator against the textbook two-link arm: closed-form "
        "torques (3.14)/(3.21), Pinocchio's RNEA, MuJoCo's inverse dynamics, and MuJoCo "
        "tracking the commanded straight path.",
        epilog="Exit status: 0 all checks pass, 1 a check fails, 2 bad usage or input.",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_example3a(commands)
    _add_convergence(commands)
    _add_run(commands)
    _add_list(commands)
    _add_crosscheck(commands)
    _add_engines(commands)
    _add_compare(commands)
    cli_track.add(commands, positive_float=_positive_float, add_output_options=_add_output_options)
    return parser


def _add_run_options(
    cmd: argparse.ArgumentParser,
    *,
    default_name: str,
    default_model: str = "the shipped models/twolink.xml",
) -> None:
    """Options of `example3a` and `run`: the scenario's, --engine, the outputs, --series."""
    _add_scenario_options(cmd, default_model=default_model)
    cmd.add_argument(
        "--engine", choices=("mujoco", "warp"), default="mujoco",
        help="the simulator checked: mujoco (MuJoCo C, float64; default) or warp (MuJoCo "
        "Warp, float32, needs pip install '.[warp]')",
    )  # fmt: skip
    _add_output_options(cmd, default_json=f"{default_name}.json", report=True)
    cmd.add_argument(
        "--series", type=Path, metavar="PATH.npz",
        help="also write every row of the time series to PATH.npz (the JSON keeps at most "
        f"{MAX_ROWS} rows of each)",
    )  # fmt: skip


def _add_scenario_options(cmd: argparse.ArgumentParser, *, default_model: str) -> None:
    """--model, --elbow, --dt and --integrator: every command that runs a scenario."""
    _add_arm_options(cmd, default_model=default_model)
    cmd.add_argument(
        "--dt",
        type=_positive_float,
        metavar="SECONDS",
        help="timestep; must divide the switch time",
    )
    cmd.add_argument("--integrator", choices=INTEGRATORS, help="MuJoCo integrator")


def _add_arm_options(cmd: argparse.ArgumentParser, *, default_model: str) -> None:
    """--model and --elbow, for the commands that run the two-link arm."""
    cmd.add_argument("--model", type=Path, help=f"MJCF file of the arm (default: {default_model})")
    cmd.add_argument(
        "--elbow", choices=ELBOWS, help="IK branch: pos (theta2 >= 0) or neg (theta2 <= 0)"
    )


def _add_output_options(cmd: argparse.ArgumentParser, *, default_json: str, report: bool) -> None:
    """--out, --json and (where the command writes a page) --no-report."""
    cmd.add_argument(
        "--out", type=Path, default=Path("reports"), metavar="DIR",
        help="output folder (default: reports)",
    )  # fmt: skip
    cmd.add_argument(
        "--json", type=Path, metavar="PATH", help=f"results file (default: DIR/{default_json})"
    )
    cmd.add_argument(
        "--summary", action="store_true",
        help="print only the verdict and the failing checks (or robots)",
    )  # fmt: skip
    if report:
        cmd.add_argument(
            "--no-report", action="store_true",
            help="skip the HTML report (written by default next to the results, as .html)",
        )  # fmt: skip


def _add_example3a(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "example3a",
        help="the book's Example 3A: x = 1.5 m, y from 0 to 1.0 m in 1 s",
        description="Run Example 3A end to end: model audit, torques three ways, MuJoCo "
        "tracking; print the checks and the book-style table; write the JSON results.",
    )
    _add_run_options(cmd, default_name="example3a")
    cmd.set_defaults(handler=lambda a: app.run_scenario(load_named("example3a"), **_run_options(a)))


def _add_run(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "run",
        help="any straight-line scenario: a TOML file or a shipped name (see `list`)",
        description="Run a scenario end to end: feasibility, model audit, torques three "
        "ways, MuJoCo tracking; write the JSON results. Without --model the arm is "
        "generated from the scenario's [arm] parameters and written next to the results.",
    )
    cmd.add_argument("scenario", metavar="SCENARIO", help="a .toml file, or a shipped name")
    _add_run_options(
        cmd, default_name="NAME", default_model="generated from the scenario, DIR/NAME.xml"
    )
    cmd.set_defaults(
        handler=lambda a: app.run_scenario(
            app.load_scenario(a.scenario), **_run_options(a), generate=True
        )
    )


def _add_engines(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "engines",
        help="MuJoCo C and MuJoCo Warp side by side on a scenario: where float32 stops Warp",
        description="Run a scenario on MuJoCo C (float64) and MuJoCo Warp (float32) with "
        "the same arm and controls: their state difference at the scenario's dt, each one's "
        "distance from the book's path, mjw.inverse against mj_inverse, and an error-vs-dt "
        "sweep of both (and of MuJoCo C on float32 controls) that finds Warp's float32 "
        "floor; write the JSON results and the page. Needs the warp extra: pip install "
        "'.[warp]'. On Warp's CPU device Example 3A takes about 35 s.",
    )
    cmd.add_argument("scenario", metavar="SCENARIO", help="a .toml file, or a shipped name")
    _add_scenario_options(cmd, default_model="generated from the scenario, DIR/engines-NAME.xml")
    _add_output_options(cmd, default_json="engines-NAME.json", report=True)
    cmd.set_defaults(
        handler=lambda a: app.engines(app.load_scenario(a.scenario), **_scenario_options(a))
    )


def _add_list(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "list", help="the shipped scenarios", description="List the shipped scenarios."
    )
    cmd.set_defaults(handler=lambda a: app.list_scenarios())


def _nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a non-negative finite number")
    return value


def _positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive integer")
    return int(text)


def _nonnegative_int(text: str) -> int:
    if not text.isdigit():
        raise argparse.ArgumentTypeError(f"{text!r} must be a non-negative integer")
    return int(text)


# validate.crosscheck.EFFECTS, written out: that package imports MuJoCo and Pinocchio,
# which the parser must not (tests/test_crosscheck_input.py holds the two equal).
CROSSCHECK_EFFECTS = (
    "contacts", "constraints", "gravcomp", "fluid", "damping", "springs", "armature", "gravity",
)  # fmt: skip


def _add_crosscheck(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "crosscheck",
        help="MuJoCo's mj_inverse vs Pinocchio's RNEA on any MJCF or URDF, the gap explained",
        description="Compare MuJoCo's inverse dynamics with Pinocchio's RNEA on seeded random "
        "states, report the gap's max and percentiles, and attribute it by switching "
        "contacts, constraints, damping, springs, armature and gravity off in turn. Exit 0 "
        "when the libraries agree or every gap is explained, 1 when a gap remains.",
    )
    source = cmd.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "model", nargs="*", type=Path, default=[], metavar="PATH",
        help="MJCF or URDF file; several, or folders (searched for *.xml, *.urdf, *.mjcf), "
        "cross-check each into one summary",
    )  # fmt: skip
    source.add_argument(
        "--erd", metavar="NAME",
        help="a URDF of example-robot-data, e.g. double_pendulum_simple; 'list' prints the "
        "names, 'all' cross-checks every robot into one summary",
    )  # fmt: skip
    cmd.add_argument(
        "--against", type=Path, metavar="OTHER",
        help="the file Pinocchio loads instead of MODEL (e.g. the URDF MODEL was converted "
        "from): is it the same robot? joints matched by name",
    )  # fmt: skip
    cmd.add_argument(
        "--states", type=_positive_int, default=1000,
        help="random states, 1 to 1000000 (1000)",
    )  # fmt: skip
    cmd.add_argument(
        "--seed", type=_nonnegative_int, default=0, help="seed of the random states (0)"
    )
    cmd.add_argument(
        "--qd-max", type=_nonnegative_float, default=5.0, metavar="RAD_S",
        help="joint speeds uniform in [-RAD_S, RAD_S], RAD_S <= 1000 (5 rad/s)",
    )  # fmt: skip
    cmd.add_argument(
        "--qdd-max", type=_nonnegative_float, default=20.0, metavar="RAD_S2",
        help="joint accelerations uniform in [-RAD_S2, RAD_S2], RAD_S2 <= 1e+06 (20 rad/s^2)",
    )  # fmt: skip
    cmd.add_argument(
        "--atol", type=_nonnegative_float, default=tolerances.CROSSCHECK_ATOL,
        help=f"absolute bound [N*m] ({tolerances.CROSSCHECK_ATOL:g})",
    )  # fmt: skip
    cmd.add_argument(
        "--rtol", type=_nonnegative_float, default=None,
        help=f"relative bound in [0, 1), times the largest torque "
        f"({tolerances.CROSSCHECK_RTOL:g}; with --against {tolerances.CROSSCHECK_RTOL_WRITTEN:g}, "
        f"from the {tolerances.DIGITS_WRITTEN} significant digits a converter writes)",
    )  # fmt: skip
    cmd.add_argument("--strict", action="store_true", help="also fail unless they agree as loaded")
    cmd.add_argument(
        "--allow", action="append", default=[], metavar="EFFECT",
        choices=CROSSCHECK_EFFECTS,
        help="an effect the model means to have (repeatable); implies --strict: every "
        "effect that explains part of the gap must then be allowed",
    )  # fmt: skip
    cmd.add_argument(
        "--package-dir", type=Path, action="append", default=[], metavar="DIR",
        help="folder holding the ROS packages of a URDF's package:// paths (repeatable)",
    )  # fmt: skip
    cmd.add_argument(
        "--jobs", type=_positive_int, default=1, metavar="N",
        help="with several PATHs or --erd all: models cross-checked at once, in N processes (1)",
    )  # fmt: skip
    _add_output_options(cmd, default_json="crosscheck-MODEL.json", report=True)
    one = lambda a: len(a.model) == 1 and not a.model[0].is_dir()  # noqa: E731
    cmd.set_defaults(
        handler=lambda a: app.crosscheck(
            a.model[0] if one(a) else None, paths=() if one(a) else tuple(a.model),
            jobs=a.jobs, erd_name=a.erd, states=a.states, seed=a.seed, qd_max=a.qd_max,
            qdd_max=a.qdd_max, atol=a.atol, rtol=a.rtol,
            allow=tuple(a.allow) if a.strict or a.allow else None,
            package_dirs=tuple(a.package_dir), out=a.out, json_path=a.json,
            report=not a.no_report, command=a.command_line, against=a.against,
            summary=a.summary,
        )
    )  # fmt: skip


def _add_convergence(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "convergence",
        help="observed order of accuracy of six ways of simulating Example 3A",
        description="Run Example 3A at dt = 25, 20, 10, 5, 2.5, 1, 0.5, 0.25 ms with MuJoCo's "
        "Euler, implicitfast and RK4 (torques held at step starts or midpoints, or set at each RK4 "
        "stage by mjcb_control) and the harness's reference RK4; fit the observed orders, "
        "check them against theory; write the JSON results and their page.",
    )
    _add_arm_options(cmd, default_model="the shipped models/twolink.xml")
    cmd.add_argument(
        "--engine", choices=("mujoco", "warp"), default="mujoco",
        help="mujoco (MuJoCo C, float64; default) or warp (MuJoCo Warp, float32, needs pip "
        "install '.[warp]'): on warp the four held-control variants, batched over worlds",
    )  # fmt: skip
    _add_output_options(cmd, default_json="convergence.json", report=True)
    cmd.set_defaults(
        handler=lambda a: app.convergence(
            model=a.model, elbow=a.elbow, out=a.out, json_path=a.json, engine=a.engine,
            report=not a.no_report, command=a.command_line, summary=a.summary,
        )
    )  # fmt: skip


def _add_compare(commands: argparse._SubParsersAction) -> None:
    cmd = commands.add_parser(
        "compare",
        help="two results files of one command, check by check: what changed and what moved",
        description="Compare two results files of the same command (e.g. a run under two "
        "MuJoCo releases): every check's verdict, value and tolerance, and the headline "
        "numbers, each number against its own round-off bound; the versions and model "
        "hashes side by side. Exit 0 when the evidence is the same, 1 when a verdict changed "
        "or a number moved beyond its bound, 2 when the files cannot be compared.",
    )
    cmd.add_argument("a", type=Path, metavar="A.json", help="a results file")
    cmd.add_argument("b", type=Path, metavar="B.json", help="a results file of the same command")
    cmd.add_argument(
        "--json", type=Path, metavar="PATH",
        help="also write the comparison as JSON to PATH; '-' prints it instead of the text",
    )  # fmt: skip
    cmd.add_argument(
        "--summary", action="store_true",
        help="print only the rows that differ and the verdict",
    )  # fmt: skip
    cmd.set_defaults(handler=lambda a: app.compare(a.a, a.b, json_path=a.json, summary=a.summary))


def _scenario_options(args: argparse.Namespace) -> dict[str, Any]:
    """The options of every command that runs a scenario, as app's functions take them."""
    return {
        "model": args.model, "elbow": args.elbow, "dt": args.dt,
        "integrator": args.integrator, "out": args.out, "json_path": args.json,
        "report": not args.no_report, "command": args.command_line,
        "summary": args.summary,
    }  # fmt: skip


def _run_options(args: argparse.Namespace) -> dict[str, Any]:
    """The options of `example3a` and `run`, as app.run_scenario takes them."""
    return {**_scenario_options(args), "series_path": args.series, "engine": args.engine}


def main(argv: Sequence[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.command_line = shlex.join(["python", "-m", "validate", *argv])  # for provenance
    try:
        return int(args.handler(args))
    except ValidateError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ImportError as exc:
        # An engine library that will not load (missing, or a binary that does not fit this
        # machine) is an install to mend, not a failed check; the harness's own modules are
        # never this case, so their import errors stay tracebacks.
        if (exc.name or "").partition(".")[0] == "validate":
            raise
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        print(
            f"error: {exc.name or 'a library'} could not be imported ({first}): reinstall in "
            "a fresh venv as the README's Quickstart says",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
