"""Records of section 3: the Galerkin weak form and EFG (book/04)."""

from meshfree_lab.paper import Record

NB = "04_galerkin_weak_form.ipynb"
T = "tests/test_galerkin.py::"

RECORDS = (
    Record(
        "eq:11", "3", "Model problem −∇²u + u = f in Ω.",
        implementation="meshfree_lab.galerkin.solve",
        test=T + "test_convergence_linear_basis",
        notebook=NB, verdict="holds",
        evidence="sympy: f = −Δu + u for u = sin πx sin πy is (1 + 2π²) sin πx sin πy; EFG and "
                 "scikit-fem solve it with the textbook rates (FEM P1 L2 1.99/H1 0.99, P2 3.00/1.99).",
    ),
    Record(
        "eq:12", "3", "Boundary condition u = 0 on Γ.",
        implementation="meshfree_lab.galerkin.solve",
        test=T + "test_nodal_imposition_fails",
        notebook=NB, verdict="holds-with-convention",
        paper_says="Find u in 'a convex subspace U of a Hilbert space H' with (11) and u = 0 on Γ; "
                   "U is never named.",
        correct="U = H¹₀(Ω) (a closed linear subspace; for data u = g ≠ 0 the trial set g + H¹₀ is "
                "affine — convex but not a subspace). MLS trial spaces do not vanish on Γ "
                "(U^h ⊄ H¹₀), so (12) must be imposed weakly (multipliers, penalty, Nitsche).",
        evidence="Setting the boundary nodes' coefficients to g leaves u^h ≠ 0 on Γ (max |u^h| on Γ "
                 "> 1e-3 at h = 1/16) and the H1 rate drops to 0.55 (vs 1.04 with Nitsche).",
    ),
    Record(
        "eq:13", "3", "Multiply by v ∈ H¹₀(Ω) and integrate: ∫(−∇²u + u)v = ∫ f v.",
        implementation="meshfree_lab.galerkin.load",
        test=T + "test_integration_by_parts_identity_sympy",
        notebook=NB, verdict="holds",
        evidence="sympy: exact integrals on the unit square for concrete u and v.",
    ),
    Record(
        "eq:14", "3", "Weak form ∫(∇u·∇v + uv) dΩ = ∫ f v dΩ after integration by parts.",
        implementation="meshfree_lab.galerkin.stiffness",
        test=T + "test_integration_by_parts_identity_sympy",
        notebook=NB, verdict="holds-with-convention",
        paper_says="∫(∇u∇v + uv) dΩ = ∫ f v dΩ, obtained 'by integration by parts using the "
                   "boundary condition (12) of u'.",
        correct="∫(∇u·∇v + uv) dΩ = ∫ f v dΩ for all v ∈ H¹₀(Ω) (∇u∇v is the dot product); the "
                "boundary term −∮ ∂u/∂n v dΓ vanishes because v = 0 on Γ, whatever u is on Γ.",
        evidence="sympy with u = eˣ cos y + xy² (≠ 0 on Γ): (13) − (14) = 0 exactly for "
                 "v = x(1−x)y(1−y)(1+x); for w = 1 + x the gap is 1 − e·sin 1 + sin 1 − 3 = −3.4459, equal "
                 "to the boundary term. uᵀKu = A(u^h, u^h) to 1e-12.",
    ),
    Record(
        "claim:galerkin-system", "3",
        "With u^h = Σ Ψ_I u_I, v^h = Σ Φ_J v_J: [A(Ψ_I, Φ_J)][u_I] = [⟨f, Φ_J⟩]; Bubnov (U^h = V^h) vs Petrov–Galerkin.",
        implementation="meshfree_lab.galerkin.stiffness",
        test=T + "test_stiffness_symmetric_and_matches_weak_form",
        notebook=NB, verdict="erratum",
        paper_says="Σ_I Σ_J A(Ψ_I Φ_J) u_I v_J = Σ_J ⟨f, Φ_J⟩ v_J, i.e. "
                   "Σ_J v_J (Σ_I A(Ψ_I Φ_J) u_I − ⟨f, Φ_J⟩) v_J = 0.",
        correct="Σ_J v_J (Σ_I A(Ψ_I, Φ_J) u_I − ⟨f, Φ_J⟩) = 0 for all v_J (v_J once, A with two "
                "arguments), hence K u = F with K[J, I] = A(Ψ_I, Φ_J): row = test, column = trial; "
                "symmetric for Bubnov–Galerkin only.",
        evidence="sympy expansion with two trial and two test functions: A(u^h, v^h) − ⟨f, v^h⟩ − "
                 "Σ_J v_J r_J = 0, the printed Σ_J v_J r_J v_J differs; the 2×2 Petrov–Galerkin K is "
                 "not symmetric. EFG Petrov–Galerkin (Wendland C², 2h test vs quartic 2.5h trial) "
                 "converges at L2 2.18 / H1 1.06 with relative asymmetry 6.5e-2.",
        impact="Read literally (v_J twice) the residual is quadratic in v; read as a product "
               "A(Ψ_I Φ_J) it is not a bilinear form at all. A Petrov–Galerkin code that assembles "
               "[A(Ψ_I, Φ_J)] with I as the row index solves with the transposed matrix.",
    ),
    Record(
        "claim:no-kronecker-delta", "3",
        "MLS shape functions lack the Kronecker-delta property, so essential boundary conditions need special treatment.",
        implementation="meshfree_lab.galerkin.nodal_interpolation_error",
        test=T + "test_no_kronecker_delta",
        notebook=NB, verdict="holds",
        evidence="max |Ψ_I(x_J) − δ_IJ| = 0.745 (m = 1, quartic window, ρ = 2.5h, h = 1/8). Nodal "
                 "imposition u_I = g(x_I): L2 rate 1.42, H1 rate 0.55 (m = 1), finest H1 error 9× "
                 "Nitsche's; Lagrange multipliers and Nitsche restore L2 2.13 / H1 1.04.",
    ),
    Record(
        "claim:efg-convergence", "3",
        "EFG with MLS basis of degree m converges like h^(m+1) in L2 and h^m in H1 when the boundary "
        "condition is imposed consistently and the quadrature is adequate.",
        implementation="meshfree_lab.galerkin.solve",
        test=T + "test_convergence_quadratic_basis",
        notebook=NB, verdict="holds",
        evidence="Unit square, u = sin πx sin πy, Nitsche β = 100: m = 1 L2 2.13 / H1 1.04 "
                 "(h = 1/8..1/32), m = 2 L2 3.05–3.3 / H1 2.1 (h = 1/6..1/18, 6×6 Gauss); Lagrange "
                 "multipliers identical; unit disk (polar cells): m = 1 L2 2.0–2.1 / H1 1.0, "
                 "m = 2 L2 2.8 / H1 1.9.",
    ),
    Record(
        "claim:efg-quadrature", "3",
        "The background-cell integration is a separate error source (the paper names it a weakness).",
        implementation="meshfree_lab.quadrature.Rectangle.interior_rule",
        test=T + "test_convergence_disk_linear",
        notebook=NB, verdict="holds",
        evidence="Gauss rules on cells of side h never integrate MLS products exactly: the patch test "
                 "(linear u, m = 1) passes only to 1.2e-4 (2×2) … 4e-7 (8×8). The error is a floor that "
                 "does not shrink with h: with 3×3 points on the disk the H1 rate falls to 0.5–0.7. "
                 "Rule of thumb measured: n ≥ 2m + 2 Gauss points per direction on cells ≈ h "
                 "(4×4 for m = 1, 6×6 for m = 2) keeps the error within 10 % of converged quadrature.",
    ),
    Record(
        "claim:penalty-tradeoff", "3",
        "Penalty imposition of u = g: accuracy against conditioning.",
        implementation="meshfree_lab.galerkin.condition_number",
        test=T + "test_penalty_with_beta_over_h_is_first_order_in_l2",
        notebook=NB, verdict="holds",
        evidence="h = 1/12, m = 1: L2 error falls ∝ 1/β until the discretisation floor while cond₂ "
                 "grows ∝ β; with β/h the L2 rate drops (1.5 over h = 1/8..1/32, last step ≈ 1); "
                 "β/h² restores 2.0. Nitsche error flat for β ∈ [10, 1e3]; sufficient β > 2C with "
                 "C = 4.1 (m = 1) and 9.9 (m = 2), default β = 100.",
    ),
    Record(
        "claim:fast-derivatives-galerkin", "4",
        "The fast MLSRK derivatives Ψ^[α] can be used in Galerkin methods as well as in collocation.",
        implementation="meshfree_lab.galerkin.solve",
        test=T + "test_fast_derivatives_fail_in_the_weak_form",
        notebook=NB, verdict="erratum",
        paper_says="이 방법은 선점법과 Galerkin 방법에 모두 쓰일 수 있다 (usable in both collocation and Galerkin).",
        correct="Not as a drop-in replacement of ∇Ψ_I in the weak form (14): Ψ^[1,0] is not ∂Ψ/∂x, "
                "the integration constraint ∫Ψ_I,x dΩ = ∮Ψ_I n_x dΓ fails, and the Galerkin solution "
                "does not converge in H1; a Galerkin use would need a correction restoring it.",
        evidence="Integration-constraint defect (relative) 1.3e-1 for fast vs 3.8e-6 for exact "
                 "derivatives (h = 1/16, 8×8 Gauss); Bubnov–Galerkin with fast gradients, m = 1: "
                 "L2 rate 1.22, H1 rate 0.51, H1 error 0.18 at h = 1/32 (exact: 0.0059); m = 2 "
                 "diverges in H1.",
        impact="Replacing ∇Ψ by the cheap fast derivatives in an EFG code gives a solution that "
               "looks plausible but does not converge (H1 error 30× larger at h = 1/32 and not "
               "decreasing): the fast derivatives belong to collocation.",
    ),
)
