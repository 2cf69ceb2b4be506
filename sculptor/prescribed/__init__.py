"""The prescribed engine: designer-written rules and the cluster activity node (thesis 4.5.5)."""

from sculptor.prescribed.activity import ClusterActivityNode, activation_probability
from sculptor.prescribed.engine import PrescribedEngine

__all__ = ["ClusterActivityNode", "PrescribedEngine", "activation_probability"]
