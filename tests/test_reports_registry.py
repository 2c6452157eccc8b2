"""The report registry: every file of reports/ belongs to a registered report, the
order follows the declared dependencies, stored reports regenerate to the committed bytes, and
the CLI refuses what it cannot make in one line."""
import glob
import os

import pytest

from fdm.cli import main
from reporting import registry

ROOT = registry.ROOT


def test_every_file_in_reports_is_a_registered_output_and_no_script_is_left():
    outputs = {o for r in registry.REPORTS for o in r.outputs} | {"reports/README.md"}
    on_disk = {os.path.relpath(p, ROOT) for p in glob.glob(os.path.join(ROOT, "reports", "**", "*"), recursive=True)
               if os.path.isfile(p)}
    assert not [p for p in on_disk if p.endswith(".py")]
    assert sorted(on_disk - outputs) == []


def test_dependency_order_puts_each_report_after_what_it_reads():
    names = [r.name for r in registry.ordered()]
    assert len(names) == len(set(names)) == len(registry.REPORTS)
    for r in registry.REPORTS:
        for d in r.after:
            assert names.index(d) < names.index(r.name), (d, r.name)
    # asked alone, a report's declared dependencies do not come along, but their order holds
    assert [r.name for r in registry.ordered(["viscosity_curve", "production_accuracy", "radius_accuracy"])] == \
        ["production_accuracy", "radius_accuracy", "viscosity_curve"]


def test_every_report_has_a_headline_of_its_data():
    """Every registered report names a page's ``headline(data)``, so that its dashboard row is a
    result with its numbers; the README figure's reads the numbers its solve wrote."""
    for r in registry.REPORTS:
        assert r.headline is not None and callable(registry.resolve(r.headline)), r.name
    r = registry.BY_NAME["paper_single"]
    h = registry.page_headline(r, registry.data_of(r)[0])
    assert "N_c = 28" in h and "fdm - reference" in h and "%" in h


@pytest.mark.parametrize("name, page", [("radius_accuracy", "reports/radius_accuracy.md"),
                                        ("lubrication_effect", "reports/lubrication_effect.md")])
def test_a_stored_report_regenerates_to_the_committed_bytes(name, page, capsys):
    """From stored data the numbers cannot move: the page is rewritten byte for byte."""
    path = os.path.join(ROOT, page)
    before = open(path, "rb").read()
    readme = os.path.join(ROOT, "reports", "README.md")
    readme_before = open(readme, "rb").read() if os.path.exists(readme) else None
    try:
        assert main(["report", name]) == 0
        assert open(path, "rb").read() == before
    finally:
        with open(path, "wb") as f:
            f.write(before)
        if readme_before is not None:
            with open(readme, "wb") as f:
                f.write(readme_before)


def test_the_cli_refuses_unknown_and_unstored_reports_in_one_line(capsys, monkeypatch, tmp_path):
    assert main(["report", "no_such_report"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no report 'no_such_report'" in err[0]
    from reporting import registry

    monkeypatch.setattr(registry, "ROOT", str(tmp_path))       # a checkout with nothing stored
    assert main(["report", "nc_convergence"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "runs/reports/nc_convergence.json" in err[0] and "nc_convergence --solve" in err[0]
    monkeypatch.undo()
    assert main(["report"]) == 2
    assert main(["report", "--list"]) == 0
    out = capsys.readouterr().out
    assert out.index("production_accuracy  [stored") < out.index("radius_accuracy  [stored") < out.index("viscosity_curve  [stored")
