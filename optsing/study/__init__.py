"""Studies: many runs of one command on Dask — sweeps, grids, Monte Carlo.

A study varies fields of one config (its *axes*) and runs the ordinary command on each
case, on an embedded ``LocalCluster`` or on any Dask cluster, and collects fields of the
cases' results into one table. A finished case is kept and never run again: a study
stopped at any point resumes where it stood.

- :mod:`~optsing.study.spec` — the study's YAML, its cases and their validation;
- :mod:`~optsing.study.worker` — one case on a worker, as the command in a scratch folder;
- :mod:`~optsing.study.folder` — the output folder: case folders and the table;
- :mod:`~optsing.study.run` — the client: what to run, Dask, progress, figures.
"""

from __future__ import annotations

from .run import StudyError, StudyReport, default_workers, run_study
from .spec import AxisSpec, Case, RangeSpec, SamplesSpec, StudySpec, load_study, prepare_cases

__all__ = ["StudySpec", "AxisSpec", "RangeSpec", "SamplesSpec", "Case", "load_study",
           "prepare_cases", "run_study", "default_workers", "StudyReport", "StudyError"]
