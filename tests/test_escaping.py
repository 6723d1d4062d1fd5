"""Every string a user's files bring reaches every page as text, never as markup.

Models whose body, joint, site and actuator names and whose file names carry an `<img>`
tag, through the commands that write pages: the run page, the cross-check page (one
file and `--against`) and the sweep's page. The raw tag must appear nowhere in the HTML
(inline SVG figures included); its escaped form must, where the page shows the name.
"""

from __future__ import annotations

import re
from datetime import UTC, datetime
from pathlib import Path

import mujoco
import pytest
from test_crosscheck_bodies import VISUAL_MASS
from test_crosscheck_parity import URDF

from validate.__main__ import main
from validate.crosscheck import sweep
from validate.render import crosscheck_sweep

EVIL = "<img src=x onerror=alert(1)>"
ESCAPED = "&lt;img src=x onerror=alert(1)&gt;"
IN_XML = EVIL.replace("<", "&lt;").replace(">", "&gt;")  # as an XML attribute holds it
FILE = f"arm{EVIL}"


def _renamed(xml: str, names: tuple[str, ...]) -> str:
    """`xml` with each name="N" (and each joint="N", link="N" referring to it) as N
    followed by the tag."""
    for name in names:
        xml = re.sub(rf'\b(name|joint|link)="{name}"', rf'\1="{name}{IN_XML}"', xml)
    return xml


def assert_inert(page: str, *shown: str) -> None:
    """No tag of the names on `page`, and each of `shown` there as escaped text."""
    assert re.search(r"<img", page, re.IGNORECASE) is None, "raw markup on the page"
    assert "onerror=alert(1)>" not in page
    for name in shown:
        assert f"{name}{ESCAPED}" in page, f"{name}'s escaped name is not on the page"


def test_the_run_page_escapes_body_joint_actuator_and_file_names(
    model_path, tmp_path, capsys
) -> None:
    """A damped copy of the arm (it fails, so the details speak of the model) with every
    name it can rename carrying markup; the site must stay `end_effector`."""
    xml = model_path.read_text("utf-8").replace('damping="0"', 'damping="0.05"')
    hostile = tmp_path / f"{FILE}.xml"
    hostile.write_text(_renamed(xml, ("link1", "link2", "joint1", "joint2", "tau1", "tau2")))
    out = tmp_path / "out"
    assert main(["example3a", "--model", str(hostile), "--out", str(out)]) == 1
    capsys.readouterr()
    assert_inert((out / "example3a.html").read_text("utf-8"), "link1", "link2", "arm")


@pytest.fixture
def hostile_mjcf(tmp_path) -> Path:
    """VISUAL_MASS (a visual geom's mass the libraries read differently: the cart is
    named) with a site and an actuator, every name and the file's carrying markup."""
    xml = VISUAL_MASS.replace(
        "</worldbody>",
        '</worldbody><actuator><motor name="push" joint="slide"/></actuator>',
    ).replace('<body name="pole">', '<body name="pole"><site name="tip"/>')
    path = tmp_path / f"{FILE}.xml"
    path.write_text(_renamed(xml, ("cart", "pole", "slide", "hinge", "tip", "push")))
    return path


def test_the_crosscheck_page_escapes_the_models_names(hostile_mjcf, tmp_path, capsys) -> None:
    out = tmp_path / "out"
    assert main(["crosscheck", str(hostile_mjcf), "--states", "50", "--out", str(out)]) == 1
    capsys.readouterr()
    (page,) = out.glob("*.html")
    assert_inert(page.read_text("utf-8"), "cart", "slide", "hinge", "arm")


def test_the_against_page_escapes_both_files_names(tmp_path, capsys) -> None:
    """A URDF with markup in link and joint names, and MuJoCo's conversion of it with one
    link's mass 1 % off: the page names that link and both files."""
    urdf = tmp_path / f"{FILE}.urdf"
    urdf.write_text(_renamed(URDF, ("upper", "fore", "shoulder", "elbow")))
    mjcf = tmp_path / f"{FILE}.xml"
    mujoco.mj_saveLastXML(str(mjcf), mujoco.MjModel.from_xml_path(str(urdf)))
    text = mjcf.read_text("utf-8")
    assert text.count('mass="0.9"') == 1
    mjcf.write_text(text.replace('mass="0.9"', 'mass="0.909"'))
    out = tmp_path / "out"
    code = main(["crosscheck", str(mjcf), "--against", str(urdf), "--states", "50",
                 "--out", str(out)])  # fmt: skip
    assert code == 1, capsys.readouterr().out
    (page,) = out.glob("*.html")
    assert_inert(page.read_text("utf-8"), "fore", "shoulder", "elbow", "arm")


def test_the_sweep_page_escapes_robot_names_paths_and_reasons(
    hostile_mjcf, tmp_path, monkeypatch
) -> None:
    """Rows named with markup: a failing robot (its body difference named), one refused
    (no joints: its reason names its file)."""
    jointless = tmp_path / f"still{EVIL}.xml"
    jointless.write_text('<mujoco><worldbody><body><geom size="0.1"/></body></worldbody></mujoco>')
    files = {f"bad{EVIL}": hostile_mjcf, f"rigid{EVIL}": jointless}
    monkeypatch.setattr(sweep.erd, "find", files.__getitem__)
    s = sweep.sweep(list(files), n=30)
    assert [r.verdict for r in s.rows] == ["FAIL", "REFUSED"]
    page = crosscheck_sweep.page(
        s, tmp_path / "sweep.html", json_path=None, command=f"crosscheck {EVIL}",
        date=datetime.now(UTC),
    )  # fmt: skip
    assert_inert(page, "bad", "rigid", "cart", "still")
