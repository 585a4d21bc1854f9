"""Figures as data: matching (design notes, Metrics), rates, tidy tables, dataset runs and
their summary. Nothing here draws or writes a report."""

from doorbench.evaluate.dataset import DatasetResult, run_dataset
from doorbench.evaluate.matching import MatchParams, match_frame
from doorbench.evaluate.summary import Evaluation, summarise

__all__ = [
    "DatasetResult",
    "Evaluation",
    "MatchParams",
    "match_frame",
    "run_dataset",
    "summarise",
]
