"""Modal damping with an LQR-designed state estimator (Strain & Shapiro 2012, Sec. V).

The pieces, in signal order, one module each:

1. :mod:`~quad_damping.control.modal.decomposition` -- :func:`modal_decomposition`:
   eigenvectors ``Phi`` of ``M^-1 K`` (unit 2-norm columns, as MATLAB's ``eig`` returns
   them, which is the basis the paper's ``R`` refers to), the diagonal modal mass and
   stiffness, ``q = Phi^-1 x`` and ``P = (Phi^-1)^T Pm`` restricted to the top-mass DOFs
   (no damping actuation below M0); :func:`find_families` -- modes grouped into estimator
   families from the model's symmetry (which Euler DOFs couple) and each mode's
   participation (its dominant DOF); the two highest modes of the suspension are left
   undamped.
2. :mod:`~quad_damping.control.modal.filters` -- :func:`damping_filter_zpk`: the per-mode
   damping filter of Eq. (7), and :func:`mode_gain_for_damping`: its gain ``k`` for a
   target closed-loop damping ratio.
3. :mod:`~quad_damping.control.modal.estimator` -- :func:`design_estimator_gain`: the
   observer gain ``Lm`` of Eq. (8) from LQR duality
   (``scipy.linalg.solve_continuous_are``), ``Q = diag(1/omega_i^2)``, ``R`` per channel.
4. :mod:`~quad_damping.control.modal.config` -- ``config/modal_design.yaml``: loading,
   validation, the suspension it is for, the target damping ratios.
5. :mod:`~quad_damping.control.modal.design` -- :class:`ModalDesign`: all families
   together as one continuous-time controller (Euler top-mass signals and applied Euler
   force in, Euler force out), and its exact discrete-time realisation.
6. :mod:`~quad_damping.control.modal.controller` -- :class:`ModalController` /
   :class:`HybridController`: the step()/block() objects the damping node runs.
7. :mod:`~quad_damping.control.modal.factories` -- the registry's ``'modal'`` and
   ``'hybrid'`` factories.

No rclpy here: pure numerics.
"""

from quad_damping.control.modal.config import load_modal_config, model_of, validate_modal_config
from quad_damping.control.modal.controller import HybridController, ModalController
from quad_damping.control.modal.decomposition import (ModalDecomposition, dof_coupling_groups,
                                                      find_families, modal_decomposition)
from quad_damping.control.modal.design import ModalDesign, design_modal
from quad_damping.control.modal.estimator import FamilyDesign, design_estimator_gain
from quad_damping.control.modal.factories import (make_hybrid_controller, make_hybrid_law,
                                                  make_modal_controller, make_modal_law)
from quad_damping.control.modal.filters import (damping_filter_module, damping_filter_tf,
                                                damping_filter_zpk, mode_gain_for_damping)

# Private helpers that callers of the former single module reach as ``modal._name``
# (the design study, the tests).
from quad_damping.control.modal.decomposition import top_indices  # noqa: F401
from quad_damping.control.modal.design import _zoh  # noqa: F401

__all__ = [
    "ModalDecomposition", "modal_decomposition", "dof_coupling_groups", "find_families",
    "damping_filter_module", "damping_filter_zpk", "damping_filter_tf", "mode_gain_for_damping",
    "design_estimator_gain", "FamilyDesign", "ModalDesign", "design_modal",
    "load_modal_config", "validate_modal_config", "model_of", "ModalController", "HybridController",
    "make_modal_controller", "make_hybrid_controller", "make_modal_law", "make_hybrid_law",
]
