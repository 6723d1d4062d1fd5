"""`crosscheck PATH...` (issue 19 item 7): files and folders, searched recursively, into one
JSON and one page; --jobs N gives the rows --jobs 1 gives."""

from __future__ import annotations

import json
import shutil
from dataclasses import replace
from pathlib import Path

import pytest

from validate.__main__ import main
from validate.crosscheck import sweep
from validate.errors import ValidateError

DATA = Path(__file__).parent / "data"


def _corpus(tmp_path: Path) -> Path:
    folder = tmp_path / "corpus"
    shutil.copytree(DATA / "cautions", folder / "cautions")
    shutil.copytree(DATA / "dm_control", folder / "dm_control")
    (folder / "notes.txt").write_text("not a model")
    (folder / "asset.xml").write_text("<texture name='t'/>")  # an XML that is no model
    return folder


def test_a_folder_is_searched_and_its_rows_named_from_it(tmp_path) -> None:
    root, models = sweep.model_files([_corpus(tmp_path)])
    assert root == tmp_path / "corpus"
    assert "cautions/siblings.xml" in models and "dm_control/hopper.xml" in models
    assert "notes.txt" not in models and "asset.xml" in models


def test_symlinked_folders_are_followed_and_cycles_cut(tmp_path) -> None:
    """A link to a folder elsewhere is searched; a link back up the tree is not a loop,
    and a folder reached twice is listed once."""
    outside = tmp_path / "elsewhere"
    shutil.copytree(DATA / "dm_control", outside)
    folder = tmp_path / "corpus"
    (folder / "models").mkdir(parents=True)
    (folder / "models" / "linked").symlink_to(outside, target_is_directory=True)
    (folder / "models" / "up").symlink_to(folder, target_is_directory=True)  # a cycle
    (folder / "again").symlink_to(outside, target_is_directory=True)  # the same folder twice
    root, models = sweep.model_files([folder])
    assert root == folder
    hopper = [name for name in models if name.endswith("hopper.xml")]
    assert hopper == ["again/hopper.xml"], sorted(models)
    assert all(path.is_file() for path in models.values())
    assert len(models) == len({path.resolve() for path in models.values()})


def test_jobs_give_the_rows_one_process_gives(tmp_path) -> None:
    root, models = sweep.model_files([_corpus(tmp_path)])
    one = sweep.sweep(models=models, root=root, jobs=1, n=20)
    two = sweep.sweep(models=models, root=root, jobs=2, n=20)
    timeless = [[replace(r, seconds=0.0) for r in s.rows] for s in (one, two)]
    assert json.dumps(timeless[0], default=str) == json.dumps(timeless[1], default=str)
    assert one.environment.model_sha256 == two.environment.model_sha256
    asset = next(r for r in one.rows if r.robot == "asset.xml")
    assert asset.verdict == "REFUSED" and "root element <texture>" in asset.reason


def test_cli_writes_one_json_and_one_page_and_exits_1_on_a_fail(tmp_path, capsys) -> None:
    folder = _corpus(tmp_path)
    out = tmp_path / "out"
    code = main(["crosscheck", str(folder), "--states", "20", "--jobs", "2", "--out", str(out)])
    assert code == 1  # dm_control's cheetah: settotalmass, a real parser difference
    doc = json.loads((out / "crosscheck-sweep.json").read_text())
    verdicts = {r["robot"]: r["verdict"] for r in doc["rows"]}
    assert verdicts["dm_control/cheetah.xml"] == "FAIL"
    assert verdicts["dm_control/hopper.xml"] == "PASS"
    assert doc["source"] == str(folder)
    page = (out / "crosscheck-sweep.html").read_text("utf-8")
    assert 'data-robot="cautions/siblings.xml"' in page and "collides with itself" in page
    assert "collides with itself" in capsys.readouterr().out


def test_several_files_pass_and_exit_0(tmp_path) -> None:
    files = [str(DATA / "cautions" / "siblings.xml"), str(DATA / "dm_control" / "hopper.xml")]
    assert main(["crosscheck", *files, "--states", "20", "--out", str(tmp_path)]) == 0
    doc = json.loads((tmp_path / "crosscheck-sweep.json").read_text())
    assert [r["robot"] for r in doc["rows"]] == ["cautions/siblings.xml", "dm_control/hopper.xml"]


@pytest.mark.parametrize(
    "args",
    [["nowhere"], ["EMPTY"], ["A", "B", "--against", "A"], ["A", "B", "--jobs", "0"]],
    ids=["missing", "no-model-file", "against-with-several", "jobs-0"],
)
def test_bad_paths_exit_2_before_any_output(tmp_path, args, capsys) -> None:
    (tmp_path / "EMPTY").mkdir()
    a, b = DATA / "cautions" / "siblings.xml", DATA / "cautions" / "sunk.xml"
    names = {"A": str(a), "B": str(b), "EMPTY": str(tmp_path / "EMPTY")}
    argv = [names.get(x, str(tmp_path / x) if x == "nowhere" else x) for x in args]
    out = tmp_path / "out"
    try:
        code = main(["crosscheck", *argv, "--states", "5", "--out", str(out)])
    except SystemExit as exc:  # argparse's refusal of --jobs 0
        code = exc.code
    assert code == 2
    assert capsys.readouterr().err.count("\n") == 1
    assert not out.exists() or not any(out.iterdir())


def test_model_files_refuses_a_missing_path(tmp_path) -> None:
    with pytest.raises(ValidateError, match="does not exist"):
        sweep.model_files([tmp_path / "nowhere"])
