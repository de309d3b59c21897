"""Records of section 2: SPH conservation laws and their weaknesses (book/03)."""

from meshfree_lab.paper import Record

NB = "03_sph_dynamics.ipynb"

RECORDS = (
    Record("eq:5", "2", "Continuity dρ/dt + ρ ∇·U = 0."),
    Record("eq:6", "2", "SPH continuity dρᵢ/dt = ρᵢ Σⱼ (mⱼ/ρⱼ)(Uⱼ − Uᵢ)·∇Φᵢⱼ, ∇Φᵢⱼ = ∇Φ(|x − xⱼ|/hⱼ) at x = xᵢ."),
    Record("eq:7", "2", "Momentum dU/dt = −(1/ρ) ∇·σ."),
    Record("eq:8", "2", "SPH momentum dUᵢ/dt = −Σⱼ mⱼ (σᵢ/ρᵢ² + σⱼ/ρⱼ²)·∇Φᵢⱼ."),
    Record("eq:8'", "2", "SPH momentum with artificial viscous pressure: (σᵢ/ρᵢ² + σⱼ/ρⱼ² + Πᵢⱼ I), cited to [10]."),
    Record("eq:9", "2", "Energy dE/dt = −(1/ρ) σ : ∇U."),
    Record("eq:10", "2", "SPH energy dEᵢ/dt = −Σⱼ mⱼ (Uⱼ − Uᵢ)·(σᵢ/ρᵢ²)·∇Φᵢⱼ."),
    Record("eq:10'", "2", "SPH energy with artificial viscosity: (σᵢ/ρᵢ² + Πᵢⱼ J), cited to [10]."),
    Record("claim:tensile-instability", "2", "Under tension small particle oscillations grow exponentially (tensile instability)."),
)
