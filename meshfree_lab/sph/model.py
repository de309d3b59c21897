"""The SPH model: kernel, equation of state, boundary and options, and its right-hand sides.

``SPHModel.evaluate`` assembles the right-hand sides of eqs. (6)/(summation
density), (8') and (10') (with Monaghan's Πᵢⱼ, optionally the artificial stress and
Morris' physical viscosity) from pair arrays, and ``SPHModel.time_step`` gives
Monaghan's (1992) step: Δt = C · minᵢ hᵢ / (cᵢ + 0.6 (α_Π cᵢ + β_Π maxⱼ|μᵢⱼ|)) with
C = 0.4, also limited by the force criterion 0.25 √(hᵢ/|aᵢ|) and, with a physical
viscosity, by 0.125 h²/ν.  ``NeighborCache`` (defined in
``meshfree_lab.sph._neighbour_list``, re-exported here) keeps the pairs between calls.

The evaluation is the pair arithmetic of ``meshfree_lab.sph.equations``,
``viscosity`` and ``physical_viscosity`` fused into one pass: each per-pair factor
(h̄ᵢⱼ, ∇ᵢWᵢⱼ, vᵢⱼ·xᵢⱼ, mⱼ, pᵢ/ρᵢ² ...) is formed once and shared by every equation;
with a symmetric pair kernel each pair is held once and its term added to both
particles; coordinates are held one contiguous array per axis; the pairs are taken in
blocks that fit in the processor's cache, and the sums over j are ``np.bincount``s.
The inputs were checked once, by ``ParticleState`` and the model's constructor, so
the pair arithmetic carries no per-call checks.  Every pair-sized array of the pass
is lent by the work arrays of the neighbour list and written in place (``out=``), so
an evaluation that reuses a cache allocates none.  ``tests/test_sph_fast_path.py``
holds it to the composition of the public, checked functions of those modules to
round-off.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from meshfree_lab.kernels import CubicSpline
from meshfree_lab.sph import equations as eq
from meshfree_lab.sph._neighbour_list import (
    NeighborCache,
    NeighbourCache,
    _gather,
    _Scratch,
)
from meshfree_lab.sph.boundaries import Free
from meshfree_lab.validation import integer, real_scalar

__all__ = ["SPHModel", "Rates", "NeighborCache", "NeighbourCache"]

#: ε of Morris' factor Fᵢⱼ (``physical_viscosity.morris_factor``'s default)
_MORRIS_EPS = 0.01


@dataclass
class Rates:
    """Right-hand sides at one state (real particles only).

    Attributes
    ----------
    dv : ndarray, shape (N, dim)
    de, drho : ndarray, shape (N,)
        ``drho`` is None for the summation density.
    rho, h, p, c : ndarray, shape (N,)
        Density (summation or carried), smoothing length, pressure, sound speed.
    mu_max : ndarray, shape (N,)
        maxⱼ |μᵢⱼ| (time-step control).
    n_pairs : int
        Pairs within the interaction radius of the pair rule (self pairs included).
    grad_c : ndarray, shape (N, dim) or None
        Σⱼ Vⱼ ∇ᵢWᵢⱼ, the SPH gradient of the constant 1 (the "concentration" gradient
        of particle shifting); computed only when the model shifts particles.
    """

    dv: np.ndarray
    de: np.ndarray
    drho: np.ndarray | None
    rho: np.ndarray
    h: np.ndarray
    p: np.ndarray
    c: np.ndarray
    mu_max: np.ndarray
    n_pairs: int
    grad_c: np.ndarray | None = None


@dataclass
class SPHModel:
    """An SPH discretisation: kernel, equation of state, boundary and options.

    Parameters
    ----------
    kernel : meshfree_lab.kernels.Kernel
        E.g. ``CubicSpline(dim=1)``.
    eos : IdealGas or LinearEOS
    boundary : Free, Walls or Periodic
    alpha, beta, eps : float
        Artificial viscosity (``alpha = beta = 0`` switches it off).
    density : {"summation", "continuity"}
        Summation density ρᵢ = Σ mⱼ Wᵢⱼ, or eq. (6) (corrected sign) integrated.
    energy_pairing : {"half", "full"}
        Πᵢⱼ enters eq. (10') with ½ (conservative) or 1 (as printed).
    h_factor : float or None
        If set, hᵢ = h_factor · (mᵢ/ρᵢ)^(1/dim) is updated at every evaluation from
        the density of the previous step (adaptive h); otherwise h is fixed.
    stress : dict or None
        Monaghan's artificial stress: ``{"epsilon": 0.2, "n": 4, "dp": Δp}``.
    pair_h : {"mean", "kernel-mean", "printed"}
        How a pair of particles with different h shares a kernel
        (``meshfree_lab.sph.equations.pair_kernel``): the symmetric mean h̄ᵢⱼ
        (default), the mean of the two kernels, or the paper's hⱼ, which breaks
        the conservation of momentum and energy when h varies.
    nu : float
        Kinematic viscosity ν >= 0 of the physical (Morris et al. 1997) viscous term
        (``meshfree_lab.sph.physical_viscosity``); 0 (default) switches it off.
    shift : float
        Fickian particle shifting (Lind et al. 2012, J. Comput. Phys. 231, 1499) with
        D = shift · hᵢ²: every drift moves xᵢ by −D Σⱼ Vⱼ ∇ᵢWᵢⱼ, away from
        crowded neighbourhoods (positions only: momentum is untouched); 0 (default)
        switches it off.
    """

    kernel: object
    eos: object = field(default_factory=eq.IdealGas)
    boundary: object = field(default_factory=Free)
    alpha: float = 1.0
    beta: float = 2.0
    eps: float = 0.01
    density: str = "summation"
    energy_pairing: str = "half"
    h_factor: float | None = None
    stress: dict | None = None
    pair_h: str = "mean"
    nu: float = 0.0
    shift: float = 0.0

    def __post_init__(self):
        if not (np.isfinite(self.shift) and self.shift >= 0):
            raise ValueError(f"shift must be >= 0 (got {self.shift}); 0.05–0.5 is usual")
        eq._check_rule(self.pair_h)
        for name in ("alpha", "beta", "eps"):
            value = real_scalar(getattr(self, name), name)
            if value < 0 or (name == "eps" and value == 0):
                raise ValueError(
                    f"{name} must be {'positive' if name == 'eps' else '>= 0'} (got {value})"
                )
            setattr(self, name, value)
        if not (np.isfinite(self.nu) and self.nu >= 0):
            raise ValueError(f"nu must be a kinematic viscosity >= 0 (got {self.nu})")
        if self.density not in ("summation", "continuity"):
            raise ValueError(f"density must be 'summation' or 'continuity', got {self.density!r}")
        if self.energy_pairing not in ("half", "full"):
            raise ValueError(
                f"energy_pairing must be 'half' or 'full', got {self.energy_pairing!r}"
            )
        if self.h_factor is not None and not self.h_factor > 0:
            raise ValueError(f"h_factor must be positive (got {self.h_factor})")
        if self.stress is not None:
            # the checks of viscosity.artificial_stress, made once here
            if "dp" not in self.stress:
                raise ValueError("stress needs the lattice spacing: {'dp': Δp, ...}")
            epsilon, n_exp = self.stress.get("epsilon", 0.2), self.stress.get("n", 4)
            if not real_scalar(epsilon, "epsilon", finite=False) >= 0:
                raise ValueError(f"epsilon must be >= 0 (got {epsilon}); Monaghan uses 0.2")
            integer(n_exp, "n", lo=1, must="a positive integer", fix="Monaghan uses 4")
            if not real_scalar(self.stress["dp"], "dp") > 0:
                raise ValueError(
                    f"dp must be a positive particle spacing (got {self.stress['dp']})"
                )

    def smoothing_length(self, state):
        """hᵢ for the next evaluation, shape (N,)."""
        if self.h_factor is None:
            return state.h
        return self.h_factor * (state.m / state.rho) ** (1.0 / state.dim)

    def evaluate(self, state, cache=None):
        """Right-hand sides at ``state``.

        Parameters
        ----------
        state : ParticleState
        cache : NeighborCache, optional
            Candidate pairs with a skin, reused between calls while valid; without
            one the pairs are rebuilt from scratch.

        Returns
        -------
        Rates
        """
        n, dim = state.x.shape
        if self.kernel.dim != dim:
            raise ValueError(f"kernel is {self.kernel.dim}D but the particles are {dim}D")
        for name in ("x", "v", "rho", "e"):  # a state changed in place since it was checked
            if not np.isfinite(getattr(state, name)).all():
                raise ValueError(f"state.{name} contains non-finite values (NaN or inf)")
        h = self.smoothing_length(state)
        if cache is None:
            cache = NeighborCache(skin=0.0)
        nb = cache.neighbours(self, state, h)
        return _fused_rates(self, state, h, nb)

    def time_step(self, rates, cfl=0.4):
        """Time step of Monaghan (1992, §10): the smallest of three limits.

            Δt = min( C minᵢ hᵢ / (cᵢ + 0.6 (α_Π cᵢ + β_Π maxⱼ|μᵢⱼ|)),   (sound and viscosity)
                      0.25 minᵢ √(hᵢ/|aᵢ|),                              (force)
                      0.125 minᵢ hᵢ²/ν )                                 (physical viscosity,
                                                                          Morris et al. 1997)

        with the Courant number C = ``cfl`` (0.4 in Monaghan 1992).

        Where the factors are found in other codes (PySPH 1.0b2 as installed): its
        MAGMA2 scheme (``pysph/sph/gas_dynamics/magma2.py``, after Rosswog 2020,
        MNRAS 498, 4230) takes h/(c + 0.6 α (c + 2 μ̃)), the same 0.6 on the
        viscous signal with β = 2α, and 0.2 min(√(h/|a|), ·) in place of our C and
        0.25; its general adaptive step (``pysph/sph/integrator.py``,
        ``compute_time_step``) multiplies the sound, force and viscous limits by one
        Courant number, 0.3 by default (``pysph/solver/solver.py``); its WCSPH and
        TVF schemes (``pysph/sph/scheme.py``, ``get_timestep``) bound the viscous
        step by 0.125 h²/ν, as here.  None of them uses C = 0.4 or the force factor
        0.25; for those two the citation of Monaghan (1992) is the only source.
        """
        h = rates.h
        sig = rates.c + 0.6 * (self.alpha * rates.c + self.beta * rates.mu_max)
        with np.errstate(divide="ignore"):
            dt_cfl = np.min(np.where(sig > 0, h / sig, np.inf))
            amag = np.sqrt(np.einsum("ik,ik->i", rates.dv, rates.dv))
            dt_f = 0.25 * np.min(np.where(amag > 0, np.sqrt(h / amag), np.inf))
        dt = min(cfl * dt_cfl, dt_f)
        if self.nu > 0:
            dt = min(dt, 0.125 * float(np.min(h)) ** 2 / self.nu)
        if not np.isfinite(dt):
            raise ValueError(
                "cannot choose a time step (zero sound speed and zero forces): pass dt"
            )
        return dt


def _profile(kernel, q, f, df, work):
    """Kernel profile f(q) and slope f'(q) of every pair, written into ``f`` and ``df``.

    The cubic spline is written without branches, f = ¼(2 − q)₊³ − (1 − q)₊³ and
    f' = 3(1 − q)₊² − ¾(2 − q)₊² (the same polynomials as ``CubicSpline._f``, equal
    to round-off), its temporaries lent by ``work`` (``_Scratch``) and ``q`` overwritten;
    other kernels use their own profile.  ``q``, ``f``, ``df``: shape (P,).
    """
    if type(kernel) is not CubicSpline:
        f[...], df[...] = kernel._f(q), kernel._df(q)
        return
    b = np.subtract(1.0, q, out=work.real())
    a = np.subtract(2.0, q, out=q)
    np.maximum(a, 0.0, out=a)
    np.maximum(b, 0.0, out=b)
    a2, b2 = np.multiply(a, a, out=work.real()), np.multiply(b, b, out=work.real())
    np.multiply(a2, 0.25, out=f)
    f *= a
    f -= np.multiply(b2, b, out=b)
    np.multiply(b2, 3.0, out=df)
    a2 *= 0.75
    df -= a2


def _kernel_and_slope(kernel, r, h, w, dwdr, work):
    """W(r, h) and dW/dr(r, h) = C/hⁿ f(r/h), C/hⁿ⁺¹ f'(r/h), written into ``w`` and ``dwdr``.

    ``r``, ``h``, ``w``, ``dwdr``: shape (P,); the temporaries are lent by ``work`` and
    returned to it.
    """
    mark = work.mark()
    inv_h = np.divide(1.0, h, out=work.real())
    q = np.multiply(r, inv_h, out=work.real())
    _profile(kernel, q, w, dwdr, work)
    scale = q  # spent by the profile
    np.copyto(scale, inv_h)
    scale **= kernel.dim
    scale *= kernel.constant
    w *= scale
    scale *= inv_h
    dwdr *= scale
    work.release(mark)


def _kernel_values(kernel, r, h):
    """W(r, h), shape (N,), in new arrays (the self pairs: N values, not P)."""
    work = _Scratch().reset(len(r))
    w = work.real()
    _kernel_and_slope(kernel, r, h, w, work.real(), work)
    return w


#: pairs per block of the fused pass: its temporaries (a few dozen arrays of this length)
#: stay in the processor's cache and their memory stays bounded; on the Taylor–Green
#: vortex one evaluation in blocks of 2¹⁵ pairs took 10.5 ms against 12.5 ms in one block
#: at 10⁴ particles, 0.17–0.19 s against 0.25 s at 10⁵ (``README.md``)
_BLOCK = 1 << 15


def _pair_kernel_values(model, nb, h, out):
    """(h̄_ab, W_ab, dW/dr / r_ab, inside) of every pair of ``nb`` under the model's pair rule,
    written into the four arrays of ``out``, shape (P,) each."""
    h_bar, w, g, inside = out
    work = nb.scratch()
    kernel, r = model.kernel, nb.r
    h_a, h_b = _gather(h, nb.a, work.real()), _gather(h, nb.bb, work.real())
    np.add(h_a, h_b, out=h_bar)
    h_bar *= 0.5
    dwdr, reach = work.real(), work.real()
    if model.pair_h == "mean":
        _kernel_and_slope(kernel, r, h_bar, w, dwdr, work)
        np.multiply(h_bar, kernel.support, out=reach)
    elif model.pair_h == "printed":
        _kernel_and_slope(kernel, r, h_b, w, dwdr, work)
        np.multiply(h_b, kernel.support, out=reach)
    else:
        w_b, dwdr_b = work.real(), work.real()
        _kernel_and_slope(kernel, r, h_a, w, dwdr, work)
        _kernel_and_slope(kernel, r, h_b, w_b, dwdr_b, work)
        w += w_b
        w *= 0.5
        dwdr += dwdr_b
        dwdr *= 0.5
        np.maximum(h_a, h_b, out=reach)
        reach *= kernel.support
    np.less(r, reach, out=inside)
    # ∇ₐW_ab = (dW/dr / r_ab) x_ab, and 0 at r_ab = 0 (a particle on a wall and its mirror)
    g.fill(0.0)
    np.divide(dwdr, r, out=g, where=np.greater(r, 0.0, out=work.flag()))


def _fused_rates(model, state, h, nb):
    """The right-hand sides of ``SPHModel.evaluate`` on the neighbour set ``nb``.

    Each pair term is formed once and added to both particles with the partner's factor
    (``_Neighbours.sum``): with a symmetric pair kernel, Wᵢⱼ = Wⱼᵢ and ∇ⱼWⱼᵢ = −∇ᵢWᵢⱼ,
    so the term of (j, i) is the term of (i, j) with mᵢ for mⱼ and the sign of every
    odd factor (xᵢⱼ, vᵢⱼ) reversed.  The self pairs add mᵢ W(0, hᵢ) to the summation
    density and nothing else.  The pairs are taken in blocks of ``_BLOCK``; the summation
    density needs every block before the pressure is known, so its kernel values are
    kept from a first pass.  Every pair-sized array is lent by the list's work arrays.
    """
    n, dim = state.x.shape
    m = state.m
    blocks = nb.blocks(_BLOCK)
    work = nb.pair_work  # reset by the placement: the geometry of the pairs is lent from it
    whole = (work.real(), work.real(), work.real(), work.flag())
    kernels = []
    for blk in blocks:
        kern = tuple(arr[blk.part] for arr in whole)
        _pair_kernel_values(model, blk, h, kern)
        kernels.append(kern)
    if model.density == "summation":
        rho = m * _kernel_values(model.kernel, np.zeros(n), h)
        for blk, (_, w, _, _) in zip(blocks, kernels):
            blk_work = blk.scratch()
            m_a = _gather(m, blk.a, blk_work.real()) if blk.symmetric else None
            rho = rho + blk.sum(w, _gather(m, blk.bb, blk_work.real()), m_a)
    else:
        rho = state.rho
    p = model.eos.pressure(rho, state.e)
    c = model.eos.sound_speed(rho, state.e)
    out = _Sums(n, dim, model)
    fields = (state.v, nb.all_velocities(state.v), m, rho, p, c, p / rho**2)
    for blk, kern in zip(blocks, kernels):
        _add_block_rates(model, blk, kern, fields, out)
    return Rates(
        dv=out.dv,
        de=out.de,
        drho=rho * out.drho if model.density == "continuity" else None,
        rho=rho,
        h=h,
        p=p,
        c=c,
        mu_max=out.mu_max[:n],
        n_pairs=n + out.n_pairs,
        grad_c=out.grad_c,
    )


class _Sums:
    """The per-particle sums of the fused pass, accumulated block by block."""

    def __init__(self, n, dim, model):
        self.dv = np.zeros((n, dim))
        self.de = np.zeros(n)
        self.drho = np.zeros(n) if model.density == "continuity" else None
        self.grad_c = np.zeros((n, dim)) if model.shift > 0 else None
        self.mu_max = np.zeros(n + 1)
        self.n_pairs = 0


def _add_block_rates(model, nb, kern, fields, out):
    """Add the pair terms of the block ``nb`` (kernel values ``kern``) to the sums ``out``.

    Every pair-sized array is lent by the block work arrays (``nb.scratch()``) and written
    in place (``tmp`` holds the short-lived ones); the comments give each expression.
    """
    v, v_all, m, rho, p, c, s = fields
    h_bar, w, g, inside = kern
    dim = v.shape[1]
    a, bb, r, sym = nb.a, nb.bb, nb.r, nb.symmetric
    work = nb.scratch()
    new = work.real
    tmp = new()
    m_b = _gather(m, bb, new())
    m_a = _gather(m, a, new()) if sym else None
    v_ab = [_gather(v[:, k], a, new()) for k in range(dim)]  # v_a − v_b
    for k in range(dim):
        v_ab[k] -= _gather(v_all[k], nb.b, tmp)
    vx = np.multiply(v_ab[0], nb.xab[0], out=new())  # v_ab·x_ab
    for k in range(1, dim):
        vx += np.multiply(v_ab[k], nb.xab[k], out=tmp)
    gvx = np.multiply(g, vx, out=new())  # v_ab·∇ₐW_ab, even under a ↔ b
    rho_a, rho_b = _gather(rho, a, new()), _gather(rho, bb, new())
    if out.drho is not None or out.grad_c is not None:
        vol_b = np.divide(m_b, rho_b, out=new())  # m_b/ρ_b
        vol_a = np.divide(m_a, rho_a, out=new()) if sym else None
    if out.drho is not None:
        out.drho += nb.sum(gvx, vol_b, vol_a)

    s_a, s_b = _gather(s, a, new()), _gather(s, bb, new())
    coef = np.add(s_a, s_b, out=new())  # pₐ/ρₐ² + p_b/ρ_b², eq. (8)
    heat_a, heat_b = s_a, s_b  # eq. (10), for a and for b
    if model.alpha > 0 or model.beta > 0:
        # Monaghan's Π_ab (viscosity.monaghan_viscosity), approaching pairs only:
        # μ = h̄ vx / (r² + ε h̄²) · [vx < 0],  Π = (β μ − α ½(c_a + c_b)) μ / (½(ρ_a + ρ_b))
        mu, pi, den = new(), new(), np.multiply(r, r, out=new())
        np.multiply(h_bar, model.eps, out=tmp)
        tmp *= h_bar
        den += tmp
        np.multiply(h_bar, vx, out=mu)
        mu /= den
        mu *= np.less(vx, 0.0, out=work.flag())
        np.multiply(mu, model.beta, out=pi)
        c_ab = _gather(c, a, den)
        c_ab += _gather(c, bb, tmp)
        c_ab *= model.alpha * 0.5
        pi -= c_ab
        pi *= mu
        rho_ab = np.add(rho_a, rho_b, out=tmp)
        rho_ab *= 0.5
        pi /= rho_ab
        coef += pi
        share = np.multiply(pi, 0.5 if model.energy_pairing == "half" else 1.0, out=tmp)
        heat_a += share
        heat_b += share
        mu_abs = np.negative(mu, out=den)  # −μ · inside
        mu_abs *= inside
        np.maximum.at(out.mu_max, a, mu_abs)
        if sym:
            np.maximum.at(out.mu_max, nb.second, mu_abs)
    if model.stress is not None:
        # + (R_a + R_b)(W_ab / W(Δp, h̄))ⁿ, R = −ε p/ρ² where p < 0 (viscosity.artificial_stress)
        stress = model.stress
        w_dp, both = new(), new()
        tmp.fill(float(stress["dp"]))
        _kernel_and_slope(model.kernel, tmp, h_bar, w_dp, new(), work)
        r_part = np.where(p < 0.0, -stress.get("epsilon", 0.2) * s, 0.0)
        _gather(r_part, a, both)
        both += _gather(r_part, bb, tmp)
        ratio = np.divide(w, w_dp, out=w_dp)
        ratio **= stress.get("n", 4)
        both *= ratio
        coef += both

    # dvₐ/dt = −Σ_b m_b pull_k, odd under a ↔ b: force x_ab (8'), − visc v_ab (Morris)
    force = np.multiply(coef, g, out=coef)
    pull = [np.multiply(force, nb.xab[k], out=new()) for k in range(dim)]
    heat_a *= gvx  # dEₐ/dt = Σ_b m_b heat_a
    if sym:
        heat_b *= gvx
    if model.nu > 0:
        # Morris et al. (1997): F_ab = x_ab·∇ₐW_ab / (r_ab² + ε h̄_ab²), μ = ρν;
        # visc = ν (ρ_a + ρ_b) / (ρ_a ρ_b) · g r² / (r² + ε h̄²)
        visc, r2, factor = new(), np.multiply(r, r, out=new()), new()
        np.add(rho_a, rho_b, out=visc)
        visc *= model.nu
        visc /= np.multiply(rho_a, rho_b, out=tmp)
        np.multiply(g, r2, out=factor)
        np.copyto(tmp, h_bar)
        tmp **= 2
        tmp *= _MORRIS_EPS
        tmp += r2
        factor /= tmp
        visc *= factor
        v2 = np.multiply(v_ab[0], v_ab[0], out=r2)
        for k in range(dim):
            pull[k] -= np.multiply(visc, v_ab[k], out=tmp)
            if k:
                v2 += np.multiply(v_ab[k], v_ab[k], out=tmp)
        dissipated = np.multiply(visc, -0.5, out=factor)  # the viscous heating, even
        dissipated *= v2
        heat_a += dissipated
        if sym:
            heat_b += dissipated
    minus_m_b = np.negative(m_b, out=new())
    for k in range(dim):
        out.dv[:, k] += nb.sum(pull[k], minus_m_b, m_a)
    heat_a *= m_b
    if sym:
        heat_b *= m_a
    out.de += nb.add(heat_a, heat_b if sym else None)
    if out.grad_c is not None:
        if sym:
            np.negative(vol_a, out=vol_a)  # −m_a/ρ_a
        for k in range(dim):
            out.grad_c[:, k] += nb.sum(np.multiply(g, nb.xab[k], out=tmp), vol_b, vol_a)
    out.n_pairs += int(np.count_nonzero(inside))
    if sym:
        out.n_pairs += int(np.count_nonzero(np.logical_and(inside, nb.real, out=work.flag())))
