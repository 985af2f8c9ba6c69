"""Linear rigid-body model of an N-stage suspension chain, from physical parameters.

Method
------
Each stage is a rigid body with 6 generalised coordinates: the displacement of its centre
of mass along world x, y, z [m] and a small rotation vector about world x, y, z [rad].
Each blade tip adds one coordinate: its displacement along the blade's compliance axis,
which is fixed in the body the blade is mounted on (the tip is rigid with that body in
every other direction). The suspension point ``SP`` is a rigid body with 6 coordinates
that are inputs.

The total potential energy is

    U = sum_b m_b g z_b  +  sum_wires k_w (l - l0)^2 / 2  +  sum_tips k_t (w - w0)^2 / 2

with each wire end point p = c + exp([theta]x) R (r + w n) (w only for an end on a blade
tip). Its gradient and Hessian are assembled analytically by the chain rule through the
end points: for a wire with tension T, length l and unit vector u the Hessian with
respect to the end-point separation is k u u^T + (T / l) (I - u u^T), and each end adds the
second-order rotation term of p contracted with the end force f (this is where the
offset ("d") of the break-off points from the centres of mass enters):
(f a^T + a f^T) / 2 - (f . a) I with a the world lever arm, and (n x f) for the
rotation-tip cross term.

The rest lengths l0 and blade rest positions w0 are those for which the nominal geometry
of the configuration is in static equilibrium (tensions from statics). Newton iteration
on the analytic gradient and Hessian then finds the equilibrium (needed when the
geometry is perturbed) and the model is the Hessian there; the massless blade tips are
removed exactly by static condensation (Schur complement). This gives M x'' + K x =
F + G x_sp, with G the coupling to suspension-point displacement. Structural loss is a
viscous equivalent per mode at the configured Q (see :attr:`SuspensionModel.C`).

Wire axial stiffness is k_w = E pi r^2 / l with l the configured (loaded) length, the
convention of the 2005 aLIGO model. Physics notes and the validation table:
``docs/model.md``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg
import scipy.signal

from quad_msgs_tools.conventions import DOFS, euler_channels, suspoint_channels

from .config import SUSPOINT, ConfigError, SuspensionSpec, load_suspension

__all__ = [
    "Mode", "StateSpaceModel", "DiscreteStateSpaceModel", "SuspensionModel",
    "build_model", "build_quad_model", "perturb_spec", "apply_adjustments", "nominal_com_m",
    "FAMILIES", "modal_frequency_response",
    "MIN_TENSION_FRACTION",
]

#: Mode families by the Euler DOFs that carry their kinetic energy.
FAMILIES = {"L/P": ("L", "P"), "T/R": ("T", "R"), "Y": ("Y",), "V": ("V",)}

_DOF_FAMILY = {d: fam for fam, ds in FAMILIES.items() for d in ds}

#: A wire carrying less than this fraction of its set's mean tension at the nominal
#: geometry is near-slack, an error at load time. The sets of a suspension share their
#: load nearly equally by design, and the paper's perturbation (whole attachment planes
#: moved by +-1 mm, inertias varied) moves no wire's share by more than 1e-13 of the mean
#: (100 draws of the quad and the triple example); a wire below a tenth of the mean is
#: one whose attachment the configured geometry puts (nearly) on the balance line of
#: the others, so a sub-millimetre assembly error slackens it, and its pendulum
#: stiffness T / l is a tenth of its neighbours'. Design choice.
MIN_TENSION_FRACTION = 0.1


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rotation(theta):
    """exp([theta]x) by Rodrigues' formula."""
    ang = np.linalg.norm(theta)
    if ang < 1e-12:
        return np.eye(3) + _skew(theta)
    k = _skew(theta / ang)
    return np.eye(3) + np.sin(ang) * k + (1 - np.cos(ang)) * (k @ k)


# ------------------------------------------------------------------ public records

@dataclass(frozen=True)
class Mode:
    """One normal mode of the undamped model.

    Attributes
    ----------
    frequency_hz : float
    family : str
        ``'L/P'``, ``'T/R'``, ``'Y'`` or ``'V'``: the DOF set carrying most kinetic energy.
    dominant : str
        Channel (``'L3.V'``) with the largest share of the kinetic energy.
    shape : numpy.ndarray, shape (n,)
        Mode shape, mass-normalised (shape @ M @ shape = 1) [m, rad per sqrt(kg)].
    participation : numpy.ndarray, shape (n,)
        Kinetic-energy fraction of each channel (sums to 1).
    """

    frequency_hz: float
    family: str
    dominant: str
    shape: np.ndarray = field(repr=False)
    participation: np.ndarray = field(repr=False)


@dataclass(frozen=True)
class StateSpaceModel:
    """Continuous state space x' = A x + B u, y = C x + D u with named signals."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    state_names: list
    input_names: list
    output_names: list

    def input_index(self, name):
        """Column of ``B`` for input ``name``."""
        return self.input_names.index(name)

    def output_index(self, name):
        """Row of ``C`` for output ``name``."""
        return self.output_names.index(name)


@dataclass(frozen=True)
class DiscreteStateSpaceModel(StateSpaceModel):
    """Discrete state space x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]."""

    dt: float = 0.0


# ------------------------------------------------------------------ assembly

class _Assembly:
    """Indexing and energy evaluation of one suspension spec (internal)."""

    def __init__(self, spec: SuspensionSpec):
        self.spec = spec
        self.stage_names = spec.stage_names
        nb = len(self.stage_names)
        self.nq = 6 * nb
        # bodies: 0 = SP, 1..nb = stages
        self.body_index = {SUSPOINT: 0}
        self.body_index.update({n: i + 1 for i, n in enumerate(self.stage_names)})
        tips = []          # (mount body, axis local, stiffness, wire set index, tip index)
        tip_of_wire = {}
        for si, ws in enumerate(spec.wire_sets):
            if ws.blades is None:
                continue
            for ti, (wires, k) in enumerate(zip(ws.blades.tips, ws.blades.stiffness_n_m)):
                t = len(tips)
                tips.append((self.body_index[ws.upper], ws.blades.axis, k, si, ti))
                for j in wires:
                    tip_of_wire[(si, j)] = t
        self.nt = len(tips)
        self.tip_body = np.array([t[0] for t in tips], dtype=int)
        self.tip_axis = np.array([t[1] for t in tips]).reshape(-1, 3)
        self.tip_k = np.array([t[2] for t in tips], dtype=float)
        self.n_all = self.nq + self.nt + 6
        # wires, flattened
        wa_body, wa_r, wa_tip, wb_body, wb_r, ea, lset, wset = [], [], [], [], [], [], [], []
        for si, ws in enumerate(spec.wire_sets):
            for j in range(ws.count):
                wa_body.append(self.body_index[ws.upper])
                wa_r.append(ws.upper_points_m[j])
                wa_tip.append(tip_of_wire.get((si, j), -1))
                wb_body.append(self.body_index[ws.lower])
                wb_r.append(ws.lower_points_m[j])
                ea.append(ws.youngs_modulus_pa * np.pi * ws.radius_m ** 2)
                lset.append(ws.length_m)
                wset.append((si, j))
        self.wa_body = np.array(wa_body)
        self.wa_r = np.array(wa_r)
        self.wa_tip = np.array(wa_tip)
        self.wb_body = np.array(wb_body)
        self.wb_r = np.array(wb_r)
        self.ea = np.array(ea)
        self.l_nominal = np.array(lset)
        # Axial stiffness E pi r^2 / l at the configured (loaded) length, the convention
        # of the 2005 model; the wire is a linear spring about its rest length l0.
        self.k_w = self.ea / self.l_nominal
        self.wire_id = wset
        self.nw = len(wset)
        self.masses = np.array([s.mass_kg for s in spec.stages])
        self.inertias = np.array([s.inertia_kg_m2 for s in spec.stages])
        # index arrays of each end's coordinates in the full vector
        self.idx_a = [self._body_idx(b) + ([self.nq + t] if t >= 0 else [])
                      for b, t in zip(self.wa_body, self.wa_tip)]
        self.idx_b = [self._body_idx(b) for b in self.wb_body]

    def _body_idx(self, b):
        if b == 0:
            base = self.nq + self.nt
        else:
            base = 6 * (b - 1)
        return list(range(base, base + 6))

    # -- geometry -------------------------------------------------------------
    def nominal_state(self):
        """Body positions from the wire lengths, nominal orientation, tips at w = 0."""
        nb = len(self.stage_names)
        c = np.zeros((nb + 1, 3))
        for i, name in enumerate(self.stage_names):
            zs = []
            for ws in self.spec.wire_sets:
                if ws.lower != name:
                    continue
                up = c[self.body_index[ws.upper]]
                if ws.vertical_span_m is not None:
                    zs.append(up[2] - ws.vertical_span_m)
                    continue
                top = up + ws.upper_points_m
                horiz = np.hypot(*(top[:, :2] - ws.lower_points_m[:, :2]).T)
                zs.extend(top[:, 2] - np.sqrt(ws.length_m ** 2 - horiz ** 2)
                          - ws.lower_points_m[:, 2])
            c[i + 1, 2] = np.mean(zs)
        rot = np.repeat(np.eye(3)[None], nb + 1, axis=0)
        return c, rot, np.zeros(self.nt)

    def _ends(self, c, rot, w):
        aa = np.einsum("wij,wj->wi", rot[self.wa_body], self.wa_r)
        nwa = np.zeros((self.nw, 3))
        has_tip = self.wa_tip >= 0
        if self.nt:
            ax = np.einsum("wij,wj->wi", rot[self.wa_body[has_tip]],
                           self.tip_axis[self.wa_tip[has_tip]])
            nwa[has_tip] = ax
            aa[has_tip] += w[self.wa_tip[has_tip], None] * ax
        ab = np.einsum("wij,wj->wi", rot[self.wb_body], self.wb_r)
        pa = c[self.wa_body] + aa
        pb = c[self.wb_body] + ab
        return aa, ab, nwa, pa, pb

    def wire_unit_jacobians(self, c, rot, w):
        """Per wire: d(length)/d(coordinates) as (index list, row) pairs."""
        aa, ab, nwa, pa, pb = self._ends(c, rot, w)
        d = pa - pb
        length = np.linalg.norm(d, axis=1)
        u = d / length[:, None]
        rows = []
        for i in range(self.nw):
            ga = np.concatenate([u[i], np.cross(aa[i], u[i])])
            if self.wa_tip[i] >= 0:
                ga = np.concatenate([ga, [nwa[i] @ u[i]]])
            gb = -np.concatenate([u[i], np.cross(ab[i], u[i])])
            rows.append((ga, gb))
        return length, rows

    def energy(self, c, rot, w, l0, w0):
        """Total potential energy [J] (used by the line search)."""
        _, _, _, pa, pb = self._ends(c, rot, w)
        length = np.linalg.norm(pa - pb, axis=1)
        k = self.k_w
        u_el = 0.5 * np.sum(k * (length - l0) ** 2)
        u_bl = 0.5 * np.sum(self.tip_k * (w - w0) ** 2)
        u_g = self.spec.gravity_m_s2 * np.sum(self.masses * c[1:, 2])
        return u_el + u_bl + u_g

    def grad_hess(self, c, rot, w, l0, w0, hessian=True):
        """Gradient (n_all,) and Hessian (n_all, n_all) of the potential energy.

        Coordinates: stages' [dc, dtheta] (6 each), tips' dw, SP's [dc, dtheta], with
        rotation increments composed on the left (world axes).
        """
        aa, ab, nwa, pa, pb = self._ends(c, rot, w)
        d = pa - pb
        length = np.linalg.norm(d, axis=1)
        u = d / length[:, None]
        k = self.k_w
        tension = k * (length - l0)
        grad = np.zeros(self.n_all)
        hess = np.zeros((self.n_all, self.n_all)) if hessian else None
        eye = np.eye(3)
        for i in range(self.nw):
            ui, ti = u[i], tension[i]
            ja = np.zeros((3, len(self.idx_a[i])))
            ja[:, :3] = eye
            ja[:, 3:6] = -_skew(aa[i])
            if self.wa_tip[i] >= 0:
                ja[:, 6] = nwa[i]
            jb = np.zeros((3, 6))
            jb[:, :3] = eye
            jb[:, 3:6] = -_skew(ab[i])
            ia, ib = self.idx_a[i], self.idx_b[i]
            grad[ia] += ja.T @ (ti * ui)
            grad[ib] -= jb.T @ (ti * ui)
            if not hessian:
                continue
            uu = np.outer(ui, ui)
            hd = k[i] * uu + (ti / length[i]) * (eye - uu)
            idx = ia + ib
            j = np.hstack([ja, -jb])
            hess[np.ix_(idx, idx)] += j.T @ hd @ j
            # second-order terms of the end points, contracted with the end forces
            for f, a, base in ((ti * ui, aa[i], ia[3]), (-ti * ui, ab[i], ib[3])):
                blk = 0.5 * (np.outer(f, a) + np.outer(a, f)) - (f @ a) * eye
                hess[base:base + 3, base:base + 3] += blk
            if self.wa_tip[i] >= 0:
                cross = np.cross(nwa[i], ti * ui)
                hess[ia[3]:ia[3] + 3, ia[6]] += cross
                hess[ia[6], ia[3]:ia[3] + 3] += cross
        g = self.spec.gravity_m_s2
        grad[2:self.nq:6] += self.masses * g
        if self.nt:
            tip_idx = np.arange(self.nq, self.nq + self.nt)
            grad[tip_idx] += self.tip_k * (w - w0)
            if hessian:
                hess[tip_idx, tip_idx] += self.tip_k
        if hessian:
            hess = 0.5 * (hess + hess.T)
        return grad, hess, tension

    # -- statics ----------------------------------------------------------------
    def rest_from_statics(self, c, rot, w):
        """Rest lengths and blade rest positions making (c, rot, w) an equilibrium."""
        length, rows = self.wire_unit_jacobians(c, rot, w)
        nfree = self.nq
        a = np.zeros((nfree, self.nw))
        for i, (ga, gb) in enumerate(rows):
            ia = self.idx_a[i][:6]
            ib = self.idx_b[i]
            if ia[0] < self.nq:
                a[ia, i] += ga[:6]
            a[ib, i] += gb
        g0 = np.zeros(nfree)
        g0[2::6] = self.masses * self.spec.gravity_m_s2
        tension, *_ = np.linalg.lstsq(a, -g0, rcond=None)
        for i, t in enumerate(tension):
            if t <= 0:
                si, j = self.wire_id[i]
                raise ConfigError(
                    f"wire_sets[{si}]: wire {j} would need a tension of {t:.3g} N to hold "
                    "the nominal geometry; a wire cannot push, so no hanging equilibrium "
                    "exists")
        self.check_near_slack(tension, "at the configured geometry")
        l0 = length - tension / self.k_w
        # tip equilibrium along the compliance axis: k_t (w - w0) + sum T (u . n) = 0
        w0 = np.array(w, dtype=float)
        for i, (ga, _) in enumerate(rows):
            t = self.wa_tip[i]
            if t >= 0:
                w0[t] += tension[i] * ga[6] / self.tip_k[t]
        return l0, w0

    def check_near_slack(self, tension, where):
        """Raise :class:`ConfigError` if a wire carries less than
        :data:`MIN_TENSION_FRACTION` of its set's mean tension (the message names the
        set, the wire and the tensions)."""
        sets = {}
        for i, (si, j) in enumerate(self.wire_id):
            sets.setdefault(si, []).append((j, float(tension[i])))
        for si, wires in sets.items():
            mean = float(np.mean([t for _, t in wires]))
            for j, t in wires:
                if t < MIN_TENSION_FRACTION * mean:
                    ws = self.spec.wire_sets[si]
                    tens = ", ".join(f"{x:.3g}" for _, x in wires)
                    raise ConfigError(
                        f"wire_sets[{si}] ({ws.name}): wire {j} is near-slack {where}: "
                        f"{t:.3g} N, {100 * t / mean:.2g} % of the set's mean {mean:.3g} N "
                        f"(tensions {tens} N; limit {100 * MIN_TENSION_FRACTION:g} %); the "
                        f"statics leave it (almost) unloaded, so an assembly error of a "
                        f"fraction of a mm slackens it: place upper_points_m / "
                        f"lower_points_m so that the set shares the weight of {ws.lower} "
                        f"(e.g. symmetric about its centre of mass)")

    def solve_equilibrium(self, c, rot, w, l0, w0, max_iter=60):
        """Newton iteration to the static equilibrium (SP fixed)."""
        c, rot, w = c.copy(), rot.copy(), w.copy()
        free = np.arange(self.nq + self.nt)
        weight = np.sum(self.masses) * self.spec.gravity_m_s2
        energy = self.energy(c, rot, w, l0, w0)
        for it in range(max_iter):
            grad, hess, _ = self.grad_hess(c, rot, w, l0, w0)
            gf = grad[free]
            # forces [N] and torques [N m] relative to the total weight
            if np.max(np.abs(gf)) < 1e-10 * weight:
                return c, rot, w, it
            hf = hess[np.ix_(free, free)]
            try:
                step = -np.linalg.solve(hf, gf)
            except np.linalg.LinAlgError:
                raise ConfigError("equilibrium: the stiffness matrix is singular; the "
                                  "suspension has an unrestrained degree of freedom") from None
            alpha = 1.0
            for _ in range(30):
                cn, rn, wn = self._apply(c, rot, w, alpha * step)
                en = self.energy(cn, rn, wn, l0, w0)
                if en <= energy + 1e-12 * abs(energy) or alpha < 1e-6:
                    break
                alpha *= 0.5
            c, rot, w, energy = cn, rn, wn, en
        raise ConfigError(f"equilibrium: Newton iteration did not converge in {max_iter} "
                          f"steps (residual force {np.max(np.abs(gf)):.3g} N); no static "
                          "equilibrium was found near the configured geometry")

    def _apply(self, c, rot, w, step):
        c = c.copy()
        rot = rot.copy()
        nb = len(self.stage_names)
        s = step[:self.nq].reshape(nb, 6)
        c[1:] += s[:, :3]
        for b in range(nb):
            rot[b + 1] = _rotation(s[b, 3:]) @ rot[b + 1]
        return c, rot, w + step[self.nq:self.nq + self.nt]

    def mass_matrix(self, rot):
        nb = len(self.stage_names)
        m = np.zeros((self.nq, self.nq))
        for b in range(nb):
            i = 6 * b
            m[i:i + 3, i:i + 3] = self.masses[b] * np.eye(3)
            r = rot[b + 1]
            m[i + 3:i + 6, i + 3:i + 6] = r @ self.inertias[b] @ r.T
        return m


# ------------------------------------------------------------------ the model

class SuspensionModel:
    """Linearised suspension: M x'' + C x' + K x = F + G x_sp.

    Build with :func:`build_model` or :func:`build_quad_model`; see
    ``docs/architecture.md`` for the interface. Arrays are read-only.

    Attributes
    ----------
    spec : SuspensionSpec
    stages : tuple of str
    dof_names : list of str
        ``['M0.L', ..., 'L3.Y']``, n = 6 * len(stages).
    M, K : numpy.ndarray, shape (n, n)
        Mass [kg, kg m^2] and stiffness [N/m, N m/rad] matrices.
    G : numpy.ndarray, shape (n, 6)
        Generalised force per unit suspension-point displacement ``SP.L .. SP.Y``
        [N/m, N/rad, N m/m, N m/rad].
    C : numpy.ndarray, shape (n, n)
        Viscous equivalent of the structural loss. ``loss.model: modal`` (default):
        every mode gets damping ratio 1 / (2 Q) at its own frequency,
        C = M Phi diag(2 zeta w_i) Phi^T M with Phi mass-normalised; this C is dense,
        so it adds a direct path between all stages that dominates the top-to-bottom
        transfer functions far above the modes (relative error of M0.L -> L3.L at Q 1e6:
        2e-7 at 10 Hz, 3e-4 at 20 Hz, 1.5 % at 30 Hz, x2.5 at 50 Hz).
        ``loss.model: rayleigh``: C = a M + b K with zeta = 1 / (2 Q) at the lowest and
        highest modes (Q up to ~3x higher between); it keeps the coupling topology of
        K, so the high-frequency roll-off is exact.
    equilibrium : dict
        ``com_m`` (n_stages, 3) c.o.m. positions, ``rotation`` (n_stages, 3, 3),
        ``tension_n`` per wire set (array per wire), ``newton_iterations``.
    """

    def __init__(self, spec, M, K, G, equilibrium, perturbation=None, rest=None,
                 adjustments=None):
        self.spec = spec
        # wire rest lengths and blade rest positions, kept by perturbed() models
        self._rest = rest
        self.stages = spec.stage_names
        self.dof_names = euler_channels(self.stages)
        self.suspoint_names = suspoint_channels()
        self.M = M
        self.K = K
        self.G = G
        self.equilibrium = equilibrium
        self.perturbation = perturbation or {}
        # given (fitted) adjustments of adjusted() models, in apply_adjustments' form
        self.adjustments = adjustments or {}
        w2, phi = scipy.linalg.eigh(K, M)
        if w2[0] <= 0:
            part = phi[:, 0] * (M @ phi[:, 0])
            chan = self.dof_names[int(np.argmax(np.abs(part)))]
            stage = chan.split(".")[0]
            fields = [f"wire_sets[{i}].lower_points_m" for i, ws in enumerate(spec.wire_sets)
                      if ws.lower == stage]
            fields += [f"wire_sets[{i}].upper_points_m"
                       for i, ws in enumerate(spec.wire_sets) if ws.upper == stage]
            raise ConfigError(
                f"equilibrium: no stable equilibrium ({', '.join(fields)}): the hanging "
                f"position is unstable in {chan} (eigenvalue {w2[0]:.3g} s^-2 < 0); check "
                "the heights of those attachment points relative to the centre of mass")
        self._w = np.sqrt(w2)
        self._phi = phi
        zeta = 1.0 / (2.0 * spec.mechanical_q)
        if spec.damping_model == "rayleigh":
            w1, wn = self._w[0], self._w[-1]
            beta = 2.0 * zeta / (w1 + wn)
            alpha = beta * w1 * wn
            self.C = alpha * M + beta * K
        else:
            mp = M @ phi
            self.C = mp @ np.diag(2.0 * zeta * self._w) @ mp.T
        for a in (self.M, self.K, self.G, self.C, self._w, self._phi):
            a.setflags(write=False)
        self._modes = None

    @property
    def n(self):
        """Number of generalised coordinates (6 per stage)."""
        return len(self.dof_names)

    def __repr__(self):
        f = self.frequencies_hz()
        return (f"SuspensionModel({self.spec.name!r}, stages={self.stages}, "
                f"{self.n} modes {f[0]:.4g}-{f[-1]:.4g} Hz"
                + (", perturbed" if self.perturbation else "")
                + (", adjusted" if self.adjustments else "") + ")")

    # -- modes ----------------------------------------------------------------
    def modes(self):
        """Normal modes sorted by frequency.

        Returns
        -------
        list of Mode
            Family and dominant channel by kinetic-energy participation: the share of
            channel j in mode i is phi_ij (M phi_i)_j (mass-normalised phi).
        """
        if self._modes is None:
            out = []
            dofs = [name.split(".")[1] for name in self.dof_names]
            for i in range(self.n):
                phi = self._phi[:, i]
                part = phi * (self.M @ phi)
                part = part / np.sum(part)
                fam_share = {f: 0.0 for f in FAMILIES}
                for j, d in enumerate(dofs):
                    fam_share[_DOF_FAMILY[d]] += part[j]
                family = max(fam_share, key=fam_share.get)
                dominant = self.dof_names[int(np.argmax(part))]
                # sign convention: largest component positive
                s = phi if phi[np.argmax(np.abs(phi))] > 0 else -phi
                out.append(Mode(float(self._w[i] / (2 * np.pi)), family, dominant,
                                s.copy(), part))
            self._modes = out
        return list(self._modes)

    def frequencies_hz(self):
        """Mode frequencies [Hz], ascending, shape (n,)."""
        return self._w / (2 * np.pi)

    # -- state space ----------------------------------------------------------
    def _select(self, inputs, outputs):
        if inputs is None:
            inputs = list(self.dof_names) + list(self.suspoint_names)
        if outputs is None:
            outputs = list(self.dof_names)
        inputs, outputs = list(inputs), list(outputs)
        n = self.n
        s_in = np.zeros((n, len(inputs)))
        for k, name in enumerate(inputs):
            if name in self.dof_names:
                s_in[self.dof_names.index(name), k] = 1.0
            elif name in self.suspoint_names:
                s_in[:, k] = self.G[:, self.suspoint_names.index(name)]
            else:
                raise ValueError(f"unknown input {name!r}; inputs are {self.dof_names} "
                                 f"and {self.suspoint_names}")
        s_out = np.zeros((len(outputs), n))
        for k, name in enumerate(outputs):
            if name not in self.dof_names:
                raise ValueError(f"unknown output {name!r}; outputs are {self.dof_names}")
            s_out[k, self.dof_names.index(name)] = 1.0
        return inputs, outputs, s_in, s_out

    def state_space(self, inputs=None, outputs=None):
        """Continuous state space with states [x; x'].

        Parameters
        ----------
        inputs : list of str, optional
            Generalised forces / torques ``'M0.L' ... 'L3.Y'`` [N, N m] and
            suspension-point displacements ``'SP.L' ... 'SP.Y'`` [m, rad]. Default: all
            forces then all ``SP.*``.
        outputs : list of str, optional
            Displacements ``'M0.L' ... 'L3.Y'`` [m, rad]. Default: all.

        Returns
        -------
        StateSpaceModel
            A (2n, 2n), B (2n, n_in), C (n_out, 2n), D (n_out, n_in) zeros.

        Notes
        -----
        Suspension-point motion enters through the elastic coupling G only; the tiny
        velocity coupling of the structural-loss equivalent is neglected.
        """
        inputs, outputs, s_in, s_out = self._select(inputs, outputs)
        n = self.n
        minv_k = np.linalg.solve(self.M, self.K)
        minv_c = np.linalg.solve(self.M, self.C)
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-minv_k, -minv_c]])
        b = np.vstack([np.zeros((n, len(inputs))), np.linalg.solve(self.M, s_in)])
        c = np.hstack([s_out, np.zeros((len(outputs), n))])
        d = np.zeros((len(outputs), len(inputs)))
        states = list(self.dof_names) + [f"{x}.vel" for x in self.dof_names]
        return StateSpaceModel(a, b, c, d, states, inputs, outputs)

    def to_control(self, inputs=None, outputs=None):
        """The state space as a ``control.StateSpace`` with named signals.

        python-control reserves ``.`` in signal names (``system.signal``), so the
        channel names are given with ``_``: ``M0.L`` -> ``M0_L``, ``SP.L`` -> ``SP_L``,
        state ``M0.L.vel`` -> ``M0_L_vel``.
        """
        import control
        ss = self.state_space(inputs, outputs)

        def cn(names):
            return [n.replace(".", "_") for n in names]

        name = "".join(ch if ch.isalnum() else "_" for ch in self.spec.name)
        return control.ss(ss.A, ss.B, ss.C, ss.D, inputs=cn(ss.input_names),
                          outputs=cn(ss.output_names), states=cn(ss.state_names),
                          name=name)

    def discretize(self, fs, inputs=None, outputs=None):
        """Exact zero-order-hold discretisation at sample rate ``fs`` [Hz].

        Returns
        -------
        DiscreteStateSpaceModel
        """
        fs = float(fs)
        if not np.isfinite(fs) or fs <= 0:
            raise ValueError(f"fs must be a positive sample rate in Hz, got {fs}")
        ss = self.state_space(inputs, outputs)
        ad, bd, cd, dd, dt = scipy.signal.cont2discrete((ss.A, ss.B, ss.C, ss.D),
                                                        1.0 / fs, method="zoh")
        return DiscreteStateSpaceModel(ad, bd, cd, dd, ss.state_names, ss.input_names,
                                       ss.output_names, dt=float(dt))

    def frequency_response(self, freqs_hz, inputs=None, outputs=None):
        """Complex frequency response (n_f, n_out, n_in) from the second-order form.

        H(f) = S_out (K - w^2 M + i w C)^-1 S_in, w = 2 pi f; units as
        :meth:`state_space`.
        """
        inputs, outputs, s_in, s_out = self._select(inputs, outputs)
        f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
        out = np.empty((f.size, len(outputs), len(inputs)), dtype=complex)
        for k, fk in enumerate(f):
            w = 2 * np.pi * fk
            dyn = self.K - w ** 2 * self.M + 1j * w * self.C
            out[k] = s_out @ np.linalg.solve(dyn, s_in)
        return out

    # -- robustness -----------------------------------------------------------
    def perturbed(self, seed_or_rng=None):
        """A random suspension as in the paper's parameter-variation test.

        The attachment planes listed in ``spec.perturbation`` move in z by a uniform
        offset in [-z, z] (one per plane); each listed stage's roll and pitch moments
        are multiplied by independent factors in ``inertia_factor`` and its pitch-roll
        product of inertia by one in ``product_factor``. The wires keep their nominal
        rest lengths and the blades their rest positions, so the new equilibrium is
        found by Newton iteration.

        Parameters
        ----------
        seed_or_rng : int, numpy.random.Generator or None

        Returns
        -------
        SuspensionModel
            With ``perturbation`` holding the drawn values.
        """
        rng = np.random.default_rng(seed_or_rng)
        spec, draw = perturb_spec(self.spec, rng)
        return _build(spec, rest=self._rest, perturbation=draw)

    def adjusted(self, values):
        """This suspension with given assembly adjustments (a fitted build).

        Built exactly as :meth:`perturbed` (the wires keep this model's rest lengths,
        the blades their rest positions; the equilibrium is solved again), with the
        values given instead of drawn.

        Parameters
        ----------
        values : dict
            :func:`apply_adjustments`' form: ``z_offsets_m`` per ``"SET.END"`` [m],
            ``inertia_factors`` per stage ``{roll, pitch, product}``, optionally
            ``blade_frequency_factors`` per set.

        Returns
        -------
        SuspensionModel
            With ``adjustments`` holding the values.
        """
        spec = replace(apply_adjustments(self.spec, values), adjustments=None,
                       provenance=None)
        return _build(spec, rest=self._rest, adjustments=values)

    def sampled_frequency_response(self, freqs_hz, fs, inputs=None, outputs=None):
        """Frequency response of the sampled plant (zero-order hold), (n_f, n_out, n_in).

        The loop of :class:`~quad_plant_sim.simulator.PlantSimulator`: y[k] is read at
        sample k, then u[k] is held over [k, k+1). This is H(z) = C (z I - Ad)^-1 Bd of
        the exact ZOH equivalent (:meth:`discretize`) at z = exp(j 2 pi f / fs),
        evaluated per mode (the loss equivalent is diagonal in the modal basis for
        both loss models, so the ZOH of the sum is the sum of the modes' ZOH).

        Parameters
        ----------
        freqs_hz : array_like, shape (n_f,)
            Frequencies [Hz], 0 <= f < fs / 2 for a meaningful result.
        fs : float
            Sample rate [Hz].
        inputs, outputs : list of str, optional
            As :meth:`state_space`.

        Returns
        -------
        numpy.ndarray, complex, shape (n_f, n_out, n_in)
            Units as :meth:`state_space` ([m/N, rad/(N m)] ...).
        """
        fs = float(fs)
        if not np.isfinite(fs) or fs <= 0:
            raise ValueError(f"fs must be a positive sample rate in Hz, got {fs}")
        return modal_frequency_response(self, freqs_hz, inputs, outputs, fs=fs)


def perturb_spec(spec, rng):
    """Draw one perturbed spec (see :meth:`SuspensionModel.perturbed`).

    The draws are made in a fixed order (every plane's z offset, then per stage the
    roll, pitch and product factors) and applied by :func:`apply_adjustments`.

    Returns
    -------
    (SuspensionSpec, dict)
        The spec and the drawn values (``z_offsets_m`` per plane, factors per stage), in
        the form :func:`apply_adjustments` takes.
    """
    p = spec.perturbation
    draw = {"z_offsets_m": {}, "inertia_factors": {}}
    for set_name, end in p.attachment_planes:
        draw["z_offsets_m"][f"{set_name}.{end}"] = float(rng.uniform(-p.z_offset_m,
                                                                      p.z_offset_m))
    for name in p.stages:
        fr = float(rng.uniform(*p.inertia_factor))
        fp = float(rng.uniform(*p.inertia_factor))
        fx = float(rng.uniform(*p.product_factor))
        draw["inertia_factors"][name] = {"roll": fr, "pitch": fp, "product": fx}
    return apply_adjustments(spec, draw), draw


def apply_adjustments(spec, values):
    """The spec with given assembly adjustments applied (the perturbation's arithmetic).

    Parameters
    ----------
    spec : SuspensionSpec
    values : dict
        Any of ``z_offsets_m`` ``{"SET.upper"|"SET.lower": dz [m]}`` (every attachment
        point of that plane moves by dz in z: the plane's d value changes),
        ``inertia_factors`` ``{stage: {"roll", "pitch", "product"}}`` (factors on Ixx,
        Iyy and the Ixy product; a missing factor is 1) and
        ``blade_frequency_factors`` ``{SET: factor}`` (the set's blade stiffness times
        factor^2, i.e. its uncoupled blade frequency times factor). The form of
        :attr:`SuspensionModel.perturbation` and of a fitted file's ``adjustments``.

    Returns
    -------
    SuspensionSpec
        A new spec; ``spec`` is unchanged.

    Raises
    ------
    ConfigError
        An unknown key, plane, stage, set or factor, or a non-finite value.
    """
    from .config import check_adjustments
    check_adjustments(values, spec)
    for plane, dz in (values.get("z_offsets_m") or {}).items():
        set_name, end = plane.rsplit(".", 1)
        ws = spec.wire_set(set_name)
        key = "upper_points_m" if end == "upper" else "lower_points_m"
        pts = np.array(getattr(ws, key), dtype=float)
        pts[:, 2] += float(dz)
        spec = spec.replace_wire_set(set_name, **{key: pts})
    for name, fac in (values.get("inertia_factors") or {}).items():
        fr, fp, fx = (float(fac.get(k, 1.0)) for k in ("roll", "pitch", "product"))
        inertia = np.array(spec.stage(name).inertia_kg_m2, dtype=float)
        inertia[0, 0] *= fr
        inertia[1, 1] *= fp
        inertia[0, 1] *= fx
        inertia[1, 0] *= fx
        spec = spec.replace_stage(name, inertia_kg_m2=inertia)
    for set_name, fac in (values.get("blade_frequency_factors") or {}).items():
        ws = spec.wire_set(set_name)
        k = tuple(float(x) * float(fac) ** 2 for x in ws.blades.stiffness_n_m)
        spec = spec.replace_wire_set(set_name,
                                     blades=replace(ws.blades, stiffness_n_m=k))
    return spec


def modal_frequency_response(model, freqs_hz, inputs=None, outputs=None, fs=None):
    """Continuous (``fs`` None) or sampled ZOH frequency response from the modes.

    Each mode i obeys q'' + c_i q' + w_i^2 q = phi_i^T f with c_i = phi_i^T C phi_i
    (C is diagonal in the mass-normalised modal basis for the ``modal`` and the
    ``rayleigh`` loss), so its poles p, p* give 1 / ((s - p)(s - p*)) =
    r / (s - p) - r / (s - p*), r = 1 / (p - p*), and the ZOH of r / (s - p) is
    r (e^{pT} - 1) / p / (z - e^{pT}). Cost O(n_f n_modes n_out n_in), no solve per
    frequency. See :meth:`SuspensionModel.sampled_frequency_response`.

    Returns
    -------
    numpy.ndarray, complex, shape (n_f, n_out, n_in)
    """
    inputs, outputs, s_in, s_out = model._select(inputs, outputs)
    f = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    phi = model._phi
    w = model._w
    c = np.einsum("ij,ik,kj->j", phi, model.C, phi)
    # residue matrices of every mode: (n_modes, n_out, n_in)
    res = np.einsum("om,mi->moi", s_out @ phi, phi.T @ s_in)
    disc = np.sqrt((w ** 2 - c ** 2 / 4).astype(complex))
    p = -c / 2 + 1j * disc                       # (n_modes,) upper poles
    r = 1.0 / (2j * disc)
    if fs is None:
        s = 2j * np.pi * f[:, None]
        g = r / (s - p) - r / (s - np.conj(p))   # (n_f, n_modes)
    else:
        dt = 1.0 / fs
        jw = 1j * 2 * np.pi * f[:, None] * dt
        gains = []
        for pole, rr in ((p, r), (np.conj(p), -r)):
            e1 = np.expm1(pole * dt)             # e^{pT} - 1 without cancellation
            # z - e^{pT} = expm1(jwT) - expm1(pT), both small at low f / fs
            gains.append(rr * (e1 / pole) / (np.expm1(jw) - e1))
        g = gains[0] + gains[1]
    return np.einsum("fm,moi->foi", g, res)


def _build(spec, rest=None, perturbation=None, adjustments=None):
    if rest is None and spec.adjustments:
        # a fitted suspension: the nominal build, then its adjustments with the
        # nominal rest lengths (as perturbed())
        nominal = _build(replace(spec, adjustments=None, provenance=None))
        return nominal.adjusted(spec.adjustments)
    asm = _Assembly(spec)
    c, rot, w = asm.nominal_state()
    if rest is None:
        l0, w0 = asm.rest_from_statics(c, rot, w)
    else:
        l0, w0 = rest
        if len(l0) != asm.nw or len(w0) != asm.nt:
            raise ConfigError("perturbation: the perturbed spec changed the wire topology")
    c, rot, w, iters = asm.solve_equilibrium(c, rot, w, l0, w0)
    _, hess, tension = asm.grad_hess(c, rot, w, l0, w0)
    for i, t in enumerate(tension):
        if t <= 0:
            si, j = asm.wire_id[i]
            raise ConfigError(f"wire_sets[{si}]: wire {j} is slack at the equilibrium "
                              f"(tension {t:.3g} N)")
    if rest is None:        # the nominal build: near-slack is a configuration error
        asm.check_near_slack(tension, "at the equilibrium")
    nq, nt = asm.nq, asm.nt
    q = np.arange(nq)
    t = np.arange(nq, nq + nt)
    s = np.arange(nq + nt, nq + nt + 6)
    keep = np.concatenate([q, s])
    hk = hess[np.ix_(keep, keep)]
    if nt:
        htt = hess[np.ix_(t, t)]
        hkt = hess[np.ix_(keep, t)]
        hk = hk - hkt @ np.linalg.solve(htt, hkt.T)
    hk = 0.5 * (hk + hk.T)
    K = np.ascontiguousarray(hk[:nq, :nq])
    G = -np.ascontiguousarray(hk[:nq, nq:])
    M = asm.mass_matrix(rot)
    tensions = {}
    for i, (si, j) in enumerate(asm.wire_id):
        tensions.setdefault(spec.wire_sets[si].name, []).append(float(tension[i]))
    eq = {"com_m": c[1:].copy(), "rotation": rot[1:].copy(),
          "tension_n": {k: np.array(v) for k, v in tensions.items()},
          "blade_tip_m": w.copy(), "newton_iterations": iters}
    return SuspensionModel(spec, M, K, G, eq, perturbation, rest=(l0, w0),
                           adjustments=adjustments)


def build_model(spec):
    """Linearise a suspension about its static equilibrium.

    Parameters
    ----------
    spec : SuspensionSpec or str or pathlib.Path
        A spec, or a config file path / name in ``config/``.

    Returns
    -------
    SuspensionModel

    Raises
    ------
    ConfigError
        Bad configuration, or no stable static equilibrium.
    """
    if not isinstance(spec, SuspensionSpec):
        spec = load_suspension(spec)
    return _build(spec)


def nominal_com_m(spec):
    """Centres of mass of the stages in the configured geometry [m], shape (n_stages, 3).

    In the suspension-point frame (origin about which ``SP.R .. SP.Y`` turn); the
    vertical positions follow from the wire lengths as in the model's nominal state.
    """
    if not isinstance(spec, SuspensionSpec):
        spec = load_suspension(spec)
    return _Assembly(spec).nominal_state()[0][1:].copy()


@functools.lru_cache(maxsize=4)
def build_quad_model(config="quad_aligo.yaml"):
    """The model of the default configuration (cached; treat it as read-only)."""
    return build_model(load_suspension(config))


# keep the DOF order visible to readers of this module
assert DOFS == ("L", "T", "V", "R", "P", "Y")
