"""Figure helper shared by the design studies."""

__all__ = ["pyplot"]


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend.

    matplotlib is imported on the first call only, so that the studies run without it
    until a figure is asked for.

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
