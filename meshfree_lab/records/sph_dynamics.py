"""Records of section 2: SPH conservation laws and their weaknesses (book/03)."""

from meshfree_lab.paper import Record

NB = "03_sph_dynamics.ipynb"
T = "tests/test_sph_dynamics.py"

_SIGMA = ("σ is the pressure-like tensor σ = p I − τ (the negative of the Cauchy stress); "
          "for an inviscid gas σ = p I")
_GRAD = "∇Φᵢⱼ = ∇ₓΦ(|x − xⱼ|/h) at x = xᵢ (gradient with respect to the first point, ∇ᵢWᵢⱼ)"

RECORDS = (
    Record(
        "eq:5", "2", "Continuity dρ/dt + ρ ∇·U = 0.",
        implementation="meshfree_lab.sph.equations.continuity_rate",
        test=f"{T}::test_continuum_signs_eq5_eq7_eq9_symbolic",
        notebook=NB, verdict="holds",
        evidence="Standard Lagrangian continuity equation; its SPH form is checked under eq:6.",
    ),
    Record(
        "eq:6", "2",
        "SPH continuity dρᵢ/dt = ρᵢ Σⱼ (mⱼ/ρⱼ)(Uⱼ − Uᵢ)·∇Φᵢⱼ, ∇Φᵢⱼ = ∇Φ(|x − xⱼ|/hⱼ) at x = xᵢ.",
        implementation="meshfree_lab.sph.equations.continuity_rate",
        test=f"{T}::test_continuity_eq6_sign_printed_vs_corrected",
        notebook=NB, verdict="erratum",
        impact='With the printed sign, compression lowers the density: the continuity equation runs backwards and a shock tube blows up within a few steps.',
        paper_says="dρᵢ/dt = ρᵢ Σⱼ (mⱼ/ρⱼ)(Uⱼ − Uᵢ)·∇Φᵢⱼ with ∇Φᵢⱼ = ∇Φ(|x − xⱼ|/hⱼ)|ₓ₌ₓᵢ",
        correct="dρᵢ/dt = ρᵢ Σⱼ (mⱼ/ρⱼ)(Uᵢ − Uⱼ)·∇ᵢWᵢⱼ (= −ρᵢ⟨∇·U⟩ᵢ); the printed form holds only "
                "if ∇ acts on xⱼ, which would in turn flip the signs of (8) and (10)",
        evidence="Uniform compression U = −(x − ½) on a periodic lattice (N = 200, h = 2Δ, cubic spline): "
                 "exact dρ/dt = +ρ; the corrected form gives dρ/dt/ρ = +1.000000, the printed form "
                 "−1.000000. With the same ∇Φᵢⱼ, (8) and (10) hold as printed, so (6) alone has the "
                 "sign of (Uⱼ − Uᵢ) reversed.",
    ),
    Record(
        "eq:7", "2", "Momentum dU/dt = −(1/ρ) ∇·σ.",
        implementation="meshfree_lab.sph.equations.momentum_rate",
        test=f"{T}::test_continuum_signs_eq5_eq7_eq9_symbolic",
        notebook=NB, verdict="holds-with-convention",
        paper_says="dU/dt = −(1/ρ)∇·σ, σ called the stress tensor (응력텐서)",
        correct=f"holds with {_SIGMA}; with the usual Cauchy stress the sign is dU/dt = +(1/ρ)∇·σ",
        evidence="sympy: with σ = p I, −(1/ρ)∂σ/∂x + (1/ρ)∂p/∂x = 0 (Euler); numerically (8) with "
                 "σ = p I matches −p′/ρ (rel. error 6.6e-4) and with σ = −p I gives the opposite sign.",
    ),
    Record(
        "eq:8", "2", "SPH momentum dUᵢ/dt = −Σⱼ mⱼ (σᵢ/ρᵢ² + σⱼ/ρⱼ²)·∇Φᵢⱼ.",
        implementation="meshfree_lab.sph.equations.momentum_rate",
        test=f"{T}::test_momentum_eq8_sign_with_pressure_like_sigma",
        notebook=NB, verdict="holds-with-convention",
        paper_says="dUᵢ/dt = −Σⱼ mⱼ (σᵢ/ρᵢ² + σⱼ/ρⱼ²)·∇Φᵢⱼ",
        correct=f"holds with {_SIGMA} and {_GRAD}",
        evidence="p = 2 + sin 2πx, ρ = 1, periodic lattice N = 200, h = 2Δ: max |dU/dt + p′/ρ| / max|p′/ρ| "
                 "= 6.6e-4; the scalar and tensor (σ = p I) forms agree to 1e-12; Σ mᵢ dUᵢ/dt = 0 to "
                 "round-off (momentum drift < 1e-14 per step on periodic 1D and free 2D runs).",
    ),
    Record(
        "eq:8'", "2", "SPH momentum with artificial viscous pressure: (σᵢ/ρᵢ² + σⱼ/ρⱼ² + Πᵢⱼ I), cited to [10].",
        implementation="meshfree_lab.sph.viscosity.monaghan_viscosity",
        test=f"{T}::test_momentum_conserved_to_roundoff_every_step_periodic_1d",
        notebook=NB, verdict="holds-with-convention",
        paper_says="(σᵢ/ρᵢ² + σⱼ/ρⱼ² + Πᵢⱼ I)·∇Φᵢⱼ, Πᵢⱼ not defined, cited to [10] (Gingold & Monaghan 1977)",
        correct="Πᵢⱼ = (−α c̄ᵢⱼ μᵢⱼ + β μᵢⱼ²)/ρ̄ᵢⱼ for vᵢⱼ·xᵢⱼ < 0 (else 0), μᵢⱼ = h̄ vᵢⱼ·xᵢⱼ/(rᵢⱼ² + 0.01 h̄²): "
                "Monaghan & Gingold 1983 (J. Comput. Phys. 52, 374) / Monaghan 1992 (ARA&A 30, 543)",
        evidence="Πᵢⱼ = Πⱼᵢ ≥ 0 and zero for receding pairs (hypothesis, 40 cases); periodic tube with "
                 "colliding streams: total momentum constant to < 1e-14 in every step; Sod tube L1 errors "
                 "in test_sod_l1_errors_and_rate. Citation erratum: the viscosity form is not in [10] "
                 "(Gingold & Monaghan 1977, which moreover is MNRAS 181, 375–389, not 275–389) but in "
                 "Monaghan & Gingold 1983.",
    ),
    Record(
        "eq:9", "2", "Energy dE/dt = −(1/ρ) σ : ∇U.",
        implementation="meshfree_lab.sph.equations.energy_rate",
        test=f"{T}::test_continuum_signs_eq5_eq7_eq9_symbolic",
        notebook=NB, verdict="holds-with-convention",
        paper_says="dE/dt = −(1/ρ) σ : ∇U, E the specific internal energy",
        correct=f"holds with {_SIGMA}: then dE/dt = −(p/ρ)∇·U + (1/ρ) τ:∇U (first law plus viscous heating)",
        evidence="sympy: with σ = p I and (5), −(1/ρ)σ ∂u/∂x − (p/ρ²) dρ/dt = 0 (de = −p d(1/ρ)).",
    ),
    Record(
        "eq:10", "2", "SPH energy dEᵢ/dt = −Σⱼ mⱼ (Uⱼ − Uᵢ)·(σᵢ/ρᵢ²)·∇Φᵢⱼ.",
        implementation="meshfree_lab.sph.equations.energy_rate",
        test=f"{T}::test_energy_eq10_sign_and_first_law",
        notebook=NB, verdict="holds-with-convention",
        paper_says="dEᵢ/dt = −Σⱼ mⱼ (Uⱼ − Uᵢ)·(σᵢ/ρᵢ²)·∇Φᵢⱼ",
        correct=f"holds with {_SIGMA} and {_GRAD}: = (pᵢ/ρᵢ²) Σⱼ mⱼ (Uᵢ − Uⱼ)·∇ᵢWᵢⱼ",
        evidence="U = 0.1 sin 2πx, p = 1.5, periodic lattice N = 200, h = 2Δ: max relative error against "
                 "−(p/ρ)∂U/∂x = 6.6e-4; with (8) it conserves Σ m(½U² + E) exactly in the semi-discrete "
                 "equations.",
    ),
    Record(
        "eq:10'", "2", "SPH energy with artificial viscosity: (σᵢ/ρᵢ² + Πᵢⱼ J), cited to [10].",
        implementation="meshfree_lab.sph.equations.energy_rate",
        test=f"{T}::test_energy_pairing_half_conserves_full_drifts",
        notebook=NB, verdict="erratum",
        impact='Adding the full Π_ij to the energy equation while the momentum equation has it too counts the shock heating twice: total energy grows by about 0.6 % per Sod run, independent of the time step.',
        paper_says="dEᵢ/dt = −Σⱼ mⱼ (Uⱼ − Uᵢ)·(σᵢ/ρᵢ² + Πᵢⱼ J)·∇Φᵢⱼ, J undefined, cited to [10]",
        correct="dEᵢ/dt = Σⱼ mⱼ (pᵢ/ρᵢ² + ½Πᵢⱼ)(Uᵢ − Uⱼ)·∇ᵢWᵢⱼ (J read as I; the factor ½ is needed when "
                "(8') carries the full Πᵢⱼ), Monaghan 1992",
        evidence="Sod tube, N = 200, walls, leapfrog: relative total-energy change at t = 0.2 is −6.3e-6, "
                 "−2.0e-6, −5.4e-7 for C = 0.4, 0.2, 0.1 with ½Π (order 1.9 in Δt) but +5.84e-3, +5.82e-3, "
                 "+5.81e-3 with the printed full Π (independent of Δt: the shock heating counted twice). "
                 "Periodic colliding streams: ½Π −1.4e-4 → −5.2e-5 (C = 0.3 → 0.15), full Π +5.6 %. "
                 "Semi-discretely dE_tot/dt = ½ Σᵢⱼ mᵢmⱼ Πᵢⱼ Uᵢⱼ·∇ᵢWᵢⱼ ≥ 0 with the full Π. The "
                 "viscosity form is from Monaghan & Gingold 1983, not [10].",
    ),
    Record(
        "claim:tensile-instability", "2",
        "Under tension small particle oscillations grow exponentially (tensile instability).",
        implementation="meshfree_lab.sph.tensile.growth_rate_squared",
        test=f"{T}::test_tensile_growth_rate_measured_vs_predicted",
        notebook=NB, verdict="holds",
        evidence="Linearised 1D SPH lattice: s² = −4m²βS₁² − 4mP₀ Σₙ Wₙ''(1 − cos knΔ), checked against the "
                 "SPH forces of a 1e-7 perturbation to 1e-4 (mode by mode). Cubic spline, h = 1.2Δ, "
                 "p₀ = −0.1: zigzag mode measured s = 0.48025, predicted 0.48026 (amplitude 1e-6 → O(Δ) "
                 "clumping); p₀ = −0.3: s = 0.83182 vs 0.83184 (k = π/Δ), 0.60203 vs 0.60204 (k = 0.75π/Δ); "
                 "h = 2Δ: 0.44720 vs 0.44721 at k = π/(2Δ) although Swegle's nearest-neighbour criterion "
                 "(p W'' < 0 with the paper's σ = p I) says stable — a larger h does not cure the cubic "
                 "spline. Monaghan's (2000) artificial stress (ε = 0.2, n = 4) makes every mode stable at "
                 "h = 1.2Δ for p₀ down to −1 (oscillation ω = 0.60548 measured vs 0.60547 predicted).",
    ),
)
