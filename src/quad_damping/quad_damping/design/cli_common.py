"""The ``--suspension`` / ``--designs`` options every ``quad-design`` study shares."""

from __future__ import annotations

from quad_plant_sim import suspension as qsus

from quad_damping.control.bundle import DESIGN_FILES, bundle_dir, check_bundle

__all__ = ["add_suspension_arguments", "suspension_of", "designs_of"]


def add_suspension_arguments(parser, designs=False):
    """Add ``--suspension S`` (and, with ``designs``, ``--designs DIR``) to a subparser."""
    parser.add_argument("--suspension", default=qsus.DEFAULT_SUSPENSION, metavar="S",
                        help="suspension YAML path or name in config/ (default the aLIGO quad)")
    if designs:
        parser.add_argument("--designs", default=None, metavar="DIR",
                            help="design bundle (default the suspension's own; for the quad "
                                 "config/)")


def suspension_of(args):
    """The :class:`~quad_plant_sim.suspension.Suspension` of the parsed ``--suspension``
    (raises ConfigError, a ValueError, naming the field)."""
    return qsus.load(getattr(args, "suspension", None) or qsus.DEFAULT_SUSPENSION)


def designs_of(args, sus, kind, fs=None):
    """The bundle file of ``kind`` (``multimode``, ``modal``, ``gain_states``) for the
    parsed ``--designs`` (default the suspension's bundle), after checking that the
    bundle is the suspension's (ValueError with the reason); None for the shipped quad
    with no ``--designs`` (the defaults)."""
    given = getattr(args, "designs", None)
    if not given and sus.is_default:
        return None
    d = bundle_dir(sus, given)
    if fs is None:
        from quad_damping.control.bundle import load_bundle
        fs = float(load_bundle(d)["sample_rate_hz"])
    reason = check_bundle(d, sus, fs)
    if reason:
        raise ValueError(reason)
    return str(d / DESIGN_FILES[kind])
