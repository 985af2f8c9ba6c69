"""Figures 7-9 of the multi-mode study (paper Sec. VI), written as PNG.

* :func:`plot_velocity_sweep` -- Fig. 7: settling time of each L mode against the
  velocity-damping coefficient;
* :func:`plot_open_loops` -- Fig. 8: open-loop Bode plot of the four laws for a DOF;
* :func:`plot_noise` -- Fig. 9: sensor-noise transmissibility to the test mass, with the
  Table I limit.
"""

import numpy as np

from quad_msgs_tools.conventions import DOFS

from quad_damping.design import analysis as an
from quad_damping.design.multimode_channels import GENERIC_LP_VARIANT, _inner_closed, _model
from quad_damping.design.plotting import pyplot
from quad_damping.control import MULTIMODE_LAWS, entry_cascade, load_design

__all__ = ["plot_velocity_sweep", "plot_open_loops", "plot_noise"]


def plot_velocity_sweep(result, path):
    """Fig. 7: settling time of each L mode vs damping coefficient (PNG)."""
    plt = pyplot()
    sw = result["sweep"]
    c = [p["damping_kg_per_s"] for p in sw]
    nm = max(len(p["mode_settling_times_s"]) for p in sw)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for j in range(min(nm, 4)):
        y = [p["mode_settling_times_s"][j] if j < len(p["mode_settling_times_s"]) else np.nan for p in sw]
        ax.loglog(c, y, label=f"mode {j + 1}")
    ax.loglog(c, [p["settling_time_s"] for p in sw], "k--", label="L3 impulse response")
    o = result["optimum"]
    ax.plot([o["damping_kg_per_s"]], [o["settling_time_s"]], "ko")
    ax.set_xlabel("velocity damping at M0 [kg/s]")
    ax.set_ylabel("settling time to 2 % [s]")
    ax.set_ylim(5, 2000)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title("Fig. 7: velocity damping of the four x modes")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _channel_cascades(designs, dof):
    """``{label: (Cascade, gain, partner_law)}`` of the four laws (and the yaw variant)."""
    d = load_design(designs)
    des = d["designs"]
    out = {law: (*entry_cascade(des[law][dof]), law) for law in MULTIMODE_LAWS}
    var = des.get(GENERIC_LP_VARIANT, {}).get(dof)
    if var is not None:
        out["interrupted, generic LP"] = (*entry_cascade(var), "interrupted")
    return out


def plot_open_loops(model, dof, path, designs=None):
    """Fig. 8: open-loop Bode plot (law x low-pass x plant) of the four laws (PNG)."""
    plt = pyplot()
    model = _model(model)
    f = np.geomspace(0.05, 50, 1500)
    dd = load_design(designs)["designs"]
    fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 6.0))
    for label, (c, g, law) in _channel_cascades(designs, dof).items():
        plant = an.dof_plant(model, dof, reduce="family", closed=_inner_closed(dd[law], dof))
        L = an.loop_response(plant, c, g, f)
        ls = "--" if label != law else "-"
        a1.loglog(f, np.abs(L), ls, label=label)
        a2.semilogx(f, np.degrees(np.angle(L)), ls)
    a1.axhline(1.0, color="k", lw=0.6)
    a1.set_ylabel("|open-loop gain|")
    a1.legend()
    a1.grid(True, which="both", alpha=0.3)
    a2.set_ylabel("phase [deg]")
    a2.set_xlabel("frequency [Hz]")
    a2.grid(True, which="both", alpha=0.3)
    a1.set_title(f"Fig. 8: open loop, {dof}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_noise(model, dof, path, designs=None, inputs=None):
    """Fig. 9: sensor-noise transmissibility to the test mass with the Table I limit (PNG)."""
    plt = pyplot()
    model = _model(model)
    d = load_design(designs)
    inputs = inputs or d["design_inputs"]
    f = np.geomspace(1.0, 50, 800)
    fn = float(inputs["targets"]["noise_frequency_hz"])
    noise10 = an.euler_sensor_noise_asd([fn])[DOFS.index(dof), 0]
    lim = float(inputs["targets"]["noise_limits"][dof])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for label, (c, g, law) in _channel_cascades(d, dof).items():
        P = an.dof_plant(model, dof, reduce="family", closed=_inner_closed(d["designs"][law], dof)).freqresp(f)
        K = g * c.freqresp(f)
        T = np.abs(P[1] * K / (1 + K * P[0]))
        ax.loglog(f, T, "--" if label != law else "-", label=label)
    # limit on the transmissibility: Table I limit / sensor noise, falling as 1/f^2 above 10 Hz
    fl = f[f >= fn]
    ax.loglog(fl, lim / noise10 * (fn / fl) ** 2, "k--", label="upper limit")
    ax.set_xlabel("frequency [Hz]")
    unit = "m/m" if dof in "LTV" else "rad/rad"
    ax.set_ylabel(f"sensor -> test mass [{unit}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"Fig. 9: noise transmissibility, {dof}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
