"""The overview figure (suite / paper for every comparable row) and the PNG check."""

from pathlib import Path

import numpy as np

from quad_damping.design.report.common import _finite
from quad_damping.design.report.comparison import AGREE_REL

__all__ = ["COMPARISON_FIGURE", "plot_comparison", "is_png"]

COMPARISON_FIGURE = "comparison_ratio.png"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"



def plot_comparison(rows, path):
    """Chart of suite / paper for every row with two finite, positive numbers.

    Robustness counts are left out (they come from different numbers of trials).

    Parameters
    ----------
    rows : list of dict from :func:`comparison_rows`
    path : str or Path
        PNG to write.

    Returns
    -------
    int
        Number of rows drawn (0: nothing comparable, no file written).
    """
    pick = []
    for r in rows:
        p, s = r["paper_value"], r["suite_value"]
        if r["verdict"] in ("not comparable", "suite only", "n/a") or isinstance(p, bool) or isinstance(s, bool):
            continue
        if (r["key"] or "").startswith("robustness."):     # counts of different trial numbers
            continue
        if _finite(p) and _finite(s) and float(p) > 0 and float(s) > 0:
            pick.append((r["quantity"], float(s) / float(p), r["verdict"]))
    if not pick:
        return 0
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8.0, 0.32 * len(pick) + 1.2))
    y = np.arange(len(pick))[::-1]
    colours = ["#3a8f3a" if v == "agrees" else "#c0392b" for _, _, v in pick]
    q = np.array([v for _, v, _ in pick])
    ax.hlines(y, np.minimum(q, 1.0), np.maximum(q, 1.0), colors=colours, lw=2)
    ax.scatter(q, y, c=colours, s=30, zorder=3)
    ax.set_xscale("log")
    lo, hi = min(q.min(), 0.5), max(q.max(), 2.0)
    ax.set_xlim(lo / 1.5, hi * 1.5)
    ax.axvline(1.0, color="k", lw=0.8)
    ax.axvspan(1.0 - AGREE_REL, 1.0 + AGREE_REL, color="#3a8f3a", alpha=0.15, lw=0)
    ax.set_yticks(y)
    ax.set_yticklabels([q if len(q) <= 55 else q[:52] + "..." for q, _, _ in pick], fontsize=7)
    ax.set_xlabel(f"this suite / paper (green band: within {100 * AGREE_REL:.0f} %)")
    ax.set_title("Paper vs this suite: every number with a value on both sides", fontsize=9)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return len(pick)


def is_png(path):
    """True if ``path`` is a readable, decodable PNG with a non-empty image.

    Checks the signature, then decodes it with matplotlib (Pillow underneath).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    bool
        False for a missing file, a wrong signature or an image that does not decode.
    """
    p = Path(path)
    try:
        with open(p, "rb") as fh:
            if fh.read(8) != _PNG_SIGNATURE:
                return False
        import matplotlib.image as mpimg
        img = mpimg.imread(str(p), format="png")
    except (OSError, ValueError, SyntaxError):
        return False
    return img.ndim >= 2 and img.shape[0] > 0 and img.shape[1] > 0
