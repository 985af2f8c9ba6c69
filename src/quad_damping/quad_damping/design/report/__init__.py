"""``quad-design report DIR``: re-run every design study and write the paper-reproduction report.

The report re-runs, through their public functions, the design studies of the suite:

* ``plant`` -- the mode list of the nominal quad (:func:`quad_plant_sim.model.build_quad_model`);
* ``velocity`` -- the Fig. 7 velocity-damping sweep (:func:`quad_damping.design.multimode_study.velocity_sweep`);
* ``multimode`` -- the multi-mode law designs for every DOF and their Table II style
  evaluation (:func:`~quad_damping.design.multimode_study.design_all`,
  :func:`~quad_damping.design.multimode_study.multimode_report`), Figs. 8-9;
* ``modal`` -- the modal design and the Eq. (12) sweep of ``R`` per estimator family
  (:mod:`quad_damping.design.modal_study`), Figs. 3-5;
* ``robustness`` -- the two Monte Carlo tests of both methods (:func:`quad_damping.design.robustness.run_study`),
  Fig. 6.

and writes into ``DIR``: ``report.html`` (one self-contained page, figures embedded as
base64 PNG), ``report.json`` (every number), the figures as ``*.png`` and
``paper_comparison.md`` (the "paper vs this suite" table). ``--update-docs`` copies the
key figures to ``docs/figures/`` and the table to ``docs/paper_comparison.md``.

The paper's numbers and the Table I limits are read from ``config/paper_reference.yaml``.
A study that fails does not stop the others: its error is recorded in the JSON, shown
on the page, its rows in the table say "not available" with the error, and the command
exits with status 1 after writing everything it could.

Modules: :mod:`~quad_damping.design.report.studies` runs the studies;
:mod:`~quad_damping.design.report.reference` loads the paper's numbers;
:mod:`~quad_damping.design.report.comparison` builds the table;
:mod:`~quad_damping.design.report.markdown`, :mod:`~quad_damping.design.report.html` and
:mod:`~quad_damping.design.report.plots` render it; :mod:`~quad_damping.design.report.outputs`
writes the directory and the docs; :mod:`~quad_damping.design.report.cli` is the subcommand.
:mod:`~quad_damping.design.report.common` holds what they share. Every public name is
re-exported here.
"""

# Names outside __all__ (marked noqa) are re-exported too: the module-level constants and
# the study runner table and verdict rule, which callers and tests reach as report.<name>.
from quad_damping.design.report.cli import add_subcommands, main, run_report
from quad_damping.design.report.common import MULTIMODE_LAWS, STUDIES, ReportError  # noqa: F401
from quad_damping.design.report.comparison import AGREE_REL, _verdict, comparison_rows  # noqa: F401
from quad_damping.design.report.html import render_html
from quad_damping.design.report.markdown import render_markdown
from quad_damping.design.report.outputs import KEY_FIGURES, update_docs, write_outputs, write_report
from quad_damping.design.report.plots import COMPARISON_FIGURE, is_png, plot_comparison  # noqa: F401
from quad_damping.design.report.reference import REFERENCE_FILE, load_paper_reference
from quad_damping.design.report.studies import _RUNNERS, run_studies  # noqa: F401

__all__ = [
    "ReportError", "REFERENCE_FILE", "STUDIES", "KEY_FIGURES", "load_paper_reference",
    "run_studies", "comparison_rows", "render_markdown", "render_html", "write_report",
    "write_outputs",
    "update_docs", "is_png", "plot_comparison", "add_subcommands", "run_report", "main",
]
