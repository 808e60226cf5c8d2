"""On-policy algorithms of Section 4 (DAgger, IG, MIG, mirror-descent IG) and AOR of Section 9."""

from .aor import AOR
from .base import OnPolicyAlgorithm
from .dagger import DAgger
from .gradient import ImitationGradient, MultipleImitationGradient
from .mirror import MirrorDescentIG

ALGORITHMS = {"dagger": DAgger, "ig": ImitationGradient, "mig": MultipleImitationGradient}

__all__ = ["AOR", "OnPolicyAlgorithm", "DAgger", "ImitationGradient", "MultipleImitationGradient",
           "MirrorDescentIG", "ALGORITHMS"]
