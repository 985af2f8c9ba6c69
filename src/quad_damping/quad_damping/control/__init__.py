"""The real-time control path: filters, filter banks, the laws and their registry,
gain states, bumpless switching and the drive guard. Pure Python (no rclpy); the
design studies (:mod:`quad_damping.design`) import from here, never the reverse.

The names most callers need are re-exported here.
"""

from quad_damping.control.gain_states import (GAIN_STATES_FILE, gain_state_multipliers,
                                              load_gain_states)
from quad_damping.control.law import ControllerError, Law
from quad_damping.control.multimode import (DESIGN_FILE, MULTIMODE_LAWS, Controller,
                                            entry_cascade, law_cascade, load_design)
from quad_damping.control.registry import LAW_NAMES, LAWS, law_names, make_controller, register_law

__all__ = ["ControllerError", "Law", "LAWS", "LAW_NAMES", "law_names", "make_controller",
           "register_law", "Controller", "MULTIMODE_LAWS", "DESIGN_FILE", "GAIN_STATES_FILE",
           "load_design", "law_cascade", "entry_cascade", "load_gain_states",
           "gain_state_multipliers"]
