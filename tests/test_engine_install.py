"""An engine that cannot run is refused before anything is read or written: exit 2, one
line, no traceback. These run without the warp extra: the installed versions and the
imports are replaced, so each refusal is tested on every install."""

from __future__ import annotations

import builtins
import importlib.metadata
import subprocess
import sys
import tomllib
from typing import Any

import pytest
from helpers import ROOT

from validate.__main__ import main
from validate.engines import mujoco_warp


@pytest.mark.parametrize(
    ("mujoco_version", "warp_version", "matched"),
    [
        ("4.2.0", "4.2.0", True),
        ("4.0.1", "4.0.0", True),  # a patch release of MuJoCo keeps the model's layout
        ("4.2.0", "4.0.0", False),  # put_model: no attribute 'nefm0dof'
        ("4.0.1", "4.2.0", False),
        ("5.0.0", "4.0.0", False),
    ],
)
def test_a_pair_is_matched_by_its_release(mujoco_version, warp_version, matched) -> None:
    said = mujoco_warp.version_mismatch(mujoco_version, warp_version)
    assert (said is None) == matched
    if not matched:
        assert f"mujoco {mujoco_version}" in said and f"mujoco-warp {warp_version}" in said
        assert "pip install" in said


def test_the_fix_installs_the_extras_pinned_pair() -> None:
    # The command is read from the installed package's metadata; the pins are
    # pyproject.toml's warp extra.
    command = mujoco_warp.tested_pair_install()
    pins = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"][
        "warp"
    ]
    assert {p.split("==")[0] for p in pins} == {"mujoco", "mujoco-warp", "warp-lang"}
    by_name = sorted(pins, key=lambda p: p.split("==")[0])
    assert command == "pip install " + " ".join(f"'{p}'" for p in by_name)
    assert command.index("'mujoco==") < command.index("'mujoco-warp==")


def _installed(monkeypatch: pytest.MonkeyPatch, versions: dict[str, str]) -> None:
    """Makes importlib.metadata report `versions` (and nothing else) for the warp pair."""
    real = importlib.metadata.version

    def version(name: str) -> str:
        if name in ("mujoco-warp", "warp-lang"):
            if name not in versions:
                raise importlib.metadata.PackageNotFoundError(name)
            return versions[name]
        return real(name)

    monkeypatch.setattr(importlib.metadata, "version", version)


@pytest.mark.parametrize("command", [["example3a"], ["engines", "example3a"]])
def test_a_mismatched_pair_exits_2_naming_both_versions(
    monkeypatch, tmp_path, capsys, command
) -> None:
    import mujoco

    _installed(monkeypatch, {"mujoco-warp": "4.0.0", "warp-lang": "1.20.1"})
    monkeypatch.setattr(mujoco, "__version__", "4.2.0")
    engine = ["--engine", "warp"] if command == ["example3a"] else []
    code = main([*command, *engine, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "mujoco 4.2.0" in err and "mujoco-warp 4.0.0" in err and "pip install" in err
    assert list(tmp_path.iterdir()) == [], "nothing written"


def test_an_engine_that_fails_to_start_exits_2_with_its_reason(
    monkeypatch, tmp_path, capsys
) -> None:
    import mujoco

    _installed(monkeypatch, {"mujoco-warp": mujoco.__version__, "warp-lang": "1.20.1"})
    real_import = builtins.__import__

    def failing_import(name: str, *args: Any, **kwargs: Any) -> Any:
        if name == "warp" or name.startswith("warp."):
            raise OSError("libwarp.so: cannot open shared object file")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", failing_import)
    code = main(["example3a", "--engine", "warp", "--out", str(tmp_path), "--no-report"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "MuJoCo Warp could not start" in err and "libwarp.so" in err


def test_a_model_warp_cannot_take_is_refused_with_the_reason(monkeypatch) -> None:
    class NoPut:
        @staticmethod
        def put_model(model: Any) -> Any:
            raise AttributeError("'MjModel' object has no attribute 'nefm0dof'")

    with pytest.raises(mujoco_warp.ValidateError, match="nefm0dof"):
        mujoco_warp._put_model(NoPut, object())


def test_an_engine_library_that_will_not_import_exits_2(tmp_path) -> None:
    # In a fresh process where `import pinocchio` fails (None in sys.modules makes it
    # raise ImportError, as a library that will not load does).
    script = (
        "import sys; sys.modules['pinocchio'] = None\n"
        "from validate.__main__ import main\n"
        "sys.exit(main(['crosscheck', '--erd', 'double_pendulum_simple', '--out', "
        f"{str(tmp_path)!r}]))"
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert "pinocchio could not be imported" in done.stderr
    assert list(tmp_path.iterdir()) == [], "nothing written"
