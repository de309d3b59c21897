"""Records of section 3.1 and 4: moving least squares and the fast MLSRK derivatives (book/05)."""

from meshfree_lab.paper import Record

NB = "05_mls_derivation.ipynb"

RECORDS = (
    Record("eq:15", "3.1", "Local fit u^h(x, x̄) ≅ Pᵀ((x − x̄)/ρ) A(x̄, ρ)."),
    Record("eq:16", "3.1", "A(x̄, ρ) = M⁻¹(x̄) Σ P u(x_I) Φ_ρ(x̄ − x_I) w_I, M = Σ P Pᵀ Φ_ρ w_I."),
    Record("claim:moment-matrix-invertible", "3.1", "M is symmetric because Φ_ρ is, and positive definite, hence invertible."),
    Record("eq:mls-shape-function", "3.1", "Ψ_I(x) = Pᵀ(0) M⁻¹(x) P((x − x_I)/ρ) Φ_ρ(x − x_I) w_I."),
    Record("eq:fast-mlsrk", "4", "Ψ_I^[α](X) = (α!/ρ^|α|) e_αᵀ M⁻¹(X) P_m((X_I − X)/ρ) Φ_ρ(X_I − X), Φ_ρ(X) = ρ⁻ⁿ Φ(X/ρ)."),
    Record("claim:fast-reproduces-polynomials", "4", "Ψ^[α] reproduces every polynomial of order ≤ m and all its derivatives exactly; only a continuous window is needed."),
    Record("eq:mlsrk-vector-2d", "4", "For n = 2, m = 2: (Ψ^[0,0], ρΨ^[1,0], ρΨ^[0,1], ρ²/2 Ψ^[2,0], ρ²Ψ^[1,1], ρ²/2 Ψ^[0,2]) = M⁻¹ P₂((X_I − X)/ρ) Φ_ρ, as printed."),
    Record("fig:1", "4", "Figure 1: the α-th shape functions for the window (1 − |X|)⁴ (not reproduced in the text)."),
)
