"""The SPH time loop: kick–drift–kick leapfrog with Monaghan's step, and its history.

``run`` advances a ``ParticleState`` under an ``SPHModel``, one force evaluation per
step, recording the total momentum and total energy after every step::

    v½ = vⁿ + ½Δt aⁿ,  E½ = Eⁿ + ½Δt Ėⁿ  (ρ½ likewise for the continuity density)
    xⁿ⁺¹ = xⁿ + Δt v½                   (minus the shift −D Σⱼ Vⱼ∇ᵢWᵢⱼ when the model shifts)
    aⁿ⁺¹, Ėⁿ⁺¹ at (xⁿ⁺¹, v½ + ½Δt aⁿ, E½ + ½Δt Ėⁿ)      (predicted v, E for Π and p)
    vⁿ⁺¹ = v½ + ½Δt aⁿ⁺¹,  Eⁿ⁺¹ = E½ + ½Δt Ėⁿ⁺¹

Without walls every update is a sum of rates whose mass-weighted sums vanish, so
the total momentum is conserved to round-off in every step.  The semi-discrete
equations conserve the total energy (with the ½Π pairing and a symmetric pair
kernel); what the leapfrog leaves is a time-integration error that falls by a factor
of about 3–4 when Δt is halved (measured in ``book/03_sph_dynamics.ipynb``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from meshfree_lab.sph import equations as eq
from meshfree_lab.sph._neighbour_list import NeighborCache
from meshfree_lab.sph.state import ParticleState
from meshfree_lab.validation import positive_int, real_scalar

__all__ = ["History", "run"]


@dataclass
class History:
    """Conservation history: one entry per step (index 0 = initial state).

    Attributes
    ----------
    time : ndarray, shape (S+1,)
    momentum : ndarray, shape (S+1, dim)
        Σ mᵢ vᵢ.
    kinetic, internal, energy : ndarray, shape (S+1,)
        Σ ½ mᵢ|vᵢ|², Σ mᵢ eᵢ and their sum.
    dt : ndarray, shape (S,)
    wall_time : float
        Seconds spent in ``run``.
    cpu_seconds : float
        CPU seconds of this process spent in ``run`` (less disturbed by other load on a
        shared machine than ``wall_time``).
    rebuilds : int
        Number of neighbour-list rebuilds.
    """

    time: np.ndarray
    momentum: np.ndarray
    kinetic: np.ndarray
    internal: np.ndarray
    energy: np.ndarray
    dt: np.ndarray
    wall_time: float = 0.0
    rebuilds: int = 0
    cpu_seconds: float = 0.0

    @property
    def steps(self):
        return len(self.dt)


def _check_model_state(model, s, steps):
    """Refuse a state outside the model's assumptions: ρ ≤ 0, or e < 0 for an ideal gas."""
    if np.any(s.rho <= 0):
        k = int(np.argmin(s.rho))
        raise ValueError(
            f"the state left the model at t = {s.t:.4g} (step {steps}): particle {k} "
            f"has density {s.rho[k]:.3g} <= 0; reduce cfl or use summation density"
        )
    if isinstance(model.eos, eq.IdealGas) and np.any(s.e < 0):
        k = int(np.argmin(s.e))
        raise ValueError(
            f"the state left the ideal-gas model at t = {s.t:.4g} (step {steps}): "
            f"particle {k} has specific internal energy e = {s.e[k]:.3g} < 0 "
            f"(a negative pressure); add artificial viscosity, reduce cfl, or use "
            f"an equation of state that allows tension"
        )


def _keep_freed_memory():
    """Let the C allocator keep the memory a run frees, instead of returning it.

    The fused pass writes its pair-sized arrays into work arrays the neighbour list keeps
    (``_neighbour_list._Scratch``), so an evaluation on a kept list faults no page in, but
    every rebuild of the list still allocates and frees its candidate arrays (a few times
    the pair count; about 370 pages per rebuild of the Sod run below).  glibc's allocator serves a block of 128 KiB or more (its mmap
    threshold at start-up) from a fresh mapping and unmaps it when freed, and hands the freed
    top of its heap back to the system once more than its trim threshold (also 128 KiB) is
    free; the next use faults the pages in again, zeroed by the kernel.  On the
    2880-particle Sod run in a fresh process that is about 3.5e5 minor page faults without
    this call (1.5e6 before the work arrays) against a few hundred with it, about 0.6 s of
    CPU time (``benchmarks/README.md``; ``bench_sph.py --default-allocator`` measures it).
    Freeing one block that came from ``mmap`` raises glibc's mmap and trim thresholds to its
    size (its dynamic threshold rule), after which the freed memory stays with the process.
    With another allocator this is one allocation and nothing else.
    """
    block = np.empty(1 << 21)  # 16 MiB: above the mmap threshold, below its 32 MiB ceiling
    block[0] = 0.0
    del block


def run(model, state, t_end, *, cfl=0.4, dt=None, max_steps=200_000, callback=None, skin=None):
    """Advance ``state`` to ``t_end`` with kick–drift–kick leapfrog (see module docstring).

    Parameters
    ----------
    model : SPHModel
    state : ParticleState
        Initial state (not modified).
    t_end : float
        Final time, >= state.t.
    cfl : float
        Courant number C in (0, 1].
    dt : float, optional
        Fixed time step instead of the CFL step.
    max_steps : int
    callback : callable(state, rates), optional
        Called after every step (e.g. to record an amplitude).
    skin : float, optional
        Skin of the neighbour list (``NeighborCache``); 0 rebuilds every step.

    Returns
    -------
    state : ParticleState
        At ``t_end``, with ``rho`` and ``h`` of the last evaluation.
    history : History
    """
    t_end = real_scalar(t_end, "t_end", finite=False)
    if not np.isfinite(t_end) or t_end < state.t:
        raise ValueError(f"t_end must be finite and >= the start time {state.t} (got {t_end})")
    max_steps = positive_int(max_steps, "max_steps")
    if not 0 < real_scalar(cfl, "cfl", finite=False) <= 1:
        raise ValueError(f"cfl must lie in (0, 1] (got {cfl}); 0.4 is usual")
    if dt is not None and not dt > 0:
        raise ValueError(f"dt must be positive (got {dt})")
    _keep_freed_memory()
    t0, cpu0 = time.perf_counter(), time.process_time()
    s = state.copy()
    cache = NeighborCache(skin)
    r = model.evaluate(s, cache)
    s.rho, s.h = r.rho.copy(), r.h.copy()
    ts, moms, kins, ints, dts = [s.t], [s.momentum()], [], [], []
    k, u = eq.total_energy(s.m, s.v, s.e)
    kins.append(k)
    ints.append(u)
    steps = 0
    while s.t < t_end * (1 - 1e-14) and steps < max_steps:
        step = model.time_step(r, cfl) if dt is None else float(dt)
        step = min(step, t_end - s.t)
        half = 0.5 * step
        v_half = s.v + half * r.dv
        e_half = s.e + half * r.de
        x_new = s.x + step * v_half
        if r.grad_c is not None:
            x_new = x_new - (model.shift * s.h**2)[:, None] * r.grad_c
        rho_pred = s.rho
        if r.drho is not None:
            rho_half = s.rho + half * r.drho
            rho_pred = rho_half + half * r.drho
        new = ParticleState._trusted(
            x_new, v_half + half * r.dv, rho_pred, e_half + half * r.de, s.m, s.h, s.t + step
        )
        r_new = model.evaluate(new, cache)
        new.v = v_half + half * r_new.dv
        new.e = e_half + half * r_new.de
        if r_new.drho is not None:
            new.rho = rho_half + half * r_new.drho
        else:
            new.rho = r_new.rho.copy()
        new.h = r_new.h.copy()
        s, r = new, r_new
        steps += 1
        ts.append(s.t)
        # eq.total_momentum and eq.total_energy, without re-checking the loop's own arrays
        moms.append(np.einsum("i,ik->k", s.m, s.v))
        kins.append(0.5 * float(np.einsum("i,ik,ik->", s.m, s.v, s.v)))
        ints.append(float(s.m @ s.e))
        dts.append(step)
        if callback is not None:
            callback(s, r)
        if not (np.all(np.isfinite(s.v)) and np.all(np.isfinite(s.e))):
            raise ValueError(f"the solution blew up at t = {s.t:.4g} (step {steps}): reduce cfl")
        _check_model_state(model, s, steps)
    if s.t < t_end * (1 - 1e-14):
        raise ValueError(f"max_steps = {max_steps} reached at t = {s.t:.4g} before t_end = {t_end}")
    kins, ints = np.array(kins), np.array(ints)
    s.x = model.boundary.wrap(s.x)
    hist = History(
        time=np.array(ts),
        momentum=np.array(moms),
        kinetic=kins,
        internal=ints,
        energy=kins + ints,
        dt=np.array(dts),
        wall_time=time.perf_counter() - t0,
        rebuilds=cache.rebuilds,
        cpu_seconds=time.process_time() - cpu0,
    )
    return s, hist
