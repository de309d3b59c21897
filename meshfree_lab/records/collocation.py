"""Records of section 4: meshfree point collocation and the duct flow (book/06, book/07)."""

from meshfree_lab.paper import Record

NB_POISSON = "06_collocation_poisson.ipynb"
NB_DUCT = "07_duct_flow.ipynb"

RECORDS = (
    Record(
        "eq:collocation-rows", "4",
        "Collocation of −Δu = f, u = g on Γ_D, ∂u/∂n = h on Γ_N: −Σ u_j(Ψ_j^[2,0] + Ψ_j^[0,2])(X_I) = f, "
        "Σ u_j ∇Ψ_j·n = h, Σ u_j Ψ_j^[0,0] = g.",
        implementation="meshfree_lab.collocation.assemble",
        test="tests/test_collocation.py::test_rows_as_printed_hold_for_quadratics",
        notebook=NB_POISSON,
        verdict="holds-with-convention",
        paper_says=(
            "The three rows are written for X_I ∈ Λ_i, Λ_n, Λ_d; the sentence after them defines Λ_i, "
            "Λ_D (Dirichlet nodes) and Λ_N (Neumann nodes). Nothing is said about nodes where Γ_D "
            "and Γ_N meet (corners), where the normal is not defined."
        ),
        correct=(
            "Λ_n = Λ_N and Λ_d = Λ_D (a notation slip, not a different set). The rows are right as "
            "printed: the minus sign of the interior row matches −Δu = f, n is the outward unit "
            "normal, and Ψ^[α] built with the shift (X_I − X) approximates +∂^α u. Each node carries "
            "exactly one row; a node where two boundary pieces meet needs a rule (here: the node's "
            "label decides; box corners carry the normalised sum of the side normals)."
        ),
        evidence=(
            "For a quadratic u the exact nodal values satisfy every row (max residual 2.4e-13 on a "
            "jittered 11×11 set with right/top Neumann); the opposite sign of the Laplacian leaves "
            "residual 2|f| = 6.67, the inward normal 5.4; the hand-stacked rows equal the library's to "
            "2.8e-14; m = 2 collocation reproduces random quadratics to < 1e-8 (hypothesis, lattice, "
            "jittered and Halton interiors)."
        ),
    ),
    Record(
        "eq:17", "4",
        "Duct flow: Δψ = 0 in (−3,3)×(−1,1) minus the disk of radius 1/2, ψ = 0 on the disk, ψ = y on "
        "the outer boundary.",
        implementation="meshfree_lab.problems.duct.duct_flow",
        test="tests/test_duct.py::test_truncation_of_the_duct_is_negligible_at_the_probes",
        notebook=NB_DUCT,
        verdict="holds",
        evidence=(
            "Well posed (Dirichlet Laplace problem, continuous data: ψ = ±1 on the walls agrees with "
            "ψ = y at the corners) and consistent: ψ = 0 on the body is the central stream line by the "
            "symmetry y → −y (collocation ψ odd in y and even in x to 4e-14). Truncation: a P2 "
            "solution on (−6,6)×(−1,1) differs from (−3,3) by at most 3.4e-6 at the probes (largest at "
            "(2,−0.5)); max |u − 1| on x = 3 in the long duct is 2.5e-4 (decay like e^{−π|x|})."
        ),
    ),
    Record(
        "fig:2", "4",
        "Figure 2: stream lines (contours of ψ) of the duct flow (not reproduced in the text).",
        implementation="meshfree_lab.problems.duct.DuctFlow.psi",
        test="tests/test_duct.py::test_collocation_converges_to_fem",
        notebook=NB_DUCT,
        verdict="holds",
        evidence=(
            "Reproduced with m = 2, ρ = 3Δx, window (1 − |X|)^4 on 18 332 nodes (Δx = 0.025): stream "
            "lines symmetric, walls at ψ = ±1 and body at ψ = 0 to < 2e-3. Against a curved "
            "(isoparametric) P2 scikit-fem reference (n = 64, 57 088 dofs), max |ψ − ψ_FEM| at the "
            "probes (0,.75), (0,.6), (−1.5,.5), (1,.25), (2,−.5) is 1.0e-3, 1.8e-4, 3.1e-5 for "
            "Δx = 0.1, 0.05, 0.025 (m = 2, fitted rate 2.5; m = 3: 1.6e-3, 1.2e-4, 8.4e-6, rate 3.7); "
            "RMS over a point grid 2.6e-4, 4.6e-5, 8.1e-6."
        ),
    ),
    Record(
        "claim:collocation-convergence", "4",
        "Interpolation converges as nodes are added [13]; collocation needs no integration cells.",
        implementation="meshfree_lab.collocation.solve_poisson",
        test="tests/test_collocation.py::test_convergence_m2_mixed_jittered",
        notebook=NB_POISSON,
        verdict="holds",
        evidence=(
            "Manufactured solution on the unit square, RMS error at 1500 points for Δx = 0.1, 0.05, "
            "0.025: m = 2 Dirichlet lattice 5.7e-4 → 4.8e-5 (rate 1.78), mixed jittered 7.2e-3 → "
            "4.1e-4 (2.07); m = 3 rates 1.88–1.92; box minus disk with Neumann on the obstacle rate 2.1 "
            "(1.6e-5 at 18 332 nodes). scikit-fem on the same problems: P1 rate 2.0, P2 rate 3.0. No "
            "quadrature anywhere in the collocation solve."
        ),
    ),
    Record(
        "claim:collocation-supraconvergence", "4",
        "(workbook) The fast Laplacian of order m is consistent to O(h^{m−1}), yet m = 2 collocation "
        "converges at O(h²); m = 3 gives O(h²) too, so even m is the efficient choice for −Δu.",
        implementation="meshfree_lab.mls.shape_functions",
        test="tests/test_collocation.py::test_consistency_of_the_fast_laplacian",
        notebook=NB_POISSON,
        verdict="holds",
        evidence=(
            "Truncation of −(Ψ^[2,0] + Ψ^[0,2]) at interior nodes, Δx = 0.1…0.025: m = 2 max rate 0.91 "
            "(one-sided stencils near the boundary), RMS deeper than ρ: lattice 2.01 (symmetric "
            "stencils), jittered 1.03; m = 3 rate 1.9 everywhere. Solution errors converge at ≈ 2 for "
            "both orders (supraconvergence of the m = 2 scheme)."
        ),
    ),
    Record(
        "claim:collocation-continuous-window", "4",
        "The fast derivatives need only a continuous window; direct differentiation needs a "
        "differentiable one.",
        implementation="meshfree_lab.collocation.solve_poisson",
        test="tests/test_collocation.py::test_fast_and_exact_derivatives_agree_in_rate",
        notebook=NB_POISSON,
        verdict="holds",
        evidence=(
            "With the Kim–Kim window (slope −j at the origin) method='exact' is refused at the nodes "
            "(ValueError); the fast method converges at rate 1.78–2.07. With Wendland C² both work: "
            "fast rates 2.01 (lattice) and 1.78 (jittered), exact 1.99 and 1.64, fast errors smaller "
            "(8.1e-5 vs 1.2e-4 on the lattice at Δx = 0.025)."
        ),
    ),
    Record(
        "claim:duct-speed-up", "4",
        "(workbook) In the duct flow (17) the speed at the top and bottom of the obstacle exceeds the "
        "unbounded-flow value 2U because the body blocks half of the duct.",
        implementation="meshfree_lab.problems.duct.DuctFlow.velocity",
        test="tests/test_duct.py::test_speed_up_over_the_obstacle",
        notebook=NB_DUCT,
        verdict="holds",
        evidence=(
            "u(0, ±0.5) = 2.5815 (collocation, Δx = 0.025) and 2.5882 (P2, n = 64; 2.5892 at n = 128) "
            "against 2 for the unbounded cylinder; the mean speed across the gap 0.5 < y < 1 at x = 0 "
            "is 1.9998 (exact: flux ψ(0,1) − ψ(0,0.5) = 1 over width 0.5); u at the wall (0, 1) = 1.78."
        ),
    ),
)
