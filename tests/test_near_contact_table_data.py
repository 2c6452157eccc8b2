"""The solver's near-contact table is written on purpose only, and is what the stored rows give."""
from __future__ import annotations

import json
import os
import stat

import cases.near_contact_table as nct


def test_the_shipped_table_is_the_one_the_stored_rows_give(tmp_path, monkeypatch):
    """`--write-table` from runs/near_contact_table/ reproduces fdm/data/near_contact_table.json
    byte for byte (written into a copy here)."""
    with open(nct.TABLE, "rb") as f:
        shipped = f.read()
    copy = tmp_path / "near_contact_table.json"
    monkeypatch.setattr(nct, "TABLE", str(copy))
    assert nct.write_ring_table() == str(copy)
    assert copy.read_bytes() == shipped


def test_rendering_the_report_leaves_the_solver_data_alone(tmp_path, monkeypatch):
    """The report renders from the stored rows and only reads the package table (here a read-only
    copy whose numbers were changed: the page says that it differs, and the copy is untouched)."""
    with open(nct.TABLE) as f:
        tab = json.load(f)
    tab["G"][0][0] += 1.0
    copy = tmp_path / "near_contact_table.json"
    copy.write_text(json.dumps(tab))
    os.chmod(copy, stat.S_IRUSR)
    before = copy.read_bytes()
    monkeypatch.setattr(nct, "TABLE", str(copy))
    out = tmp_path / "report"
    out.mkdir()
    from reporting.registry import BY_NAME, render_page
    from reporting.store import Made

    render_page(BY_NAME["near_contact_table"], nct.load(), str(out), Made("cmd", 1.0))
    assert copy.read_bytes() == before
    assert "the shipped table differs from these rows" in (out / "near_contact_table.md").read_text()
