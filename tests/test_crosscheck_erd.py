"""example-robot-data by name: every URDF reachable by a unique name (`--erd list`), and
xacro and SRDF files refused as what they are."""

from __future__ import annotations

import pytest

from validate import crosscheck
from validate.__main__ import main
from validate.crosscheck import erd
from validate.errors import ValidateError


def test_every_urdf_is_reachable_by_a_name() -> None:
    names = erd.models()
    every = set(erd.robots_dir().rglob("*.urdf"))
    assert set(names.values()) == every  # anymal_c's anymal.urdf too
    assert names["anymal"] != names["anymal_c_simple/anymal"]
    assert names["anymal_c_simple/anymal"].parts[-3] == "anymal_c_simple_description"


def test_erd_list_prints_the_names(capsys, tmp_path) -> None:
    assert main(["crosscheck", "--erd", "list", "--out", str(tmp_path / "o")]) == 0
    printed = capsys.readouterr().out.split()
    assert printed == sorted(erd.models()) and len(printed) == len(set(printed))
    assert "anymal_c_simple/anymal" in printed and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("name", "message"),
    [("robot.urdf.xacro", "is a xacro macro file"), ("robot.srdf", "is an SRDF")],
)
def test_xacro_and_srdf_are_refused_as_such(tmp_path, name, message) -> None:
    path = tmp_path / name
    path.write_text('<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"/>')
    with pytest.raises(ValidateError, match=message):
        crosscheck.run(path, n=1)
