"""Names, orders and topic conventions shared by every package of the suite.

Channel names follow LIGO: stages ``M0`` (top), ``L1`` (UIM), ``L2`` (PUM), ``L3`` (test
mass); Euler degrees of freedom ``L, T, V, R, P, Y`` (x, y, z, roll about x, pitch about
y, yaw about z); the six top-mass OSEMs ``F1, F2, F3`` (face), ``LF, RT`` (top) and ``SD``
(side). SI units throughout: m, rad, N, N m, s.
"""

__all__ = [
    "DOFS", "QUAD_STAGES", "OSEM_NAMES", "SUSPOINT_PREFIX", "euler_channels",
    "suspoint_channels", "TOPICS", "DEFAULT_NAMESPACE", "frame_id",
]

#: Euler degrees of freedom in the suite's fixed order (x, y, z, roll, pitch, yaw).
DOFS = ("L", "T", "V", "R", "P", "Y")

#: Stage names of the aLIGO quad, top to bottom.
QUAD_STAGES = ("M0", "L1", "L2", "L3")

#: Top-mass OSEM names in the suite's fixed order.
OSEM_NAMES = ("F1", "F2", "F3", "LF", "RT", "SD")

#: Prefix of the suspension-point (cage / isolation table) input channels.
SUSPOINT_PREFIX = "SP"

#: Default namespace of one suspension's nodes and topics.
DEFAULT_NAMESPACE = "/quad"

#: Topic names, relative to the suspension's namespace unless they start with '/'.
TOPICS = {
    "osem": "osem",                  # sensor_msgs/JointState, position = OSEM reading [m]
    "drive": "drive",                # sensor_msgs/JointState, effort = coil force [N]
    "wrench": "damping/wrench",      # geometry_msgs/WrenchStamped, Euler-basis M0 force/torque
    "truth": "truth",                # sensor_msgs/JointState, every stage's Euler displacement
    "supervisor_state": "supervisor/state",    # std_msgs/String
    "metrics": "supervisor/metrics",           # std_msgs/String (JSON)
    "events": "events",              # std_msgs/String (JSON): kicks, switches, trips
    "diagnostics": "/diagnostics",   # diagnostic_msgs/DiagnosticArray
    "clock": "/clock",               # rosgraph_msgs/Clock (lockstep mode)
}


def euler_channels(stages=QUAD_STAGES):
    """Channel names ``STAGE.DOF`` for the given stages, stage-major.

    Parameters
    ----------
    stages : sequence of str
        Stage names, top to bottom.

    Returns
    -------
    list of str
        ``6 * len(stages)`` names, e.g. ``['M0.L', 'M0.T', ..., 'L3.Y']``.
    """
    return [f"{s}.{d}" for s in stages for d in DOFS]


def suspoint_channels():
    """Names of the six suspension-point displacement inputs, ``['SP.L', ..., 'SP.Y']``."""
    return [f"{SUSPOINT_PREFIX}.{d}" for d in DOFS]


def frame_id(namespace, stage="M0"):
    """``header.frame_id`` of a stage's stamped messages: ``<namespace>/<stage>`` without
    the leading slash (tf2 frame names have none), e.g. ``'h1/etmx/M0'``; ``'M0'`` in the
    root namespace.

    Parameters
    ----------
    namespace : str
        The node's namespace (``/quad``, ``/h1/etmx``, ``/``).
    stage : str
        Stage name (``M0`` for the OSEMs, the coils and the top-mass wrench).
    """
    ns = str(namespace).strip("/")
    return f"{ns}/{stage}" if ns else str(stage)
