"""The package's layers: imports point one way, no cycles, no module over 400 lines.

Read from the source with `ast`, so an import inside a function counts as much as one at
the top of a module.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "validate"
# Lowest first: a module may import its own layer and the layers before it, never later
# ones. Only `engines` imports MuJoCo or Pinocchio.
LAYERS = (
    ("errors", "arrays", "provenance", "outputs", "progress"),
    ("arm",),
    ("task",),
    ("engines",),
    ("robot",),
    ("checks",),
    ("results", "compare", "track_results"),
    ("pipeline", "crosscheck", "sidebyside", "track", "track_sweep"),
    ("render",),
    ("app", "testing"),
    ("__main__", "cli_track"),
)
MAX_LINES = 400


def _layer(module: str) -> int:
    top = module.split(".")[1] if module.count(".") else ""
    for k, names in enumerate(LAYERS):
        if top in names:
            return k
    raise AssertionError(f"module {module} is in no layer; add its package to LAYERS")


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(SRC.rglob("*.py")):
        parts = path.relative_to(SRC.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


def _imports(path: Path) -> set[str]:
    """The validate modules (and the engines) a file imports, anywhere in it."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text("utf-8"))):
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}
    modules = _modules()
    return {name for name in found if name in modules or name.split(".")[0] in ENGINE_PACKAGES}


# The physics libraries: only validate.engines imports them, and of MuJoCo Warp's (the
# optional extra) only validate.engines.mujoco_warp, so the rest runs without it.
ENGINE_PACKAGES = ("mujoco", "pinocchio", "warp", "mujoco_warp")
WARP_PACKAGES = ("warp", "mujoco_warp")
WARP_MODULE = "validate.engines.mujoco_warp"


MODULES = _modules()


@pytest.mark.parametrize("module", [m for m in MODULES if m != "validate"])
def test_imports_point_down_the_layers(module: str) -> None:
    here = _layer(module)
    for imported in _imports(MODULES[module]):
        if imported.split(".")[0] in ENGINE_PACKAGES:
            assert module.startswith("validate.engines"), f"{module} imports {imported}"
            if imported.split(".")[0] in WARP_PACKAGES:
                assert module == WARP_MODULE, f"{module} imports {imported}"
            continue
        if imported == "validate":
            continue
        assert _layer(imported) <= here, (
            f"{module} (layer {LAYERS[here]}) imports {imported} (layer "
            f"{LAYERS[_layer(imported)]}), which sits above it"
        )


def test_no_import_cycle() -> None:
    graph = {m: {i for i in _imports(p) if i in MODULES and i != m} for m, p in MODULES.items()}
    # A package imports its own modules to re-export them: that is no cycle of concepts.
    for m in graph:
        graph[m] = {i for i in graph[m] if not (MODULES[m].name == "__init__.py" and
                                                 i.startswith(m + "."))}  # fmt: skip
    state: dict[str, int] = {}

    def visit(m: str, trail: list[str]) -> None:
        state[m] = 1
        for n in sorted(graph[m]):
            assert state.get(n) != 1, f"import cycle: {' -> '.join([*trail, m, n])}"
            if n not in state:
                visit(n, [*trail, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])


@pytest.mark.parametrize("module", sorted(MODULES))
def test_module_is_at_most_400_lines(module: str) -> None:
    lines = len(MODULES[module].read_text("utf-8").splitlines())
    assert lines <= MAX_LINES, f"{module} has {lines} lines; split it by concept"


@pytest.mark.parametrize("module", ["validate.results", "validate.render.html", "validate.app"])
def test_reading_results_loads_no_engine(module: str) -> None:
    """The report and the CLI's start read results without importing MuJoCo or Pinocchio
    (Pinocchio alone costs a few hundred ms a command that does not need it)."""
    engines = "('mujoco', 'pinocchio', 'warp', 'mujoco_warp')"
    code = f"import sys, {module}; print(sorted(m for m in {engines} if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", f"{module} imports {done.stdout.strip()}"
