"""``python -m quad_damping.design.report DIR ...``: the report without ``quad-design``."""

import sys

from quad_damping.design.report.cli import main

sys.exit(main())
