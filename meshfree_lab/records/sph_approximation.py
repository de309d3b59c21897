"""Records of section 2: SPH particle approximation and its errors (book/02)."""

from meshfree_lab.paper import Record

NB = "02_sph_approximation.ipynb"

RECORDS = (
    Record("eq:3", "2", "Particle estimate ⟨f(x)⟩ ≅ Σᵢ f(xᵢ) Φ(|x − xᵢ|/h) mᵢ/ρᵢ."),
    Record("eq:4", "2", "Gradient estimate ⟨∇f(xᵢ)⟩ ≅ −Σⱼ (mⱼ/ρⱼ) f(xⱼ) ∇Φ(|xᵢ − xⱼ|/h)|ₓ₌ₓᵢ."),
    Record("claim:variable-h", "2", "h may vary in space and time so that the number of neighbours stays about constant."),
    Record("claim:error-decomposition", "2", "Interpolation error ε_I = ε_S + ε_T with ε_S = f − ⟨f⟩ (smoothing) and ε_T = ⟨f⟩ − Σ f(xᵢ)Φ mᵢ/ρᵢ (truncation)."),
    Record("claim:truncation-random", "2", "For randomly placed particles the truncation error behaves like Monte Carlo, 'of order √h'."),
    Record("claim:truncation-quasi-random", "2", "For irregular but evenly spread particles the truncation error is of order h|log h|^(n−1) (Niederreiter)."),
    Record("claim:boundary-deficiency", "2", "SPH lacks consistency near boundaries; ghost particles outside the domain and corrected (RKPM/MLS) kernels restore it."),
)
