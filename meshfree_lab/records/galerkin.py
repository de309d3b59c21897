"""Records of section 3: the Galerkin weak form and EFG (book/04)."""

from meshfree_lab.paper import Record

NB = "04_galerkin_weak_form.ipynb"

RECORDS = (
    Record("eq:11", "3", "Model problem −∇²u + u = f in Ω."),
    Record("eq:12", "3", "Boundary condition u = 0 on Γ."),
    Record("eq:13", "3", "Multiply by v ∈ H¹₀(Ω) and integrate: ∫(−∇²u + u)v = ∫ f v."),
    Record("eq:14", "3", "Weak form ∫(∇u·∇v + uv) dΩ = ∫ f v dΩ after integration by parts."),
    Record("claim:galerkin-system", "3", "With u^h = Σ Ψ_I u_I, v^h = Σ Φ_J v_J: [A(Ψ_I, Φ_J)][u_I] = [⟨f, Φ_J⟩]; Bubnov (U^h = V^h) vs Petrov–Galerkin."),
    Record("claim:no-kronecker-delta", "3", "MLS shape functions lack the Kronecker-delta property, so essential boundary conditions need special treatment."),
)
