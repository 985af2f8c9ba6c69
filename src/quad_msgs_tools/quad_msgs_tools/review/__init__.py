"""Offline review of recorded runs (``quad-review``): streaming metrics, figures, HTML.

Public API: :func:`review_bag`, :class:`Reviewer`, :func:`load_review_config`,
:func:`write_report`, :func:`summary_text`, :func:`to_json`. No rclpy here.
"""

from .config import ReviewConfigError, load_review_config
from .core import Reviewer, detect_namespace, review_bag
from .report import summary_text, to_json, write_report

__all__ = ["review_bag", "Reviewer", "detect_namespace", "load_review_config",
           "ReviewConfigError", "write_report", "summary_text", "to_json"]
