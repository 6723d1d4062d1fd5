"""Item 6: what the cross-check costs beside one plain pass of the engines it compares.

`python -m validate crosscheck --erd talos_reduced --states 20000` (a fresh process:
start-up, loading, the attribution's passes, localization, JSON and page), and
`crosscheck.run` on the same robot and states in this process, against one plain
Python pass over the same states: one MjData, `mj_inverse` state by state reading
`qfrc_inverse`, then `pin.rnea` state by state (target: the command <= 2x the pass).
Then `crosscheck --erd all`, every robot of example-robot-data at the default states,
in a fresh process (target <= 3 minutes).

And issue 19's: `crosscheck` of a 20-dof model (a serial chain of hinges, written here)
at the default states with its page, against a plain load of the file by both libraries
plus one `mj_inverse` and one `pin.rnea` pass over the same states (target <= 1.5x):
both in fresh processes (interpreter start-up and imports in both; the command also
without its page, to show where the time goes), and in this process (`crosscheck.run`
plus the page's HTML against the load and the pass).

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
CHAIN_DOF = 20
TARGET_CHAIN_RATIO = 1.5  # issue 19: the cross-check and its page <= 1.5x the plain pass

# The plain pass of a fresh process: load the file in both libraries, one mj_inverse and
# one pin.rnea pass over the cross-check's states (argv: the file, the states' .npy).
_PLAIN_SCRIPT = """
import sys
import mujoco, numpy as np, pinocchio as pin
mj = mujoco.MjModel.from_xml_path(sys.argv[1])
pm = pin.buildModelFromMJCF(sys.argv[1])
q, qd, qdd = np.load(sys.argv[2])
data, pdata = mujoco.MjData(mj), pm.createData()
for k in range(len(q)):
    data.qpos[:], data.qvel[:], data.qacc[:] = q[k], qd[k], qdd[k]
    mujoco.mj_inverse(mj, data)
    pin.rnea(pm, pdata, q[k], qd[k], qdd[k])
"""


def chain_mjcf(dof: int) -> str:
    """A serial chain of `dof` hinges, axes turning through y, x, z, each link 0.1 m long
    with an <inertial> off its axis: no geoms, so no contacts; Pinocchio's MJCF parser
    and MuJoCo read the same bodies and the same joint order."""
    axes = ("0 1 0", "1 0 0", "0 0 1")
    body = ""
    for i in reversed(range(dof)):
        body = (
            f'<body name="l{i}" pos="0 0 {0.0 if i == 0 else -0.1}">'
            f'<joint name="j{i}" type="hinge" axis="{axes[i % 3]}" damping="0.01"/>'
            f'<inertial pos="0.01 0 -0.05" mass="{1.0 - 0.02 * i:g}" '
            f'diaginertia="0.002 0.003 0.001"/>{body}</body>'
        )
    return f'<mujoco model="chain{dof}"><worldbody>{body}</worldbody></mujoco>\n'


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


def _chain_variants(cwd: Path, n: int) -> dict[str, object]:
    """The 20-dof chain's variants: fresh processes and in this process."""
    from validate.render import crosscheck_page

    path = cwd / f"chain{CHAIN_DOF}.xml"
    path.write_text(chain_mjcf(CHAIN_DOF))
    states = np.array(
        sample_states([(-np.pi, np.pi)] * CHAIN_DOF, n=n, seed=0, qd_max=QD_MAX, qdd_max=QDD_MAX)
    )
    np.save(cwd / "chain_states.npy", states)

    def plain_process() -> None:
        subprocess.run(
            [sys.executable, "-c", _PLAIN_SCRIPT, str(path), str(cwd / "chain_states.npy")],
            check=True,
        )

    def plain_in_process() -> None:
        mj = mujoco.MjModel.from_xml_path(str(path))
        pm = pin.buildModelFromMJCF(str(path))
        data, pdata = mujoco.MjData(mj), pm.createData()
        for k in range(n):
            data.qpos[:], data.qvel[:], data.qacc[:] = states[0, k], states[1, k], states[2, k]
            mujoco.mj_inverse(mj, data)
            pin.rnea(pm, pdata, states[0, k], states[1, k], states[2, k])

    def in_process() -> None:
        page = cwd / "chain-in-process.html"
        page.write_text(crosscheck_page.page(crosscheck.run(path, n=n), page, json_path=None))

    return {
        "chain_plain_process": plain_process,
        "chain_command": _command([str(path), "--states", str(n)], cwd),
        # Where the command's time goes: the same without its page.
        "chain_command_no_page": _command([str(path), "--states", str(n), "--no-report"], cwd),
        "chain_plain_in_process": plain_in_process,
        "chain_crosscheck_in_process": in_process,
    }


def chain_cost(*, n: int = STATES, rounds: int) -> Record:
    """Issue 19's target: crosscheck of a 20-dof model with its page vs the plain pass."""
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        samples = interleaved(_chain_variants(cwd, n), rounds=rounds, warmup=1)
        passed = json.loads((cwd / f"crosscheck-chain{CHAIN_DOF}.json").read_text())["passed"]
    figures = {name: figure(s) for name, s in samples.items()}
    value = {name: f["value"] for name, f in figures.items()}
    command = value["chain_command"] / value["chain_plain_process"]
    in_process = value["chain_crosscheck_in_process"] / value["chain_plain_in_process"]
    return {
        "figures": figures,
        "ratios": {
            "chain_command_over_plain_process": ratio(
                value["chain_command"],
                value["chain_plain_process"],
                "chain_command / chain_plain_process",
            ),
            "chain_in_process_over_plain": ratio(
                value["chain_crosscheck_in_process"],
                value["chain_plain_in_process"],
                "chain_crosscheck_in_process / chain_plain_in_process",
            ),
        },
        "targets": [
            target("chain_command / chain_plain_process", command, TARGET_CHAIN_RATIO, sense="<="),
            target(
                "chain_crosscheck_in_process / chain_plain_in_process",
                in_process,
                TARGET_CHAIN_RATIO,
                sense="<=",
            ),
        ],
        "passed": passed,
    }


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
    chain = chain_cost(rounds=max(rounds, 3))
    tau_mj, tau_pin = plain()
    result = crosscheck.run(path, n=n)
    figures = {name: figure(s) for name, s in samples.items()} | {"sweep_command": figure(sweep)}
    figures |= chain["figures"]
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
            **chain["ratios"],
        },
        "targets": [
            target("crosscheck_command / plain_pass", command / base, TARGET_RATIO, sense="<="),
            target(
                "sweep_command [s]",
                figures["sweep_command"]["value"],
                TARGET_SWEEP_SECONDS,
                sense="<=",
            ),
            *chain["targets"],
        ],
        "consistency": [
            consistency(
                "cross-check's largest gap as loaded vs the plain pass's",
                abs(result.plain.max - float(np.abs(tau_mj - tau_pin).max())),
                0.0,
                unit="N*m",
                reason="the same mj_inverse and RNEA on the same states: the cross-check's "
                "faster paths are bit for bit the plain ones",
            ),
            consistency(
                f"the {CHAIN_DOF}-dof chain fails the cross-check",
                0.0 if chain["passed"] else 1.0,
                0.0,
                unit="",
                reason="both libraries read the chain's bodies and joints alike",
            ),
        ],
        "notes": [
            f"{n} states of {ROBOT}, {len(result.joints)} joints; the sweep at "
            f"{sweep_states} states a robot (the default is {STATES}); the {CHAIN_DOF}-dof "
            f"chain at {STATES} states, its page included"
        ],
    }
