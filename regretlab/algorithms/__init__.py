"""On-policy algorithms of Section 4 (DAgger, IG, MIG, mirror-descent IG) and AOR of Section 9.

:data:`ALGORITHMS` lists every algorithm by its short name (the CLI's ``--algorithm`` choices);
:func:`make_algorithm` builds one from common options.
"""

from .aor import AOR
from .base import ALGORITHMS, OnPolicyAlgorithm, make_algorithm, register
from .dagger import DAgger
from .gradient import ImitationGradient, MultipleImitationGradient
from .mirror import MirrorDescentIG

__all__ = ["AOR", "OnPolicyAlgorithm", "DAgger", "ImitationGradient", "MultipleImitationGradient",
           "MirrorDescentIG", "ALGORITHMS", "make_algorithm", "register"]
