"""railstab: lateral stability of railway vehicles.

Frames and units (used everywhere in the package): SI units (m, kg, s, N, rad);
x forward along the track, y lateral to the left, z up (right-handed); yaw psi
about z, roll phi about x, spin/pitch about y.

``railstab.analyze(config)`` runs the main job (:mod:`railstab.main_job`);
it is imported on first use, so ``import railstab`` stays light.
"""

from railstab.errors import RailstabInputError, RunStatus
from railstab.lazy import lazy_attributes

__version__ = "0.1.0"

__all__ = ["AnalysisResult", "RailstabInputError", "RunStatus", "__version__", "analyze"]

#: Public names imported on first use (:mod:`railstab.lazy`).
__getattr__, __dir__ = lazy_attributes(__name__, {"analyze": "main_job",
                                                  "AnalysisResult": "main_job"})
