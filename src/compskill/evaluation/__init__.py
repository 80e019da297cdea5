"""Learning from evaluation: features from robot-sensed signals and the learned critic."""

from compskill.evaluation.critic import CRITIC_FORMAT_VERSION, Critic, Evaluation
from compskill.evaluation.features import (
    segment_feature_names,
    segment_features,
    trial_feature_names,
    trial_features,
)

__all__ = [
    "CRITIC_FORMAT_VERSION",
    "Critic",
    "Evaluation",
    "segment_feature_names",
    "segment_features",
    "trial_feature_names",
    "trial_features",
]
