"""A study's output folder: one folder per finished case, and the table of them all.

::

    DIR/study.csv        a row per case, in case order: axes, status, collected outputs
    DIR/study.json       the same rows, the counts and statistics, the study as given
    DIR/study.png        the collected outputs against the axes
    DIR/runs.json        one entry per run of the study: when, how long, what ran
    DIR/cases/<id>/      the command's output folder, and case.json (config, status, timings)

Every file is replaced atomically (written beside, then renamed), so that a study stopped
at any moment leaves each file whole; a case folder appears only once its case finished.
"""

from __future__ import annotations

import csv
import io
import json
import os
from typing import Any, Mapping, Sequence

from ..output import RESULT_FILES, check_output_folder, replace_file, staged_output, write_json
from .spec import Case, get_field

__all__ = ["StudyFolder", "FINAL_STATUSES", "table_rows", "statistics"]

#: Statuses of a case that fails for its own reasons: kept, run again only with
#: ``--retry-failed``. A ``crashed`` case (killed by a signal, perhaps for the machine's
#: sake) is recorded but run again on the next run.
FINAL_STATUSES = ("ok", "failed", "rejected", "timeout")
CASE_RECORD = "case.json"


class StudyFolder:
    """The output folder of a study (new, empty, or an earlier run of a study)."""

    def __init__(self, out_dir: str | os.PathLike) -> None:
        self.path = check_output_folder(out_dir, ("study.json", "cases"), "an optsing study")
        self.cases = self.path / "cases"

    def record(self, case_id: str) -> dict | None:
        """The stored record of a finished case, or None."""
        path = self.cases / case_id / CASE_RECORD
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None

    def result(self, case_id: str) -> dict | None:
        """The case's ``result.json`` or ``summary.json``, or None."""
        for name in RESULT_FILES:
            path = self.cases / case_id / name
            if path.is_file():
                try:
                    return json.loads(path.read_text(encoding="utf-8"))
                except ValueError:
                    return None
        return None

    def save(self, case: Case, command: str, outcome: Mapping[str, Any], attempts: int | None) -> dict:
        """Store a finished case's files and record in ``cases/<id>/``, all or nothing."""
        record = {"id": case.id, "command": command, "status": outcome["status"],
                  "reason": outcome["reason"], "exit_code": outcome["exit_code"],
                  "wall_time": outcome["wall_time"], "attempts": attempts,
                  "host": outcome["host"], "stdout": outcome["stdout"],
                  "stderr": outcome["stderr"], "files": sorted(outcome["files"]),
                  "config": case.config}
        with staged_output(self.cases / case.id, check=False) as stage:
            for name, content in outcome["files"].items():
                target = stage / name
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_bytes(content)
            write_json(stage / CASE_RECORD, record)
        return record

    def write_tables(self, columns: Sequence[str], rows: Sequence[Mapping[str, Any]],
                     summary: Mapping[str, Any]) -> None:
        """``study.csv`` and ``study.json``, each replaced atomically."""
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(columns)
        for row in rows:
            writer.writerow(["" if row.get(c) is None else _cell(row[c]) for c in columns])
        replace_file(self.path / "study.csv",
                     lambda path: path.write_text(text.getvalue(), encoding="utf-8"))
        replace_file(self.path / "study.json", lambda path: write_json(
            path, {**summary, "columns": list(columns), "cases": list(rows)}))

    def append_run(self, entry: Mapping[str, Any]) -> None:
        """One more entry in ``runs.json``."""
        path = self.path / "runs.json"
        try:
            runs = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            runs = []
        replace_file(path, lambda staged: write_json(staged, [*runs, dict(entry)]))


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, dict)):
        return json.dumps(value)
    return str(value)


def _flatten(name: str, value: Any) -> dict[str, Any]:
    """A collected value as columns: a list of numbers becomes ``name.0``, ``name.1`` …"""
    if isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                 for v in value):
        return {f"{name}.{k}": v for k, v in enumerate(value)}
    return {name: value}


def table_rows(cases: Sequence[Case], records: Mapping[str, dict], results: Mapping[str, dict],
               collect: Mapping[str, str]) -> tuple[list[str], list[dict], dict[str, str]]:
    """The study table: a row per case, in case order.

    Returns
    -------
    columns : list of str
    rows : list of dict
    missing : dict
        ``{collected name: ids of the ok cases whose result lacks it}``.
    """
    rows, missing, collected = [], {}, {}
    for case in cases:
        record = records.get(case.id)
        row: dict[str, Any] = {"case": case.index, "id": case.id, **case.values,
                               "status": record["status"] if record else "pending"}
        result = results.get(case.id)
        for name, path in collect.items():
            value = None
            if result is not None:
                try:
                    value = get_field(result, path)
                except KeyError:
                    if record and record["status"] == "ok":
                        missing.setdefault(name, []).append(case.id)
            for column, cell in _flatten(name, value).items():
                collected.setdefault(column, None)
                row[column] = cell
        row["reason"] = record["reason"] if record else ""
        row["wall_time"] = record["wall_time"] if record else None
        rows.append(row)
    axes = list(cases[0].values) if cases else []
    # A case with no value yet gives the bare name: drop it where the values are lists.
    outputs = [c for c in collected
               if not (c in collect and any(k.startswith(f"{c}.") for k in collected))]
    columns = ["case", "id", *axes, "status", *outputs, "reason", "wall_time"]
    return columns, rows, missing


def statistics(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> dict[str, dict]:
    """Per collected column over the ``ok`` cases: min/mean/max of numbers, the fraction
    true of booleans (a Monte Carlo's success rate), counts of other values."""
    stats = {}
    ok = [row for row in rows if row["status"] == "ok"]
    for column in columns:
        values = [row.get(column) for row in ok if row.get(column) is not None]
        if not values:
            continue
        if all(isinstance(v, bool) for v in values):
            stats[column] = {"count": len(values), "true_fraction": sum(values) / len(values)}
        elif all(isinstance(v, (int, float)) for v in values):
            stats[column] = {"count": len(values), "min": min(values), "max": max(values),
                             "mean": sum(values) / len(values)}
        elif all(isinstance(v, str) for v in values):
            stats[column] = {"count": len(values),
                             "values": {v: values.count(v) for v in sorted(set(values))}}
    return stats
