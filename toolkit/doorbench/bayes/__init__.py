"""Lee et al.'s Bayesian door/wall classifier ("Door detection algorithm of mobile robot in
hallway using PC-camera"), measured on doorbench recordings.

- :mod:`~doorbench.bayes.params`: ``Tables`` (Tables 2-6, data in ``tables.yaml``) and
  ``BayesParams`` (everything else, each default with its section or reason).
- :mod:`~doorbench.bayes.network`: eq. (1) (read as the normalised product of the five
  p(X | feature)), eq. (2) (entropy in bits), the door / wall / possible-door decision.
- :mod:`~doorbench.bayes.areas`: areas between vertical lines, located with the range scan,
  kept in the world frame through a pass.
- :mod:`~doorbench.bayes.features`: DW, DF, D, DK, OC.
- :mod:`~doorbench.bayes.fit`: tables fitted with scikit-learn, scored against the paper's.
- :mod:`~doorbench.bayes.experiment`: §4.3 on a recording
  (``evaluate_recording(recording, params, detector_params) -> BayesResult``); the report's
  part is :mod:`doorbench.report.bayes`.
"""

from doorbench.bayes.experiment import BayesResult, evaluate_recording
from doorbench.bayes.network import Classification, Features, classify, entropy
from doorbench.bayes.params import BayesParams, Tables

__all__ = [
    "BayesParams",
    "BayesResult",
    "Classification",
    "Features",
    "Tables",
    "classify",
    "entropy",
    "evaluate_recording",
]
