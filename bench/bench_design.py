"""Wall time of designing every multi-mode law for every DOF (issue 3 benchmark).

Runs ``quad_damping.design.multimode_study.design_all`` (4 laws x 6 DOFs plus the velocity
law) on the nominal model, without writing the design file, checks that the result is
the saved design (reproducibility), and writes ``bench/results/design.json``.
Target (issue 3): <= 10 s.
"""

import json
import os
import platform
import resource
import time
from pathlib import Path

from quad_damping.design import multimode_study as ms
from quad_damping.control import load_design

TARGET_S = 10.0


def main():
    from quad_plant_sim.model import build_quad_model
    t0 = time.perf_counter()
    model = build_quad_model()
    t_model = time.perf_counter() - t0
    t0 = time.perf_counter()
    def cpu_total():
        # this process and its finished children (the design's worker processes)
        s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return s.ru_utime + s.ru_stime + c.ru_utime + c.ru_stime
    cpu0 = cpu_total()
    designs = ms.design_all(model)
    wall = time.perf_counter() - t0
    cpu = cpu_total() - cpu0
    saved = load_design()["designs"]
    same = all(designs[law][d]["gain"] == saved[law][d]["gain"]
               and designs[law][d]["modules"] == saved[law][d]["modules"]
               for law in designs for d in designs[law])
    res = {"benchmark": "design_all", "laws": sorted(designs), "dofs": 6,
           "cpus": os.cpu_count(),
           "wall_s": wall, "cpu_s": cpu, "model_build_s": t_model, "target_s": TARGET_S,
           "meets_target": wall <= TARGET_S, "reproduces_saved_design": bool(same),
           "load_average": os.getloadavg()[0], "python": platform.python_version()}
    out = Path(__file__).resolve().parent / "results" / "design.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(res, indent=1))
    print(f"design of {len(designs)} design sets (4 multi-mode laws x 6 DOFs, the yaw "
          f"generic-low-pass variant, velocity x 6): {wall:.1f} s wall, {cpu:.1f} s CPU "
          f"(target {TARGET_S:.0f} s; load average {res['load_average']:.1f}); "
          f"reproduces the saved design: {same}")
    print(f"wrote {out}")
    return res


if __name__ == "__main__":
    main()
