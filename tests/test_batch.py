"""Batch runs over a parameter grid: local pool, Dask, resume, failures, the tables."""

from __future__ import annotations

import json

import pandas as pd
import pytest
import yaml

from cracklib.pipeline import batch
from cracklib.pipeline.cli import main
from tests.test_suite import make_notebook

PARAMS = 'seed: int = 1  # seed\nscale: float = 1.0  # a knob\nrun_dir: str = ""  # run folder'
BODY = """from cracklib.pipeline import io
if scale < 0:
    raise ValueError("negative scale")
io.write_results(run_dir, "10_first_step", {"seed": seed, "score": seed * scale,
                 "nested": {"n": 3}, "rows": [{"a": 1, "b": seed}, {"a": 2, "b": seed}]})"""


@pytest.fixture
def tiny(tmp_path):
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    make_notebook(nbs / "10_first_step.ipynb", PARAMS, BODY)
    make_notebook(nbs / "20_second_step.ipynb", 'seed: int = 1  # seed\nrun_dir: str = ""  # r',
                  "y = 2")  # fmt: skip
    return nbs, tmp_path / "reports"


def grid(**kw):
    doc = {"name": "g", "notebook": "10_first_step", "profile": "quick",
           "grid": {"seed": [0, 1], "scale": [1.0, 2.0]}}  # fmt: skip
    doc.update(kw)
    return doc


def test_expand_grid_order():
    pts = batch.expand_grid({"a": [1, 2], "b": ["x", "y", "z"]})
    assert len(pts) == 6 and pts[0] == {"a": 1, "b": "x"} and pts[-1] == {"a": 2, "b": "z"}


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"notebook": "99_nothing"}, "'notebook' must be one of 10_first_step, 20_second_step"),
        ({"profile": "fast"}, "'profile' must be one of quick, paper"),
        ({"grid": {}}, "'grid' must be a non-empty mapping"),
        ({"grid": {"seed": 3}}, r"grid\['seed'\] must be a non-empty list"),
        ({"grid": {"sed": [1]}}, "sed is not a parameter of '10_first_step'"),
        ({"parameters": {"seed": 1}}, "seed set both in 'parameters' and in 'grid'"),
        ({"grid": {"run_dir": ["x"]}}, "'run_dir' is set by the batch runner"),
        ({"colour": "red"}, "unknown key"),
        ({"name": "a/b"}, "'name' must be letters"),
    ],
)
def test_bad_grids(tiny, change, message):
    nbs, _ = tiny
    with pytest.raises(ValueError, match=message):
        batch.check_grid(grid(**change), notebooks_dir=nbs)


def test_grid_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="grid file not found"):
        batch.load_grid(tmp_path / "none.yaml")
    (tmp_path / "g.yaml").write_text("grid: [1, 2\n")
    with pytest.raises(ValueError, match="g.yaml: not valid YAML"):
        batch.load_grid(tmp_path / "g.yaml")


@pytest.mark.slow
def test_local_pool_tables_resume_and_failure(tiny):
    nbs, reports = tiny
    res = batch.run_batch(grid(), workers=2, reports_dir=reports, notebooks_dir=nbs,
                          progress=False)  # fmt: skip
    assert [p["status"] for p in res.points] == ["ok"] * 4
    table = pd.read_csv(res.folder / "table.csv")
    assert list(table["seed"]) == [0, 0, 1, 1] and list(table["scale"]) == [1.0, 2.0, 1.0, 2.0]
    assert list(table["10_first_step.score"]) == [0.0, 0.0, 1.0, 2.0]
    assert list(table["10_first_step.nested.n"]) == [3] * 4
    long = pd.read_csv(res.folder / "tables" / "10_first_step.rows.csv")
    assert len(long) == 8 and {"point", "seed", "scale", "a", "b"} <= set(long.columns)
    assert (long["b"] == long["seed"]).all()
    for p in res.points:  # one folder per point, each a complete run
        assert (res.folder / p["id"] / "10_first_step.ipynb").is_file()
    # Run again: every point is done, nothing re-runs, the table is rebuilt whole.
    again = batch.run_batch(grid(), workers=2, reports_dir=reports, notebooks_dir=nbs,
                            progress=False)  # fmt: skip
    assert [p["status"] for p in again.points] == ["ok"] * 4
    assert all(p["reused"] for p in again.points) and not any(p["reused"] for p in res.points)
    assert [p["seconds"] for p in again.points] == [p["seconds"] for p in res.points]
    table = pd.read_csv(again.folder / "table.csv")
    assert list(table["10_first_step.score"]) == [0, 0, 1, 2]
    assert list(table["status"]) == ["ok"] * 4 and table["seconds"].notna().all()
    # A failing point is recorded; the others still run.
    bad = batch.run_batch(grid(name="bad", grid={"scale": [1.0, -1.0]}), workers=1,
                          reports_dir=reports, notebooks_dir=nbs, progress=False)  # fmt: skip
    assert [p["status"] for p in bad.points] == ["ok", "failed"] and bad.n_failed == 1
    assert "negative scale" in bad.points[1]["error"]
    record = json.loads((bad.folder / "batch.json").read_text())
    assert record["points"][1]["status"] == "failed"
    # A failed point is not "done": the next run tries it again.
    task = {**bad.points[1], "fixed": {}, "notebook": "10_first_step", "profile": "quick",
            "notebooks_dir": nbs}  # fmt: skip
    assert batch._done(bad.folder, {**task, "identity": batch._identity(task)}) is None


def test_a_changed_point_runs_again(tiny):
    """A point's identity: profile, every parameter, the notebook's content, the version."""
    nbs, reports = tiny

    def run(**kw):
        res = batch.run_batch(grid(grid={"seed": [0]}, **kw), workers=1, reports_dir=reports,
                              notebooks_dir=nbs, progress=False)  # fmt: skip
        return res.points[0]["reused"]

    assert not run() and run()
    assert not run(profile="paper") and run(profile="paper")  # the profile changed
    assert not run(parameters={"scale": 3.0}) and run(parameters={"scale": 3.0})
    nb = nbs / "10_first_step.ipynb"
    nb.write_text(nb.read_text().replace("negative scale", "scale below zero"))
    assert not run(parameters={"scale": 3.0})  # the notebook changed
    import cracklib

    old = cracklib.__version__
    try:
        cracklib.__version__ = old + ".dev1"
        assert not run(parameters={"scale": 3.0})  # another version of the project
    finally:
        cracklib.__version__ = old
    record = json.loads((reports / "batch-g" / "batch.json").read_text())
    assert record["grid"]["profile"] == "quick" and record["points"][0]["status"] == "ok"


@pytest.mark.slow
def test_dask_cluster(tiny):
    distributed = pytest.importorskip("distributed")
    nbs, reports = tiny
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:  # fmt: skip
        res = batch.run_batch(grid(name="dask", grid={"seed": [3, 4]}), reports_dir=reports,
                              notebooks_dir=nbs, scheduler=cluster.scheduler_address,
                              progress=False)  # fmt: skip
    assert [p["status"] for p in res.points] == ["ok", "ok"]
    assert list(res.table["10_first_step.score"]) == [3.0, 4.0]
    assert json.loads((res.folder / "batch.json").read_text())["scheduler"].startswith("tcp://")


@pytest.mark.slow
def test_suite_points_and_cli(tiny, tmp_path, monkeypatch, capsys):
    nbs, reports = tiny
    import cracklib.pipeline.batch as b

    real = b.run_batch
    monkeypatch.setattr(b, "run_batch", lambda g, **kw: real(
        g, reports_dir=reports, notebooks_dir=nbs, **kw))  # fmt: skip
    path = tmp_path / "grid.yaml"
    path.write_text(yaml.safe_dump(grid(name="cli", notebook="suite", grid={"seed": [5]})))
    assert main(["batch", str(path), "--workers", "1", "--no-progress"]) == 0
    assert "1 ok" in capsys.readouterr().out
    run = reports / "batch-cli" / batch._point_id(0, {"seed": 5})
    assert (run / "10_first_step.ipynb").is_file() and (run / "20_second_step.ipynb").is_file()
    path.write_text(yaml.safe_dump(grid(notebook="99_x")))
    assert main(["batch", str(path)]) == 2
    assert "'notebook' must be one of" in capsys.readouterr().err
