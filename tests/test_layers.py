"""The library's layers, read from the code's own imports (README, "Architecture").

The core (``vision``, ``planning``, ``tactile``, ``metrics``, ``types``, ``check``
and their small helpers) takes and returns arrays and small types; only
``cracklib.pipeline`` touches files, runs notebooks and caches. The emulator
produces recordings and images and never runs the pipeline. These tests read
every import statement (module level and inside functions) and fail when an
arrow points the wrong way.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Layer of each part of the code, lowest first.
LAYERS = {
    "cracklib.check": "base",
    "cracklib.progress": "base",
    "cracklib.types": "base",
    "cracklib._ndimage": "base",
    "cracklib._torch": "base",
    "cracklib.metrics": "core",
    "cracklib._matching": "core",
    "cracklib.vision": "core",
    "cracklib.planning": "core",
    "cracklib.tactile": "core",
    "cracklib.plotting": "core",
    "emulator": "emulator",
    "cracklib.pipeline": "pipeline",
    "cracklib.__main__": "pipeline",
}
#: Which layers each layer may import.
ALLOWED = {
    "base": {"base"},
    "core": {"base", "core"},
    "emulator": {"base", "core", "emulator"},
    "pipeline": {"base", "core", "emulator", "pipeline"},
}
#: The core packages stay apart from each other: vision, planning and tactile
#: meet only in the pipeline (types and metrics are shared).
APART = ("cracklib.vision", "cracklib.planning", "cracklib.tactile")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> list[tuple[int, str]]:
    """``(line, module)`` of every import in the file, ``from a import b`` as ``a.b``."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            out += [(node.lineno, f"{node.module}.{a.name}") for a in node.names]
    return out


def _layer_of(module: str) -> str | None:
    """The LAYERS key ``module`` falls under (longest prefix), None outside them."""
    best = None
    for prefix in LAYERS:
        if (module == prefix or module.startswith(prefix + ".")) and (
            best is None or len(prefix) > len(best)
        ):
            best = prefix
    return best


def _violations(module: str, imports: list[tuple[int, str]]) -> list[str]:
    """The imports of ``module`` that point up a layer or across the core packages."""
    here = _layer_of(module)
    wrong = []
    for line, target in imports:
        there = _layer_of(target)
        if there is None:
            continue  # not ours, or the package root (``from cracklib import __version__``)
        if LAYERS[there] not in ALLOWED[LAYERS[here]]:
            wrong.append(f"line {line}: {target} ({LAYERS[there]})")
        elif here in APART and there in APART and here != there:
            wrong.append(f"line {line}: {target} (vision, planning, tactile stay apart)")
    return wrong


#: Every module of the library and the emulator but the package root (the version only).
SOURCES = sorted(
    p for d in ("cracklib", "emulator") for p in (ROOT / d).rglob("*.py")
    if p != ROOT / "cracklib" / "__init__.py"
)  # fmt: skip


def test_every_module_has_a_layer():
    missing = [str(p.relative_to(ROOT)) for p in SOURCES if _layer_of(_module_name(p)) is None]
    assert not missing, f"add these modules to LAYERS: {missing}"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_imports_point_down(path):
    module = _module_name(path)
    wrong = _violations(module, _imports(path))
    assert not wrong, f"{module} ({LAYERS[_layer_of(module)]}) imports the wrong way: {wrong}"


@pytest.mark.parametrize(
    ("module", "code"),
    [
        ("cracklib.vision.graph", "def f():\n    from cracklib.pipeline import io\n"),
        ("cracklib.planning.route", "from cracklib.tactile.features import rf_features\n"),
        ("emulator.rig", "import cracklib.pipeline.online\n"),
        ("cracklib.check", "from cracklib.metrics import box_iou\n"),
    ],
)
def test_a_wrong_arrow_is_caught(tmp_path, module, code):
    """The rule can fail: lazy, direct and cross-package imports are all seen."""
    path = tmp_path / "probe.py"
    path.write_text(code)
    assert _violations(module, _imports(path))


def test_the_pipeline_may_use_everything(tmp_path):
    path = tmp_path / "probe.py"
    path.write_text("from cracklib import tactile, vision\nimport emulator.rig\n")
    assert _violations("cracklib.pipeline.online", _imports(path)) == []


#: Code outside the library that may use only cracklib's public names.
OUTSIDE = sorted((ROOT / "emulator").rglob("*.py"))


@pytest.mark.parametrize("path", OUTSIDE, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_emulator_uses_public_names_only(path):
    private = [
        f"line {line}: {module}"
        for line, module in _imports(path)
        if module.startswith("cracklib") and any(p.startswith("_") for p in module.split(".")[1:])
    ]
    assert not private, f"{path.relative_to(ROOT)} imports cracklib's private names: {private}"


@pytest.mark.parametrize("package", ["vision", "planning", "tactile", "pipeline"])
def test_every_submodule_is_listed_by_its_package(package):
    """``cracklib.<package>.<module>`` works as an attribute for every file of the package."""
    import importlib

    pkg = importlib.import_module(f"cracklib.{package}")
    files = sorted(
        p.stem for p in (ROOT / "cracklib" / package).glob("*.py") if p.stem != "__init__"
    )
    missing = [name for name in files if name not in pkg.__all__]
    assert not missing, f"cracklib.{package}.__all__ lacks {missing}"
    for name in files:
        assert getattr(pkg, name).__name__ == f"cracklib.{package}.{name}"
