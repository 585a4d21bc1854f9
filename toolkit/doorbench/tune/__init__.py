"""Threshold tuning: sweeps over configurations, searches (grid, random, Optuna), the papers'
threshold choices, and the resumable store of their figures."""

from doorbench.tune.papers_choices import PAPERS_CHOICES, PapersChoicesResult, run_papers_choices
from doorbench.tune.store import JsonlStore, RecordingFrames
from doorbench.tune.sweep import Execution, SearchSpace
from doorbench.tune.tuning import Objective, TuneResult, TuneSettings, tune

__all__ = [
    "PAPERS_CHOICES",
    "Execution",
    "JsonlStore",
    "Objective",
    "PapersChoicesResult",
    "RecordingFrames",
    "SearchSpace",
    "TuneResult",
    "TuneSettings",
    "run_papers_choices",
    "tune",
]
