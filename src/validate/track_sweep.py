"""`track --erd all`: every fixed-base serial arm of example-robot-data, each with its
default task (:mod:`validate.task.track`), one row each: PASS, FAIL with the first
failing check, or REFUSED with the reason.

An arm, by rule: Pinocchio reads its URDF with at least two joints, and the chain to its
deepest joint holds all of them but at most GRIPPER_JOINTS (a gripper's fingers branch
off the chain). Legged robots, humanoids, hands and flying bases are trees: not swept.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace
from pathlib import Path

from validate import track
from validate.crosscheck import erd
from validate.engines import pinocchio_robot
from validate.errors import ValidateError
from validate.provenance import Environment, environment, sha256
from validate.task.track import Track

GRIPPER_JOINTS = 2


@dataclass(frozen=True)
class TrackRow:
    """One arm's outcome. `max_error_m` and `observed_order` are None when refused."""

    robot: str
    verdict: str
    max_error_m: float | None
    observed_order: float | None
    detail: str


@dataclass(frozen=True)
class TrackSweep:
    """Every arm's row, and the URDFs not swept (not serial arms, or unreadable)."""

    rows: tuple[TrackRow, ...]
    not_arms: tuple[str, ...]
    environment: Environment

    @property
    def counts(self) -> dict[str, int]:
        """How many rows have each verdict, PASS, FAIL and REFUSED."""
        return {v: sum(r.verdict == v for r in self.rows) for v in ("PASS", "FAIL", "REFUSED")}

    @property
    def passed(self) -> bool:
        """No arm failed (a refusal is a task the arm cannot do, not a failed check)."""
        return all(r.verdict != "FAIL" for r in self.rows)

    def json_fields(self) -> dict[str, object]:
        return {
            "command": "track",
            "sweep": "erd all",
            "rows": self.rows,
            "not_arms": self.not_arms,
            "environment": self.environment,
            "passed": self.passed,
        }


def arms() -> tuple[dict[str, Path], tuple[str, ...]]:
    """(the arms, name -> URDF; the other URDFs' names), by the module's rule."""
    found: dict[str, Path] = {}
    others: list[str] = []
    for name, path in sorted(erd.models().items()):
        try:
            ok = pinocchio_robot.is_serial_arm(path, gripper_joints=GRIPPER_JOINTS)
        except ValidateError:
            ok = False
        if ok:
            found[name] = path
        else:
            others.append(name)
    return found, tuple(others)


def sweep() -> TrackSweep:
    """Runs each arm's default task."""
    found, others = arms()
    rows, hashes = [], []
    for name, urdf in found.items():
        hashes.append(sha256(urdf))
        try:
            r = track.run(Track(robot=name), urdf=urdf)
        except ValidateError as exc:
            rows.append(TrackRow(name, "REFUSED", None, None, str(exc)))
            continue
        failed = [c for c in r.checks if not c.passed]
        detail = (
            f"{failed[0].name}: {failed[0].detail}"
            if failed
            else f"frame {r.settings.frame}, {r.settings.equations} by "
            f"{len(r.settings.active)} joints"
        )
        rows.append(
            TrackRow(
                name,
                "FAIL" if failed else "PASS",
                r.max_error_m,
                r.refinement.observed_order,
                detail,
            )
        )
    # The robots folder as the model: the sha256 of the rows' URDF hashes, in order.
    digest = hashlib.sha256("".join(sha for sha in hashes).encode()).hexdigest()
    first = next(iter(found.values()))
    env = replace(environment(first), model_path=str(erd.robots_dir()), model_sha256=digest)
    return TrackSweep(tuple(rows), others, env)
