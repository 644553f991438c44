"""Run.analyze(), Run.report() and Run.figures: the files of `polydem analyze DIR` and
`polydem report DIR`, byte for byte, drawn for a run started from Python."""

import json
import re

import pytest

import polydem
from conftest import EXAMPLES, SHORT


def files_of(directory):
    """Every file under `directory` but run.log (which each command appends to), by path;
    a PDF without its creation date (Cairo writes the time of writing)."""
    return {
        str(p.relative_to(directory)): re.sub(rb"/CreationDate \(D:[0-9Z+']*\)", b"", p.read_bytes())
        for p in sorted(directory.rglob("*"))
        if p.is_file() and p.name != "run.log"
    }


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    return polydem.run("tiny", out=tmp_path_factory.mktemp("run") / "r", set=SHORT, threads=2, progress=False)


def test_analyze_writes_the_files_of_polydem_analyze(short_run, cli):
    assert short_run.figures == []  # a run from Python draws none while it runs
    report = short_run.analyze()
    written = files_of(short_run.directory)
    assert "figures/force_displacement.png" in written and "reanalysis/alpha.csv" in written
    printed = cli("analyze", short_run.directory).stdout
    assert report == json.loads(printed)
    again = files_of(short_run.directory)
    assert sorted(again) == sorted(written)
    differ = [name for name in written if written[name] != again[name]]
    assert not differ
    assert {"phases", "linear_fit"} <= set(report)


def test_figures_lists_the_figure_files(short_run):
    short_run.analyze()
    figures = short_run.figures
    names = [p.name for p in figures]
    assert "force_displacement.png" in names
    assert all(p.is_file() and p.suffix in (".png", ".pdf", ".svg") for p in figures)
    assert any(p.parent.name == "figures" and p.parent.parent.name == "reanalysis" for p in figures)


def test_report_writes_the_report_of_polydem_report(short_run, cli, tmp_path):
    short_run.analyze()
    path = short_run.report(video=False)
    assert path == short_run.directory / "report.html"
    written = path.read_bytes()
    assert "Force on the plate against its displacement" in written.decode()
    cli("report", short_run.directory, "--no-video")
    assert path.read_bytes() == written
    elsewhere = short_run.report(out=tmp_path / "page.html", frames=5, video=False)
    assert elsewhere == tmp_path / "page.html" and elsewhere.read_bytes().startswith(b"<!DOCTYPE html>")


def test_analyze_of_a_scene_without_body_records_is_a_config_error(tmp_path):
    run = polydem.run(EXAMPLES / "two_grain_impact.toml", out=tmp_path / "impact", threads=1, progress=False)
    with pytest.raises(polydem.ConfigError, match="without body records"):
        run.analyze()
    with pytest.raises(polydem.ConfigError, match="only analysis"):
        polydem.Run(tmp_path / "impact").analyze(set={"contact.mu": 0.3})


def test_report_refuses_what_the_command_line_refuses(short_run):
    with pytest.raises(polydem.ConfigError, match="--frames"):
        short_run.report(frames=1)
    with pytest.raises(polydem.FileError, match="not a run directory"):
        polydem.Run(short_run.directory / "figures").analyze()
