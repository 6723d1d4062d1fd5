"""Item 6: what the cross-check costs beside one plain pass of the engines it compares.

`python -m validate crosscheck --erd talos_reduced --states 20000` (a fresh process:
start-up, loading, the attribution's passes, localization, JSON and page), and
`crosscheck.run` on the same robot and states in this process, against one plain
Python pass over the same states: one MjData, `mj_inverse` state by state reading
`qfrc_inverse`, then `pin.rnea` state by state (target: the command <= 2x the pass).
Then `crosscheck --erd all`, every robot of example-robot-data at the default states,
in a fresh process (target <= 3 minutes).

The plain pass loads the robot as the cross-check does (the meshes MuJoCo cannot read
or refuses dropped) and draws the same seeded states; its largest |tau_MuJoCo - tau_RNEA| must be
the cross-check's largest gap as loaded, bit for bit.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
from bench_common import Record, consistency, figure, interleaved, ratio, target

from validate import crosscheck
from validate.crosscheck import erd, meshes
from validate.crosscheck.states import QD_MAX, QDD_MAX, STATES, sample_range, sample_states
from validate.engines import mujoco_model, pinocchio_model

ROBOT = "talos_reduced"
TARGET_RATIO = 2.0
TARGET_SWEEP_SECONDS = 180.0


def _plain_pass(path: Path, n: int):
    """The plain pass over the cross-check's states, and the states' joint names."""
    mj = meshes.load(path, package_dirs=erd.package_dirs()).model
    pm = pinocchio_model.load(path, fmt="urdf")
    joints = mujoco_model.joints(mj)
    q, qd, qdd = sample_states(
        [sample_range(j) for j in joints], n=n, seed=0, qd_max=QD_MAX, qdd_max=QDD_MAX
    )
    where = pinocchio_model.layout(pm)
    if pm.nq != pm.nv:
        raise RuntimeError(f"{path}: the plain pass takes revolute and prismatic joints only")
    # Pinocchio's coordinate i is MuJoCo's column order[i].
    order = np.argsort([where[j.name].idx_v for j in joints])
    pq, pqd, pqdd = q[:, order], qd[:, order], qdd[:, order]

    def run() -> tuple[np.ndarray, np.ndarray]:
        data = mujoco.MjData(mj)
        tau_mj = np.empty((n, mj.nv))
        for k in range(n):
            data.qpos[:] = q[k]
            data.qvel[:] = qd[k]
            data.qacc[:] = qdd[k]
            mujoco.mj_inverse(mj, data)
            tau_mj[k] = data.qfrc_inverse
        pdata = pm.createData()
        tau_pin = np.array([pin.rnea(pm, pdata, pq[k], pqd[k], pqdd[k]) for k in range(n)])
        back = np.empty_like(tau_pin)
        back[:, order] = tau_pin
        return tau_mj, back

    return run


def _command(args: list[str], cwd: Path):
    def run() -> None:
        # Exit 1 is a FAIL verdict of some robot; the time still counts.
        done = subprocess.run(
            [sys.executable, "-m", "validate", "crosscheck", *args, "--out", str(cwd)],
            cwd=cwd,
            capture_output=True,
            text=True,
            check=False,
        )
        if done.returncode not in (0, 1):
            raise RuntimeError(f"crosscheck {args} exited {done.returncode}: {done.stderr[-500:]}")

    return run


def cost(*, n: int, rounds: int, sweep_states: int) -> Record:
    """Item 6: the cross-check of ROBOT on n states vs the plain pass; the whole sweep."""
    path = erd.find(ROBOT)
    plain = _plain_pass(path, n)
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        samples = interleaved(
            {
                "plain_pass": plain,
                "crosscheck_in_process": lambda: crosscheck.run(path, n=n),
                "crosscheck_command": _command(["--erd", ROBOT, "--states", str(n)], cwd),
            },
            rounds=rounds,
            warmup=1 if rounds > 1 else 0,
        )
        sweep = interleaved(
            {"sweep_command": _command(["--erd", "all", "--states", str(sweep_states)], cwd)},
            rounds=1,
            warmup=0,
        )["sweep_command"]
        rows = json.loads((cwd / "crosscheck-erd-all.json").read_text("utf-8"))["rows"]
    tau_mj, tau_pin = plain()
    result = crosscheck.run(path, n=n)
    figures = {name: figure(s) for name, s in samples.items()} | {"sweep_command": figure(sweep)}
    base = figures["plain_pass"]["value"]
    command = figures["crosscheck_command"]["value"]
    in_process = figures["crosscheck_in_process"]["value"]
    verdicts = {v: sum(r["verdict"] == v for r in rows) for v in ("PASS", "FAIL", "REFUSED")}
    return {
        "title": f"crosscheck --erd {ROBOT} vs one plain mj_inverse + pin.rnea pass; the sweep",
        "size": {
            "robot": ROBOT,
            "states": n,
            "rounds": rounds,
            "sweep_states": sweep_states,
            "sweep_robots": len(rows),
            "sweep_verdicts": verdicts,
        },
        "figures": figures,
        "ratios": {
            "command_over_plain_pass": ratio(command, base, "crosscheck_command / plain_pass"),
            "in_process_over_plain_pass": ratio(
                in_process, base, "crosscheck_in_process / plain_pass"
            ),
        },
        "targets": [
            target("crosscheck_command / plain_pass", command / base, TARGET_RATIO, sense="<="),
            target(
                "sweep_command [s]",
                figures["sweep_command"]["value"],
                TARGET_SWEEP_SECONDS,
                sense="<=",
            ),
        ],
        "consistency": [
            consistency(
                "cross-check's largest gap as loaded vs the plain pass's",
                abs(result.plain.max - float(np.abs(tau_mj - tau_pin).max())),
                0.0,
                unit="N*m",
                reason="the same mj_inverse and RNEA on the same states: the cross-check's "
                "faster paths are bit for bit the plain ones",
            )
        ],
        "notes": [
            f"{n} states of {ROBOT}, {len(result.joints)} joints; the sweep at "
            f"{sweep_states} states a robot (the default is {STATES})"
        ],
    }
