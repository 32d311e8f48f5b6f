"""The report store: exact cells, sweep order, atomic rewrites, refusing another study's report."""

from __future__ import annotations

import csv
import math

import pytest

from afo_opt.batch.store import CaseResult, ReportStore, StoreError, format_cell
from afo_opt.batch.sweep import expand_cases

DATA = {"sweep": {"stance.speed_mps": [0.8, 1.0, 1.2]}}


def study(data=DATA):
    return expand_cases(data, "s.toml", job="statics")


def test_format_cell_round_trips_floats_exactly():
    import numpy as np

    for x in (0.1, 1 / 3, 1e-300, -2.5e17, 123456789.123456789):
        assert float(format_cell(x)) == x
        assert format_cell(np.float64(x)) == format_cell(x)
    assert format_cell(True) == "1" and format_cell(np.int64(7)) == "7" and format_cell(None) == ""
    assert format_cell(math.nan) == "nan" and format_cell(-math.inf) == "-inf"
    assert format_cell([0.5, 0.25]) == "[0.5, 0.25]"


def test_rows_in_sweep_order_metrics_sorted_wall_time_last(tmp_path):
    st = study()
    with ReportStore(tmp_path, st) as store:
        store.add(CaseResult(2, st.cases[2].key, "ok", "", {"z_m": 1.0, "a_m": 2.0}, 0.5))
        store.add(CaseResult(0, st.cases[0].key, "failed", "did\nnot\tconverge", {"a_m": 3.0}, 0.25))
        store.flush()
    rows = list(csv.reader(open(tmp_path / "results.csv")))
    assert rows[0] == ["case_index", "case_key", "job", "stance.speed_mps", "status", "message", "a_m", "z_m", "wall_time_s"]
    assert rows[1] == ["0", st.cases[0].key, "statics", "0.8", "failed", "did not converge", "3.0", "", "0.25"]
    assert rows[2] == ["2", st.cases[2].key, "statics", "1.2", "ok", "", "2.0", "1.0", "0.5"]


def test_reload_keeps_exact_bytes_and_skips_done(tmp_path):
    st = study()
    with ReportStore(tmp_path, st) as store:
        store.add(CaseResult(1, st.cases[1].key, "ok", "", {"x": 0.1 + 0.2}, 1.0))
        store.add(CaseResult(0, st.cases[0].key, "error", "boom", {}, 1.0))
        first = store.flush().read_bytes()
    with ReportStore(tmp_path, st) as again:
        assert again.render().encode() == first
        assert again.done_keys() == {st.cases[0].key, st.cases[1].key}
        assert again.done_keys(retry_failed=True) == {st.cases[1].key}


def test_refuses_a_report_of_another_study(tmp_path):
    st = study()
    with ReportStore(tmp_path, st) as store:
        store.add(CaseResult(0, st.cases[0].key, "ok", "", {}, 1.0))
        store.flush()
    before = (tmp_path / "results.csv").read_bytes()
    other = study({"sweep": {"stance.speed_mps": [1.4]}})
    with pytest.raises(StoreError, match="not in this study"):
        ReportStore(tmp_path, other).__enter__()
    other_cols = study({"sweep": {"stance.omega_radps": [40.0]}})
    with pytest.raises(StoreError, match="different study"):
        ReportStore(tmp_path, other_cols).__enter__()
    assert (tmp_path / "results.csv").read_bytes() == before  # never deletes earlier results


def test_lock_excludes_a_second_writer(tmp_path):
    st = study()
    with ReportStore(tmp_path, st):
        with pytest.raises(StoreError, match="another afo-opt batch"):
            ReportStore(tmp_path, st).__enter__()
    with ReportStore(tmp_path, st):  # released on exit
        pass


def test_metric_clashing_with_a_column_is_refused(tmp_path):
    st = study()
    with ReportStore(tmp_path, st) as store:
        with pytest.raises(ValueError, match="clashes"):
            store.add(CaseResult(0, st.cases[0].key, "ok", "", {"status": 1.0}, 1.0))


def test_a_refused_report_releases_the_lock(tmp_path):
    st = study()
    (tmp_path / "results.csv").write_text("not,our,header\n")
    with pytest.raises(StoreError, match="different study"):
        ReportStore(tmp_path, st).__enter__()
    (tmp_path / "results.csv").unlink()
    with ReportStore(tmp_path, st):
        pass


def test_journal_recovers_rows_the_csv_did_not_get_and_ignores_a_torn_line(tmp_path):
    st = study()
    store = ReportStore(tmp_path, st).__enter__()
    store.add(CaseResult(0, st.cases[0].key, "ok", "", {"x": 1.5}, 1.0))
    store.flush(force=True)
    store.add(CaseResult(2, st.cases[2].key, "ok", "", {"x": 2.5}, 1.0))
    store.flush()  # within FLUSH_INTERVAL_S: the CSV lags, the journal has the row
    assert len(rows_of(tmp_path / "results.csv")) == 2
    store._release()  # as kill -9 would: no final flush, the journal stays
    with open(tmp_path / ".results.journal.jsonl", "a") as fh:
        fh.write('{"case_index":"1","case_key":"')  # a row torn mid-write
    with ReportStore(tmp_path, st) as again:
        assert again.done_keys() == {st.cases[0].key, st.cases[2].key}
        assert len(rows_of(tmp_path / "results.csv")) == 3  # rewritten on open
    assert not (tmp_path / ".results.journal.jsonl").exists()
    assert [r[-2] for r in rows_of(tmp_path / "results.csv")[1:]] == ["1.5", "2.5"]


def rows_of(path):
    return list(csv.reader(open(path)))
