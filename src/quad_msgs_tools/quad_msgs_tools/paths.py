"""Where the suite finds its configuration and shipped data.

Order of search: the ``QUAD_CONFIG_DIR`` environment variable; the repository's
``config/`` (source and editable installs); ``share/quad_damping/config`` under the
install prefix (a colcon build or a wheel install).
"""

import os
import sys
from pathlib import Path

__all__ = ["config_dir", "config_path"]


def config_dir():
    """Return the directory that holds the suite's YAML configuration.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    FileNotFoundError
        If no candidate directory holds ``quad_aligo.yaml``.
    """
    candidates = []
    env = os.environ.get("QUAD_CONFIG_DIR")
    if env:
        candidates.append(Path(env))
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidates.append(parent / "config")
    candidates.append(Path(sys.prefix) / "share" / "quad_damping" / "config")
    for c in candidates:
        if (c / "quad_aligo.yaml").is_file():
            return c
    raise FileNotFoundError(
        "cannot find the suite's config directory (looked for quad_aligo.yaml in "
        + ", ".join(str(c) for c in candidates[:3]) + ", ...); set QUAD_CONFIG_DIR")


def config_path(name):
    """Path of a named file in the config directory (``name`` may already be a path)."""
    p = Path(name)
    if p.is_file():
        return p
    return config_dir() / name
