"""Committed notebooks: clean, parameters cell first, named NN_verb_noun."""

from __future__ import annotations

import ast
import re

import nbformat
import pytest

from cracklib.pipeline import paths
from cracklib.pipeline.suite import REPORT_NOTEBOOK, list_notebooks

NOTEBOOKS = list_notebooks()


def test_there_are_notebooks():
    assert NOTEBOOKS


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_committed_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{path.name}: a cell has outputs"
            assert cell.execution_count is None, f"{path.name}: a cell has an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_parameters_cell_first(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    first = code[0]
    assert "parameters" in first.metadata.get("tags", []), f"{path.name}: first code cell untagged"
    tree = ast.parse(first.source)
    names = set()
    for node in tree.body:
        # Only annotated literals: nothing derived lives in the parameters cell.
        assert isinstance(node, ast.AnnAssign), f"{path.name}: {ast.unparse(node)}"
        assert isinstance(node.value, ast.Constant), f"{path.name}: {ast.unparse(node)}"
        names.add(node.target.id)
    import papermill as pm

    declared = pm.inspect_notebook(str(path))
    assert set(declared) == names
    for name, spec in declared.items():
        assert spec["help"], f"{path.name}: parameter {name!r} has no help comment"
    assert {"seed", "profile", "run_dir"} <= names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_named_with_gaps(path):
    # NN_verb_noun; the report notebook's name (90_report) is fixed by its issue.
    assert re.match(r"^\d0_[a-z]+(_[a-z0-9]+)+\.ipynb$", path.name) or path.stem == REPORT_NOTEBOOK


ANALYSIS = ("40_feature_extraction", "50_model_training", "70_geometry_mre")


@pytest.mark.parametrize("name", ANALYSIS)
def test_analysis_notebooks_take_a_data_source(name):
    import papermill as pm

    declared = pm.inspect_notebook(str(paths.NOTEBOOKS / f"{name}.ipynb"))
    assert declared["data_source"]["default"] == '"emulator"'
    assert "train_setup" in declared


@pytest.mark.parametrize("path", sorted((paths.NOTEBOOKS / "grids").glob("*.yaml")), ids=str)
def test_example_grids_are_valid(path):
    from cracklib.pipeline.batch import expand_grid, load_grid

    spec = load_grid(path)
    assert expand_grid(spec["grid"])
