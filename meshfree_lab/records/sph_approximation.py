"""Records of section 2: SPH particle approximation and its errors (book/02)."""

from meshfree_lab.paper import Record

NB = "02_sph_approximation.ipynb"
T1 = "tests/test_sph_approximation.py"
T2 = "tests/test_sph_approx_errors.py"

RECORDS = (
    Record(
        "eq:3", "2", "Particle estimate ⟨f(x)⟩ ≅ Σᵢ f(xᵢ) Φ(|x − xᵢ|/h) mᵢ/ρᵢ.",
        implementation="meshfree_lab.sph.approximation.interpolation_matrix",
        test=f"{T2}::test_truncation_lattice_fixed_h_fourth_order",
        notebook=NB,
        verdict="erratum",
        impact="The printed right-hand side depends on x', the integration variable of (2), not on "
               "the point x being estimated; read literally the estimate is not a function of x.",
        paper_says="⟨f(x)⟩ ≅ Σ_{i=1}^{N} f(xᵢ) Φ(|x' − xᵢ|/h) mᵢ/ρᵢ (x' on the right, N for NP "
                   "particles), with h one smoothing length for all particles",
        correct="⟨f(x)⟩ ≅ Σ_{i=1}^{NP} f(xᵢ) W(|x − xᵢ|, hᵢ) mᵢ/ρᵢ with the normalised kernel "
                "W = C/hⁿ f(r/h) (Φ(r/h) stands for it); at particle xⱼ with variable h, "
                "Σᵢ f(xᵢ) W(|xⱼ − xᵢ|, hⱼᵢ) mᵢ/ρᵢ "
                "(Φ(r/h) stands for it) and, for variable h, a pair rule hᵢⱼ; here "
                "hᵢⱼ = (hᵢ + hⱼ)/2, so that Wᵢⱼ = Wⱼᵢ",
        evidence="The printed x' is a typo for x. (3) is the quadrature of (2) with weights mⱼ/ρⱼ: on a 1D lattice at fixed h = 0.05 "
                 "its error against the kernel estimate falls as Δx^4.02 (cubic spline; quartic "
                 "4.01), i.e. it converges to (2); the symmetric pair rule gives A = Aᵀ to 1e-12 "
                 "with random per-particle h (test_symmetric_form_conserves_with_variable_h).",
    ),
    Record(
        "eq:4", "2", "Gradient estimate ⟨∇f(xᵢ)⟩ ≅ −Σⱼ (mⱼ/ρⱼ) f(xⱼ) ∇Φ(|xᵢ − xⱼ|/h)|ₓ₌ₓᵢ.",
        implementation="meshfree_lab.sph.approximation.gradient_matrices",
        test=f"{T1}::test_eq4_sign",
        notebook=NB,
        verdict="erratum",
        impact='Coded as printed with ∇ taken at the evaluation point, every SPH gradient points the wrong way: pressure forces attract, and a diffusion solver becomes anti-diffusive.',
        paper_says="⟨∇f(x)⟩_{x=xᵢ} ≅ −Σⱼ (mⱼ/ρⱼ) f(xⱼ) ∇Φ(|xᵢ − xⱼ|/h)|_{x=xᵢ}",
        correct="⟨∇f(xᵢ)⟩ = +Σⱼ (mⱼ/ρⱼ) f(xⱼ) ∇ᵢWᵢⱼ with ∇ acting on the evaluation point xᵢ "
                "(the reading fixed by '|_{x=xᵢ}' and by the paper's own ∇Φᵢⱼ = "
                "∇Φ(|x − xⱼ|/hⱼ)|_{x=xᵢ} under (6), used with the right sign in (8)); the minus "
                "sign is right only if ∇ acts on xⱼ (∇ⱼWᵢⱼ = −∇ᵢWᵢⱼ)",
        evidence="f = x on a 1D lattice, interior particle, cubic spline, h = 2Δx: +Σ V f ∇ᵢW = "
                 "+1.000000000000 (exact), the printed formula with ∇ on xᵢ gives −1.0, with ∇ on "
                 "xⱼ +1.0; with h = 1.3Δx the three values are +1.0224, −1.0224, +1.0224 "
                 "(the 2.2 % is the lattice defect of a non-integer h/Δx).",
    ),
    Record(
        "claim:variable-h", "2",
        "h may vary in space and time so that the number of neighbours stays about constant.",
        implementation="meshfree_lab.sph.density.adapt_smoothing_length",
        test=f"{T1}::test_adaptive_h_keeps_neighbour_count",
        notebook=NB,
        verdict="holds",
        evidence="hᵢ = η(mᵢ/ρᵢ)^(1/n) with the summation density ρᵢ = Σⱼ mⱼW(rᵢⱼ, hᵢ), iterated to "
                 "a fixed point (19 iterations to 1e-6): on a 2D set with a 4:1 spacing jump "
                 "(3400 particles, equal masses) the neighbour count is 21.0 on both sides away "
                 "from walls and jump, against 69.0 and 5.0 with one h; ρ = 0.9998 and 0.0625 "
                 "(exact 1 and 1/16). 1D: 4η ≈ 5 neighbours everywhere vs 9:3 with one h.",
    ),
    Record(
        "claim:error-decomposition", "2",
        "Interpolation error ε_I = ε_S + ε_T with ε_S = f − ⟨f⟩ (smoothing) and "
        "ε_T = ⟨f⟩ − Σ f(xᵢ)Φ mᵢ/ρᵢ (truncation).",
        implementation="meshfree_lab.sph.errors.truncation_study",
        test=f"{T2}::test_smoothing_error_second_order",
        notebook=NB,
        verdict="holds",
        evidence="ε_S computed with no particles (Gauss–Legendre in polar coordinates, exact for "
                 "polynomials: ⟨1⟩ − 1 < 1e-13 in 1D–3D) falls as h^1.98 (2D, f = 1 + sin2πx cos2πy); "
                 "ε_T measured separately on 5 particle sets in 3 regimes behaves independently "
                 "(table in book/02): the split is an identity and isolates the two mechanisms.",
    ),
    Record(
        "claim:truncation-random", "2",
        "For randomly placed particles the truncation error behaves like Monte Carlo, 'of order √h'.",
        implementation="meshfree_lab.sph.errors.random_truncation_std",
        test=f"{T2}::test_truncation_random_monte_carlo",
        notebook=NB,
        verdict="erratum",
        impact='Refining the smoothing length on random particles does not reduce the quadrature noise: with h ∝ Δx it stays O(1). Accuracy needs more neighbours per support (N hⁿ → ∞), not a smaller h.',
        paper_says="the truncation error of the Monte Carlo estimate for randomly placed particles is √h",
        correct="Monte Carlo, yes: std ε_T = sqrt((|Ω|∫f²W² − ⟨f⟩²)/N) ≈ |f| sqrt(c_W/(N hⁿ)), "
                "i.e. N^(-1/2) at fixed smoothing length h (= Δx^(n/2); √Δx only in 1D), growing "
                "like h^(-n/2) at fixed N, and O(1) (no convergence) when h ∝ Δx. '√h' is right "
                "only if h stands for 1/N, not for the smoothing length",
        evidence="cubic spline, RMS over evaluation points and 24 seeds: h fixed, rate in N "
                 "−0.48 in 1D and −0.49 in 2D (quartic 1D −0.48), measured/predicted std within "
                 "20 %; N fixed (2048 in 1D, 128² in 2D), rate in h −0.52 and −0.97; "
                 "h = 1.3Δx, rate in Δx −0.02 (1D) and 0.01 (2D), ε_T ≈ 0.8 (1D) and 0.4 (2D) at "
                 "every resolution.",
    ),
    Record(
        "claim:truncation-quasi-random", "2",
        "For irregular but evenly spread particles the truncation error is of order h|log h|^(n−1) "
        "(Niederreiter).",
        implementation="meshfree_lab.sph.errors.truncation_study",
        test=f"{T2}::test_truncation_halton_2d_beats_monte_carlo",
        notebook=NB,
        verdict="erratum",
        impact='Low-discrepancy particles help only at fixed h (the error then falls almost like 1/N); shrinking h at fixed N makes the error grow, so the printed rate in h cannot guide a refinement study.',
        paper_says="Niederreiter: for irregular but evenly distributed particles the truncation error "
                   "is of order h|log h|^(n−1)",
        correct="Koksma–Hlawka: |ε_T| ≤ V_HK(fW) D*_N with D*_N = O((log N)^n/N) (O((log N)^(n−1)/N) "
                "for (t,m,n)-nets), i.e. 'h|log h|^(n−1)' with h standing for 1/N at FIXED "
                "smoothing length; V_HK(fW) grows as the smoothing length shrinks, so in the "
                "smoothing length the error grows at fixed N and stalls at O(1) when h ∝ Δx",
        evidence="cubic spline, 2D, h = 0.08 fixed: scrambled Halton rate in N −1.00, scrambled "
                 "Sobol −1.32 (faster than the bound, as scrambled nets do for smooth integrands), "
                 "random −0.48; N = 128² fixed, rate in h −1.98 (Halton), −2.81 (Sobol): the error "
                 "grows as h shrinks; h = 1.3Δx: rate in Δx 0.03 (Halton), −0.02 (Sobol), ε_T ≈ "
                 "0.1 at every resolution. In 1D a scrambled Halton set of N = 2^k points is a "
                 "shifted lattice (rate Δx^4.0).",
    ),
    Record(
        "claim:boundary-deficiency", "2",
        "SPH lacks consistency near boundaries; ghost particles outside the domain and corrected "
        "(RKPM/MLS) kernels restore it.",
        implementation="meshfree_lab.sph.correction.rk_linear_operators",
        test=f"{T2}::test_boundary_deficiency_and_corrected_kernels",
        notebook=NB,
        verdict="holds",
        evidence="1D lattice, f = eˣ, h = 2Δx, Δx = 0.04 … 0.005: max error of (3) 0.93 → 0.91 "
                 "(rate 0.01, Σ V W ≈ 1/2 at the wall), of the plain gradient (4) 22 → 171 (rate "
                 "−0.98); Shepard rate 0.98 (value), linear RK 1.94 (value) and 0.98 (gradient), "
                 "Bonet–Lok gradient 0.98; RK value and gradient of a linear field on 400 random "
                 "2D particles exact to 2e-15 / 6e-14. Mirror ghosts on a 2D lattice, f = "
                 "cos πx cos πy: max error 0.42 → 3.3e-3, equal to the interior error (3.1e-3; "
                 "identical to an unbounded lattice to 1e-12).",
    ),
)
