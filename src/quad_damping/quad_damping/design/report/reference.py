"""The paper's numbers: loading and checking ``config/paper_reference.yaml``."""

from pathlib import Path

import yaml

from quad_msgs_tools.paths import config_path

from quad_damping.design.report.common import MULTIMODE_LAWS, ReportError

__all__ = ["REFERENCE_FILE", "load_paper_reference"]

REFERENCE_FILE = "paper_reference.yaml"

_REQUIRED = {
    "table_I": ("limits_at_10hz", "band_hz"),
    "plant": ("lowest_x_mode_hz", "highest_roll_mode_hz", "n_modes", "modes_below_5hz",
              "damped_band_hz", "undamped_bounce_hz", "undamped_roll_hz", "decay_time_goal_s"),
    "velocity_damping": ("settling_time_s", "decay_time_s", "damping_kg_per_s"),
    "multimode": ("table_II_settling_time_s", "interrupted_quicker_pct",
                  "interrupted_decay_time_s", "all_meet_noise_limit", "x_floor_s"),
    "modal": ("R_opt_x", "J_at_optimum_below", "x_noise_limit_met"),
    "robustness": ("trials", "parameter_variation", "sensing_errors"),
    "conclusions": ("x_modal_faster", "multimode_more_robust"),
    "reference_modes_2005_hz": ("L/P", "T/R", "Y", "V"),
}


def load_paper_reference(path=None):
    """Load and check the paper's numbers (``config/paper_reference.yaml``).

    Parameters
    ----------
    path : str or Path or dict, optional
        A file, or an already-loaded ``paper_reference`` mapping.

    Returns
    -------
    dict
        The ``paper_reference`` mapping (sections ``table_I``, ``plant``,
        ``velocity_damping``, ``multimode``, ``modal``, ``robustness``,
        ``reference_modes_2005_hz``).

    Raises
    ------
    ReportError
        If the file is missing or unreadable, or a section or key is missing.
    """
    if isinstance(path, dict):
        ref = path
        where = "reference mapping"
    else:
        p = config_path(path or REFERENCE_FILE)
        where = str(p)
        if not Path(p).is_file():
            raise ReportError(f"reference file {p} not found")
        try:
            with open(p) as fh:
                doc = yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            raise ReportError(f"{p}: not valid YAML ({exc})") from exc
        if not isinstance(doc, dict) or not isinstance(doc.get("paper_reference"), dict):
            raise ReportError(f"{p}: needs a top-level 'paper_reference' mapping")
        ref = doc["paper_reference"]
    for sec, keys in _REQUIRED.items():
        if not isinstance(ref.get(sec), dict):
            raise ReportError(f"{where}: missing section paper_reference.{sec}")
        missing = [k for k in keys if k not in ref[sec]]
        if missing:
            raise ReportError(f"{where}: paper_reference.{sec} lacks {missing}")
    laws = ref["multimode"]["table_II_settling_time_s"]
    if not isinstance(laws, dict) or set(laws) != set(MULTIMODE_LAWS):
        raise ReportError(f"{where}: multimode.table_II_settling_time_s must give {list(MULTIMODE_LAWS)}")
    for test in ("parameter_variation", "sensing_errors"):
        t = ref["robustness"][test]
        if not isinstance(t, dict) or set(t) != {"modal", "multimode"}:
            raise ReportError(f"{where}: robustness.{test} must give 'modal' and 'multimode' counts")
    return ref
