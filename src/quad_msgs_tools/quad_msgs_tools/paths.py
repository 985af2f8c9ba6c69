"""Where the suite finds its configuration.

The suite's YAML configuration (``config/`` in the repository) is installed by this,
the bottom package, to ``share/quad_msgs_tools/config``; every package asks here. Order
of search:

1. the ``QUAD_CONFIG_DIR`` environment variable (a lab's own configuration);
2. the ament index, on a ROS install (``colcon build`` then ``source install/setup.bash``):
   ``get_package_share_directory('quad_msgs_tools')/config``;
3. the source tree (a source checkout or an editable install): the ``config/`` folder of
   the repository this module sits in, recognised by its layout (``config/`` beside
   ``src/quad_msgs_tools``), not by any file in it;
4. ``share/quad_msgs_tools/config`` under ``sys.prefix`` (a wheel install).
"""

import os
import sys
from pathlib import Path

__all__ = ["config_dir", "config_path", "PACKAGE"]

#: The package that installs the configuration.
PACKAGE = "quad_msgs_tools"


def _ament_share():
    try:
        from ament_index_python.packages import (PackageNotFoundError,
                                                 get_package_share_directory)
    except ImportError:           # no ROS install: only the source tree and prefix count
        return None
    try:
        return Path(get_package_share_directory(PACKAGE)) / "config"
    except (PackageNotFoundError, ValueError, LookupError, OSError):  # OSError: no AMENT_PREFIX_PATH
        return None


def _source_tree():
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "src" / PACKAGE).is_dir() and (parent / "config").is_dir():
            return parent / "config"
    return None


def candidates():
    """The directories searched, in order (list of pathlib.Path; absent ones skipped)."""
    out = []
    env = os.environ.get("QUAD_CONFIG_DIR")
    if env:
        out.append(Path(env))
    for c in (_ament_share(), _source_tree(),
              Path(sys.prefix) / "share" / PACKAGE / "config"):
        if c is not None:
            out.append(c)
    return out


def config_dir():
    """Return the directory that holds the suite's YAML configuration.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    FileNotFoundError
        If no candidate is a directory (the message lists them).
    """
    tried = candidates()
    for c in tried:
        if c.is_dir():
            return c
    raise FileNotFoundError("cannot find the suite's config directory; looked in "
                            + ", ".join(str(c) for c in tried) + "; set QUAD_CONFIG_DIR")


def config_path(name):
    """Path of a named file in the config directory (``name`` may already be a path)."""
    p = Path(name)
    if p.is_file():
        return p
    return config_dir() / name
