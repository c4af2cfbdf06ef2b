"""Sensor faults: how each learner copes with noisier sensors and broken ones.

Read top to bottom: :mod:`~cfql.experiments.faults.experiment` (conditions, fault transforms, the
batched navigation and obstacle-avoidance loops, :func:`run_faults`),
:mod:`~cfql.experiments.faults.analysis` (the drops and which learner degrades least) and
:mod:`~cfql.experiments.faults.rendering` (Markdown table and figure).
"""

from cfql.experiments.faults.analysis import degradation
from cfql.experiments.faults.experiment import (
    CONDITIONS,
    LABELS,
    LEARNERS,
    FaultsConfig,
    avoidance,
    fault_transform,
    navigation,
    run_faults,
    scaled_noise,
    sim_params,
)
from cfql.experiments.faults.rendering import faults_figure, faults_markdown

__all__ = ["CONDITIONS", "LABELS", "LEARNERS", "FaultsConfig", "avoidance", "degradation",
           "fault_transform", "faults_figure", "faults_markdown", "navigation", "run_faults",
           "scaled_noise", "sim_params"]
