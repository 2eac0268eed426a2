"""The papermill suite runner: order, parameters, failure reporting, the quick profile."""

from __future__ import annotations

import json
import re

import nbformat
import pytest

from cracklib.pipeline import io, paths, report
from cracklib.pipeline.cli import main
from cracklib.pipeline.suite import NotebookFailed, list_notebooks, notebook_parameters, run_suite


def make_notebook(path, parameters: str, body: str):
    nb = nbformat.v4.new_notebook()
    p = nbformat.v4.new_code_cell(parameters)
    p.metadata["tags"] = ["parameters"]
    nb.cells = [p, nbformat.v4.new_code_cell(body)]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


@pytest.fixture
def tiny_suite(tmp_path):
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    params = 'seed: int = 1  # seed\nrun_dir: str = ""  # run folder'
    make_notebook(
        nbs / "10_first_step.ipynb",
        params,
        "from cracklib.pipeline import io\n"
        "io.write_results(run_dir, '10_first_step', {'seed': seed})",
    )
    make_notebook(nbs / "20_second_step.ipynb", params, "x = 1\nraise RuntimeError('boom')")
    make_notebook(nbs / "30_third_step.ipynb", params, "y = 2")
    (nbs / "README.md").write_text("not a notebook")
    return nbs, tmp_path / "reports"


def test_list_notebooks_in_order(tiny_suite):
    nbs, _ = tiny_suite
    assert [p.name for p in list_notebooks(nbs)] == [
        "10_first_step.ipynb", "20_second_step.ipynb", "30_third_step.ipynb",
    ]  # fmt: skip


@pytest.mark.slow
def test_stops_at_first_failure_and_keeps_what_ran(tiny_suite):
    nbs, reports = tiny_suite
    with pytest.raises(
        NotebookFailed, match=r"'20_second_step' failed in code cell 2: RuntimeError: boom"
    ) as info:
        run_suite("quick", run_name="t", notebooks_dir=nbs, reports_dir=reports, progress=False)
    assert info.value.notebook == "20_second_step"
    run = reports / "t"
    assert (run / "10_first_step.ipynb").is_file()
    assert (run / "20_second_step.ipynb").is_file()  # executed copy with the traceback
    assert not (run / "30_third_step.ipynb").exists()
    # Parameters came from the profile; the runner gave the run folder.
    assert io.read_results(run, "10_first_step") == {"seed": 0}
    record = json.loads((run / "suite.json").read_text())
    assert [n["status"] for n in record["notebooks"]] == ["ok", "failed"]
    assert record["notebooks"][1]["cell"] == 2
    assert (reports / "latest").resolve() == run.resolve()


@pytest.mark.slow
def test_only_and_overrides(tiny_suite):
    nbs, reports = tiny_suite
    result = run_suite(
        "paper", run_name="o", only=["10_first_step"], overrides={"seed": 7},
        notebooks_dir=nbs, reports_dir=reports, progress=False,
    )  # fmt: skip
    assert list(result.timings_s) == ["10_first_step"]
    assert io.read_results(result.run_dir, "10_first_step") == {"seed": 7}


def test_bad_arguments(tiny_suite):
    nbs, reports = tiny_suite
    with pytest.raises(ValueError, match="'profile' parameter"):
        run_suite("fast", notebooks_dir=nbs, reports_dir=reports)
    with pytest.raises(ValueError, match="no notebook named 99_missing"):
        run_suite("quick", only=["99_missing"], notebooks_dir=nbs, reports_dir=reports)
    with pytest.raises(ValueError, match="run_name"):
        run_suite("quick", run_name="a/b", notebooks_dir=nbs, reports_dir=reports)
    with pytest.raises(FileNotFoundError, match="notebook folder"):
        list_notebooks(nbs / "nowhere")


def test_a_misspelled_parameter_is_refused(tiny_suite, monkeypatch, capsys):
    """Before: ``-p data_sorce=/x`` ran the emulator analysis, exit 0, the name nowhere."""
    nbs, reports = tiny_suite
    with pytest.raises(ValueError, match=r"Invalid parameter 'sed' \(did you mean 'seed'\?\): "
                       r"no notebook of this run \(10_first_step\) declares it"):  # fmt: skip
        run_suite("quick", only=["10_first_step"], overrides={"sed": 3}, notebooks_dir=nbs,
                  reports_dir=reports)  # fmt: skip
    assert not reports.exists()  # refused before anything ran or was written
    import cracklib.pipeline.suite as s

    real = s.run_suite
    monkeypatch.setattr(s, "run_suite", lambda p, **kw: real(
        p, notebooks_dir=nbs, reports_dir=reports, **kw))  # fmt: skip
    assert main(["suite", "--profile", "quick", "-p", "data_sorce=/x"]) == 2
    assert "Invalid parameter 'data_sorce'" in capsys.readouterr().err
    assert main(["suite", "--only", "99_nothing"]) == 2  # a clear line, not a traceback
    assert "no notebook named 99_nothing" in capsys.readouterr().err


def test_profiles_cover_every_notebook():
    for profile in ("quick", "paper"):
        for nb in list_notebooks():
            params = notebook_parameters(profile, nb.stem)
            assert params["profile"] == profile and "seed" in params


def test_cli_compare_names_a_flipped_verdict(tmp_path, capsys):
    def run(name, seed, verdicts):
        folder = tmp_path / name / "results"
        folder.mkdir(parents=True)
        rows = [{"id": i, "claim": f"claim {i}", "paper": "1", "measured": "2", "verdict": v}
                for i, v in verdicts.items()]  # fmt: skip
        (folder / "summary.json").write_text(json.dumps({"seed": seed, "findings": rows}))
        return str(tmp_path / name)

    a = run("a", 0, {"x": "reproduced", "y": "undecided"})
    b = run("b", 1, {"x": "undecided", "y": "not reproduced"})
    c = run("c", 2, {"x": "not reproduced", "y": "undecided"})
    assert main(["compare", a, b]) == 0
    out = capsys.readouterr().out
    assert "a (seed 0): measured, verdict" in out and "**not reproduced**" in out
    assert out.strip().endswith("not reproduced in another.") and "No finding" in out
    assert main(["compare", a, b, c]) == 1
    assert "not reproduced in another: x." in capsys.readouterr().out
    assert main(["compare", "--verdicts", a, b]) == 0
    assert "| claim x | 1 | reproduced | undecided |" in capsys.readouterr().out
    assert main(["compare", a, str(tmp_path / "missing")]) == 2
    assert "summary.json" in capsys.readouterr().err


def test_cli_rejects_bad_parameter(capsys):
    with pytest.raises(SystemExit):
        main(["suite", "--profile", "quick", "-p", "novalue"])
    assert "NAME=VALUE" in capsys.readouterr().err


#: The xdist group of the tests that read ``quick_run`` (tests/conftest.py runs it first).
QUICK_RUN = "quick_run"


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """The whole suite in the quick profile, run once for every test that reads it.

    Two notebooks side by side, as ``python -m cracklib suite`` runs them by default.
    """
    return run_suite("quick", run_name="smoke", reports_dir=tmp_path_factory.mktemp("quick"),
                     progress=False, jobs=2)  # fmt: skip


@pytest.mark.slow
@pytest.mark.xdist_group(QUICK_RUN)
def test_whole_suite_quick_profile(quick_run, tmp_path):
    """Every notebook of the project runs in the quick profile and writes its results."""
    result = quick_run
    names = [p.stem for p in list_notebooks(paths.NOTEBOOKS)]
    assert list(result.timings_s) == names
    for name in names:
        executed = nbformat.read(result.run_dir / f"{name}.ipynb", as_version=4)
        assert any(c.get("outputs") for c in executed.cells if c.cell_type == "code")
        assert io.read_results(result.run_dir, "summary" if name == "90_report" else name)
    # The report: every finding measured, timings of the notebooks before it, HTML without code.
    summary = io.read_results(result.run_dir, "summary")
    assert summary["profile"] == "quick" and summary["seed"] == 0
    assert [f["id"] for f in summary["findings"]] == list(report.FINDING_IDS)
    assert all(f["measured"] is not None for f in summary["findings"])
    # Three-way verdicts on intervals; the boolean only where the verdict is decided.
    for f in summary["findings"]:
        assert f["verdict"] in ("reproduced", "not reproduced", "undecided"), f
        assert f["reproduced"] == {"reproduced": True, "not reproduced": False}.get(f["verdict"])
    assert summary["n_reproduced"] + summary["n_not_reproduced"] + summary["n_undecided"] == 18
    seconds = report.timings(io.read_run(result.run_dir)["suite"])["notebooks"]
    assert set(seconds) == set(names)
    assert summary["versions"]["torch"] != "not installed"
    html = (result.run_dir / "report.html").read_text()
    assert "planned exploration is much faster" in html
    assert "io.read_run(" not in html  # no code cells
    # Tables as a paper prints them: no bare 0..N row index, no NaN cell (a dash instead).
    assert not re.search(r'row_heading level0 row\d+"[^>]*>\d+<', html), "a bare row index"
    assert not re.search(r">\s*(NaN|nan|None)\s*<", html), "a NaN or None cell in report.html"
    # The executed notebooks carry no progress lines and no library banners.
    for name in names:
        executed = nbformat.read(result.run_dir / f"{name}.ipynb", as_version=4)
        for cell in executed.cells:
            for out in cell.get("outputs", []):
                text = out.get("text", "") if out.get("output_type") == "stream" else ""
                assert "it/s]" not in text and "%|" not in text, f"{name}: a progress bar"
                assert "pybullet build time" not in text, f"{name}: pybullet's banner"
    # As a reader sees it: a real browser, 1280 px wide.
    import browser

    if browser.chromium() is None:
        pytest.skip("no Chromium here to render report.html (Debian: apt install chromium)")
    page = browser.layout(result.run_dir / "report.html", tmp_path / "browser")
    assert page["scroll"] <= page["page"], f"report.html scrolls sideways: {page}"
    assert page["widest_table"] <= page["page"] and page["tables"] > 5
    assert page["stderr"] == 0, f"red stderr boxes in the report: {page}"
    assert page["screenshot"].stat().st_size > 10_000
    assert "seed 0.0" not in html and str(paths.ROOT) not in html  # typed values, no machine paths


@pytest.mark.slow
@pytest.mark.xdist_group(QUICK_RUN)
def test_quick_detector_finds_the_cracks_it_must(quick_run):
    """The quick profile's small detector (128 renders, 5 epochs) still does its job.

    Held out: most crack boxes found at the online loop's threshold; online: the scenes of
    every modality give nodes to scan, crack nodes among those of modalities 1 and 2, and
    the painted crack is seen (touch, not vision, must reject it).
    """
    r60 = io.read_results(quick_run.run_dir, "60_online_experiment")
    held_out = r60["detector_ap50"]
    assert held_out["n_gt"] >= 10 and held_out["ap50"] >= 0.5, held_out
    assert held_out["recall"] >= 0.6 and held_out["precision"] >= 0.5, held_out
    nodes, cracks = r60["summary"]["nodes"], r60["summary"]["crack_nodes"]
    assert cracks["1 single and multiple"] >= 10 and cracks["2 occluded"] >= 1, r60["summary"]
    assert nodes["3 painted"] >= 1, r60["summary"]


@pytest.mark.slow
@pytest.mark.xdist_group(QUICK_RUN)
def test_quick_widths_are_read_through_the_calibrated_spot(quick_run):
    """Notebook 60 scans the calibration print, 70 fits the spot's line-spread to it and reads
    the online widths through it: the seen widths are wider than the grooves (the spot), the
    calibrated ones close to them, and the calibrated MRE below the raw half-level one."""
    r60 = io.read_results(quick_run.run_dir, "60_online_experiment")
    assert (paths.ROOT / r60["online_dataset"]).is_dir()
    assert (paths.ROOT / r60["calibration_dataset"]).is_dir()
    r70 = io.read_results(quick_run.run_dir, "70_geometry_mre")
    ls = r70["line_spread"]
    assert ls["n_scans"] >= 60 and 0.3e-3 < ls["resolution_m"] < 2e-3
    table = {round(row["width mm"], 2): row for row in r70["calibration"]}
    assert sorted(table) == [0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 5.0, 7.0, 10.0]
    for w in (2.0, 3.0, 5.0):
        assert table[w]["seen mm"] > w  # the spot widens every groove
        assert abs(table[w]["calibrated error %"]) < 10
    online = next(r for r in r70["mre_percent"] if r["model"] == "RF" and r["sensors"] == "D1,2+P")
    assert online["width (calibrated)"] < online["width (half level)"]
    goals = {g["quantity"] for g in r70["goals"]}
    assert "width (calibrated)" in goals
    intervals = {r["quantity"]: r for r in r70["mre_intervals"]}
    assert intervals["width (calibrated)"]["mean"] == pytest.approx(online["width (calibrated)"])


@pytest.mark.slow
@pytest.mark.xdist_group(QUICK_RUN)
def test_quick_level_forest_runs_beside_the_paper_forest(quick_run):
    """'RF-level' (peak heights over each channel's resting level) is trained, scored across
    setups and on the real 2020 slides (notebook 50), online (60) and on the geometry (70),
    beside the paper's RF, on the same nodes."""
    subsets = {"P", "D1,2,3", "D1,2+P", "D1,3+P", "D2,3+P", "D1,2,3+P"}
    r50 = io.read_results(quick_run.run_dir, "50_model_training")
    for table in ("within_setup", "cross_setup"):
        rows = [r for r in r50[table] if r["model"] == "RF-level"]
        assert {r["sensors"] for r in rows} == subsets, table
        assert all(0 <= r["f1_mean"] <= 100 for r in rows)
    level_real = [r for r in r50["sim_to_real"] if r["model"] == "RF-level"]
    assert {r["train"] for r in level_real} == {"panda", "rig2020"}
    assert {r["sensors"] for r in level_real} == subsets
    forests = {r["sensors"]: r for r in r50["forests_by_level"]}
    assert set(forests) == subsets and "F1 within: RF-level" in forests["P"]
    r60 = io.read_results(quick_run.run_dir, "60_online_experiment")
    online = [r for r in r60["scores"] if r["model"] == "RF-level"]
    rf = [r for r in r60["scores"] if r["model"] == "RF"]
    assert [r["n"] for r in online] == [r["n"] for r in rf]  # the same nodes, every subset
    r70 = io.read_results(quick_run.run_dir, "70_geometry_mre")
    level = next(r for r in r70["mre_percent"]
                 if r["model"] == "RF-level" and r["sensors"] == "D1,2+P")  # fmt: skip
    goals = {g["quantity"]: g for g in r70["goals"]}
    assert goals["branches"]["RF-level D1,2+P % (physical)"] == pytest.approx(
        level["branches"], abs=0.05)  # fmt: skip


def test_profile_typo_is_an_error(tiny_suite, monkeypatch):
    import cracklib.pipeline.suite as suite

    nbs, reports = tiny_suite
    profiles = {"quick": {"all": {"seed": 0}, "10_first_step": {"sed": 3}}, "paper": {}}
    monkeypatch.setattr(suite, "load_profiles", lambda: profiles)
    with pytest.raises(ValueError, match="sets sed for notebook '10_first_step'"):
        run_suite("quick", notebooks_dir=nbs, reports_dir=reports, progress=False)


@pytest.mark.slow
def test_partial_rerun_keeps_the_other_entries(tiny_suite):
    nbs, reports = tiny_suite
    (nbs / "20_second_step.ipynb").unlink()
    run_suite("quick", run_name="r", notebooks_dir=nbs, reports_dir=reports, progress=False)
    run_suite(
        "quick", run_name="r", only=["30_third_step"], notebooks_dir=nbs, reports_dir=reports,
        progress=False,
    )  # fmt: skip
    record = json.loads((reports / "r" / "suite.json").read_text())
    assert [n["name"] for n in record["notebooks"]] == ["10_first_step", "30_third_step"]
    assert record["total_seconds"] == pytest.approx(
        sum(n["seconds"] for n in record["notebooks"]), abs=0.02
    )


@pytest.mark.slow
def test_report_notebook_renders_html_without_code(tmp_path):
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    make_notebook(
        nbs / "90_report.ipynb",
        'seed: int = 1  # seed\nrun_dir: str = ""  # run folder',
        "print('the report body')",
    )
    result = run_suite("quick", run_name="h", notebooks_dir=nbs, reports_dir=tmp_path / "rep",
                       progress=False)  # fmt: skip
    html = (result.run_dir / "report.html").read_text()
    assert "the report body" in html and "print(" not in html
    record = json.loads((result.run_dir / "suite.json").read_text())
    assert record["notebooks"][0]["html"] == "report.html"


@pytest.mark.slow
def test_analysis_notebooks_on_a_folder_of_recordings(tmp_path):
    """A collaborator's re-analysis: notebooks 40, 50, 70 on a folder of recordings.

    The folder is data/samples/recordings with every crack 2.1 mm wide (the README's
    example): before, notebook 40 stopped in cell 4 with a KeyError on such a folder.
    """
    import shutil

    import yaml

    folder = tmp_path / "narrow"
    shutil.copytree(paths.SAMPLES / "recordings", folder)
    doc = yaml.safe_load((folder / "metadata.yaml").read_text())
    for entry in doc["recordings"]:
        if entry.get("label") == "crack":
            entry["truth"] = {"width_m": 0.0021}
        else:
            entry.pop("truth", None)
    (folder / "metadata.yaml").write_text(yaml.safe_dump(doc))
    names = ["40_feature_extraction", "50_model_training", "70_geometry_mre"]
    # One notebook at a time (the quick run above takes two at once: both paths run)
    result = run_suite("quick", run_name="folder", only=names, reports_dir=tmp_path / "rep",
                       overrides={"data_source": str(folder)}, progress=False,
                       jobs=1)  # fmt: skip
    assert list(result.timings_s) == names
    for name in names:
        assert io.read_results(result.run_dir, name)["parameters"]["data_source"] == str(folder)
    r40 = io.read_results(result.run_dir, "40_feature_extraction")
    assert r40["n_acquisitions"] == {"panda": 20, "rig2020": 20}
    goals = {g["quantity"]: g for g in io.read_results(result.run_dir, "70_geometry_mre")["goals"]}
    best = "best here % (physical)"
    assert goals["width (half level)"][best] is not None  # widths measured against truth
    assert goals["length"][best] is None  # no measured lengths in the sample folder
    mre = io.read_results(result.run_dir, "70_geometry_mre")["mre_percent"]
    assert all(row["width (paper)"] == row["width (paper)"] for row in mre)  # not NaN


@pytest.mark.slow
@pytest.mark.xdist_group(QUICK_RUN)
def test_same_seed_same_results_files(quick_run, tmp_path):
    """A notebook run twice gives byte-identical results; its wall-clock figures go apart."""
    name = "20_path_planning"
    again = run_suite("quick", run_name="again", only=[name], reports_dir=tmp_path,
                      progress=False, link_latest=False).run_dir  # fmt: skip
    runs = [quick_run.run_dir, again]  # the second run beside the whole suite's
    a, b = ((r / "results" / f"{name}.json").read_bytes() for r in runs)
    assert a == b
    timings = [io.read_timings(r, name) for r in runs]
    assert timings[0]["solvers_ms"] and timings[0] != timings[1]  # measured each time
    assert not re.search(r'\bms\b|_ms"', a.decode())  # no wall-clock figure left in the results


def test_cli_resolves_a_relative_data_source(tmp_path, monkeypatch):
    from cracklib.pipeline.cli import _resolve_data_source

    monkeypatch.chdir(tmp_path)
    params = {"data_source": "recs", "seed": 1}
    _resolve_data_source(params)
    assert params["data_source"] == str(tmp_path / "recs")
    params = {"data_source": "emulator"}
    _resolve_data_source(params)
    assert params == {"data_source": "emulator"}


def test_notebook_names_have_one_home():
    """suite.py names every notebook; notebooks and library agree with it."""
    from cracklib.pipeline import suite

    assert [p.stem for p in list_notebooks()] == list(suite.NOTEBOOK_NAMES)
    for nb_path in list_notebooks():
        nb = nbformat.read(nb_path, as_version=4)
        code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
        written = re.findall(r'write_results\(\s*\w+,\s*"(\d\d_\w+)"', code)
        read = re.findall(r'read_results\(\s*\w+,\s*"(\d\d_\w+)"', code)
        assert set(written) <= {nb_path.stem}, nb_path.name  # its own results file
        assert set(read) <= set(suite.NOTEBOOK_NAMES), nb_path.name
    for module in sorted((paths.ROOT / "cracklib").glob("*.py")):
        if module.name == "suite.py":
            continue
        for k, line in enumerate(module.read_text(encoding="utf-8").splitlines(), 1):
            if line.lstrip().startswith((">>>", "...")):  # examples may spell a results key
                continue
            spelled = [n for n in suite.NOTEBOOK_NAMES if f'"{n}"' in line]
            assert not spelled, (
                f"{module.name}:{k} spells {spelled} (use cracklib.pipeline.suite's names)"
            )


def _timed_suite(tmp_path, monkeypatch, bodies):
    """Notebooks under the suite's own names that record when they ran (results: t0, t1).

    The profiles give them only a seed (the real ones set parameters they do not declare).
    """
    import cracklib.pipeline.suite as suite

    monkeypatch.setattr(suite, "load_profiles", lambda: {"quick": {"all": {"seed": 0}}})
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    params = 'seed: int = 1  # seed\nrun_dir: str = ""  # run folder'
    for name, body in bodies.items():
        make_notebook(
            nbs / f"{name}.ipynb",
            params,
            "import time\nfrom cracklib.pipeline import io\nt0 = time.time()\n"
            f"{body}\nio.write_results(run_dir, {name!r}, {{'t0': t0, 't1': time.time()}})",
        )
    return nbs, tmp_path / "reports"


@pytest.mark.slow
def test_side_by_side_where_the_needs_allow(tmp_path, monkeypatch):
    """jobs=2: 30 (40 waits on it) starts first, beside 10; 20 runs beside 10; 40 after 30."""
    from cracklib.pipeline import suite

    bodies = {suite.IMAGE_PROCESSING: "time.sleep(6)", suite.PATH_PLANNING: "time.sleep(1)",
              suite.EMULATED_ACQUISITION: "time.sleep(1)",
              suite.FEATURE_EXTRACTION: "x = 1"}  # fmt: skip
    nbs, reports = _timed_suite(tmp_path, monkeypatch, bodies)
    result = run_suite("quick", run_name="j", notebooks_dir=nbs, reports_dir=reports,
                       progress=False, jobs=2)  # fmt: skip
    assert list(result.timings_s) == list(bodies)  # suite order, whatever finished first
    t = {name: io.read_results(result.run_dir, name) for name in bodies}
    assert t[suite.EMULATED_ACQUISITION]["t0"] < t[suite.IMAGE_PROCESSING]["t1"]  # side by side
    assert t[suite.PATH_PLANNING]["t0"] < t[suite.IMAGE_PROCESSING]["t1"]
    assert t[suite.FEATURE_EXTRACTION]["t0"] > t[suite.EMULATED_ACQUISITION]["t1"]  # needs 30
    record = json.loads((result.run_dir / "suite.json").read_text())
    started = {n["name"]: n["started_s"] for n in record["notebooks"]}
    assert started[suite.EMULATED_ACQUISITION] < 1.0 < started[suite.PATH_PLANNING]
    assert record["jobs"] == 2 and [n["name"] for n in record["notebooks"]] == list(bodies)
    assert record["wall_seconds"] < record["total_seconds"]  # the overlap, measured
    with pytest.raises(ValueError, match="'jobs'"):
        run_suite("quick", notebooks_dir=nbs, reports_dir=reports, jobs=0)


@pytest.mark.slow
def test_side_by_side_a_failure_lets_the_running_one_finish(tmp_path, monkeypatch):
    from cracklib.pipeline import suite

    bodies = {suite.IMAGE_PROCESSING: "raise RuntimeError('boom')",
              suite.PATH_PLANNING: "time.sleep(4)",
              suite.EMULATED_ACQUISITION: "x = 1"}  # fmt: skip
    nbs, reports = _timed_suite(tmp_path, monkeypatch, bodies)
    with pytest.raises(NotebookFailed, match=r"'10_image_processing' failed in code cell 2"):
        run_suite("quick", run_name="f", notebooks_dir=nbs, reports_dir=reports,
                  progress=False, jobs=2)  # fmt: skip
    record = json.loads((reports / "f" / "suite.json").read_text())
    status = {n["name"]: n["status"] for n in record["notebooks"]}
    # 20 was running beside the failure: it finished and is kept; 30 never started.
    assert status == {suite.IMAGE_PROCESSING: "failed", suite.PATH_PLANNING: "ok"}
    assert io.read_results(reports / "f", suite.PATH_PLANNING)["t1"] > 0
    assert not (reports / "f" / f"{suite.EMULATED_ACQUISITION}.ipynb").exists()


def test_an_interrupt_marks_the_running_notebook(tiny_suite, monkeypatch):
    """Ctrl-C: what ran is kept, the notebook it stopped is marked, the interrupt goes on."""
    import cracklib.pipeline.suite as suite

    nbs, reports = tiny_suite
    calls = []

    def execute(nb, output, *args, **kwargs):
        calls.append(nb.stem)
        if len(calls) == 2:
            raise KeyboardInterrupt
        output.write_text("{}")

    monkeypatch.setattr(suite, "_execute", execute)
    with pytest.raises(KeyboardInterrupt):
        run_suite("quick", run_name="i", notebooks_dir=nbs, reports_dir=reports, progress=False)
    record = json.loads((reports / "i" / "suite.json").read_text())
    assert [(n["name"], n["status"]) for n in record["notebooks"]] == [
        ("10_first_step", "ok"), ("20_second_step", "interrupted")]  # fmt: skip
    assert calls == ["10_first_step", "20_second_step"]  # nothing started after it
