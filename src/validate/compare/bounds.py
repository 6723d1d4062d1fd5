"""Each results file's own round-off bounds, by unit and by check, from the scales it
carries (validate.checks.tolerances_compare has the rules), and its headline numbers."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from validate.checks import tolerances_compare as rules
from validate.checks.check import CheckId, Tolerance, convergence_order_id
from validate.results import Command

Doc = dict[str, Any]


@dataclass(frozen=True)
class Number:
    """A headline number of a results file: its name (a JSON path), value and bound."""

    name: str
    value: float | None
    bound: Tolerance


def unit_bounds(doc: Doc, command: Command) -> dict[str, Tolerance]:
    """The round-off bound of a quantity in each unit the file carries a scale for."""
    found: dict[str, Tolerance] = {"relative": rules.RELATIVE_MOVE}
    if command is Command.RUN:
        refinement = doc["tracking"].get("refinement") or {}
        floors = [refinement.get("floor"), (doc.get("convergence") or {}).get("roundoff_floor_m")]
        if floors := [f for f in floors if f is not None]:
            found["m"] = rules.floor_move(max(floors), "m", "the tracking refinement's")
        energy = [r["floor"] for r in (doc.get("energy") or {}).get("refinements", [])]
        if energy:
            found["J"] = rules.floor_move(max(energy), "J", "the energy balance's")
        if terms := doc.get("terms"):
            found["N*m"] = rules.torque_move(terms["torque_scale_n_m"])
            found["kg*m^2"] = rules.mass_move(terms["mass_scale_kg_m2"])
    elif command is Command.CONVERGENCE:
        floor = doc["convergence"]["roundoff_floor_m"]
        found["m"] = rules.floor_move(floor, "m", "the convergence study's")
    elif command is Command.CROSSCHECK:
        found["N*m"] = rules.torque_move(doc["torque_scale"])
    return found


def check_bounds(doc: Doc, command: Command) -> dict[str, Tolerance]:
    """Bounds of particular checks, by name: the orders and the round trip."""
    found: dict[str, Tolerance] = {}
    if command is Command.RUN:
        found[CheckId.TRACKING_ORDER] = _refinement(doc["tracking"].get("refinement"))
        energy = [_refinement(r) for r in (doc.get("energy") or {}).get("refinements", [])]
        if energy:
            found[CheckId.ENERGY_ORDER] = max(energy, key=lambda t: t.value)
        if terms := doc.get("terms"):
            found[CheckId.ROUND_TRIP] = rules.torque_move(
                terms["torque_scale_n_m"], terms["mass_matrix_condition"]
            )
    if command in (Command.RUN, Command.CONVERGENCE) and doc.get("convergence"):
        for run, bound in _fits(doc["convergence"]):
            found[convergence_order_id(run["label"])] = bound
    return found


def _refinement(r: Doc | None) -> Tolerance:
    if r is None:
        return rules.TOLERANCE_SHARE_MOVE
    return rules.refinement_order_move(tuple(r["errors"]), r["floor"])


def _fits(study: Doc) -> Iterator[tuple[Doc, Tolerance]]:
    for run in study["runs"]:
        errors = tuple(float("nan") if e is None else e for e in run["max_error_m"])
        floor = study.get("roundoff_floor_m", 0.0)
        yield run, rules.fit_order_move(tuple(study["dts"]), errors, tuple(run["fitted"]), floor)


def numbers(doc: Doc, command: Command) -> list[Number]:
    """The headline numbers beyond the checks, each with its bound in this file."""
    units = unit_bounds(doc, command)
    share = rules.TOLERANCE_SHARE_MOVE
    out: list[Number] = []

    def add(name: str, value: Any, unit: str) -> None:
        out.append(Number(name, value, units.get(unit, share)))

    if command is Command.RUN:
        for key in ("max_error_m", "rms_error_m", "final_error_m", "max_cross_track_m",
                    "max_along_track_m"):  # fmt: skip
            add(f"tracking.{key}", doc["tracking"][key], "m")
        if r := doc["tracking"].get("refinement"):
            out.append(Number("tracking.refinement.observed_order", r["observed_order"],
                              _refinement(r)))  # fmt: skip
            add("tracking.refinement.extrapolated", r["extrapolated"], "m")
        for key in ("max_residual_point_mass_j", "max_residual_mujoco_j"):
            if doc.get("energy"):
                add(f"energy.{key}", doc["energy"][key], "J")
        if terms := doc.get("terms"):
            for key in ("torque_scale_n_m", "round_trip_n_m", "actuator_gap_n_m"):
                add(f"terms.{key}", terms[key], "N*m")
            add("terms.mass_scale_kg_m2", terms["mass_scale_kg_m2"], "kg*m^2")
        for key, value in doc["identified_arm"]["arm"].items():
            out.append(Number(f"identified_arm.arm.{key}", value, _relative(value)))
    if command in (Command.RUN, Command.CONVERGENCE) and doc.get("convergence"):
        study = doc["convergence"]
        for run, bound in _fits(study):
            out.append(Number(f"convergence {run['key']}: observed_order",
                              run["observed_order"], bound))  # fmt: skip
            for dt, e in zip(study["dts"], run["max_error_m"], strict=True):
                add(f"convergence {run['key']}: max_error_m at dt = {dt:g} s", e, "m")
    if command is Command.CROSSCHECK:
        for key, value in [*((f"{k}.max", doc[k]["max"]) for k in ("plain", "remaining",
                           "explained_gap")), ("torque_scale", doc["torque_scale"])]:  # fmt: skip
            # A gap of contact or constraint forces may exceed the RNEA torques' scale.
            scale = max(doc["torque_scale"], abs(value or 0.0))
            out.append(Number(key, value, rules.torque_move(scale)))
    return out


def _relative(value: float | None) -> Tolerance:
    r = rules.RELATIVE_MOVE
    scale = abs(value) if value is not None else 0.0
    return Tolerance(r.value * scale, "", f"{r.value:.2g} of the value: {r.reason}")


def row_numbers(row: Doc) -> list[Number]:
    """A sweep row's gaps [N*m], each with the cross-check's bound."""
    return [
        Number(key, row[key], rules.crosscheck_move(row[key] or 0.0))
        for key in ("largest_gap", "remaining")
    ]
