"""Phase-field solver for 3D vesicle dynamics (Biben, Kassner & Misbah, PRE 71, 041921, 2005).

Main entry points: :class:`vesiclecore.config.SimulationParameters` (validated inputs),
:class:`vesiclecore.simulation.Simulation` (the time loop) and the ``vesicle`` command line.
"""

from vesiclecore import _environment  # noqa: F401  (the threading policy, before numba/pyfftw load)

__version__ = "0.1.0"
