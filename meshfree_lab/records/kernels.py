"""Records of section 2, first part: the delta function and the kernels (book/01)."""

from meshfree_lab.paper import Record

NB = "01_delta_and_kernels.ipynb"
T = "tests/test_kernels.py"

RECORDS = (
    Record(
        "eq:1", "2",
        "f(x) = ∫ f(x') δ(x' − x) dx'; δ is the limit of a box of width ε and height 1/ε.",
        implementation="meshfree_lab.kernels.Kernel",
        test="tests/test_kernels.py::test_box_delta_limit",
        notebook=NB, verdict="holds",
        evidence="Box average of sin at x = 0.7 converges at fitted rate 2.00 with error "
                 "f''ε²/24 to 0.01 % (chapter 1, section 1.1).",
    ),
    Record(
        "claim:kernel-properties", "2",
        "A window Φ(x, h) satisfies ① ∫Φ dx = 1, ② Φ → δ as h → 0, ③ Φ ∈ C₀ᵏ, k ≥ 1.",
        implementation="meshfree_lab.kernels.Kernel",
        test="tests/test_kernels.py::test_normalisation",
        notebook=NB, verdict="holds-with-convention",
        paper_says="Every window has properties ①–③, in particular ③ Φ ∈ C₀ᵏ with k ≥ 1.",
        correct="① and ② hold for all five kernels; ③ fails for two of the paper's own windows: "
                "the Gaussian is C^∞ but not compactly supported (the paper notes its exponential "
                "decay), and the section-4 window (1 − |X|)^j is only C⁰ at the origin (slope −j).",
        evidence="Normalisation by Cartesian adaptive quadrature in 1/2/3D to 2e-8; smoothness "
                 "classes found with sympy: cubic, quartic, Wendland C², Kim–Kim C⁰ at q = 0 "
                 "(C^(j−1) at q = 1), Gaussian C^∞ (chapter 1, section 1.4).",
    ),
    Record(
        "claim:smoothing-length-is-support", "2",
        "h is the radius of the support of Φ(x, h) when the support is compact ('smoothing length').",
        implementation="meshfree_lab.kernels.Kernel.support",
        test="tests/test_kernels.py::test_compact_support_and_positivity",
        notebook=NB, verdict="holds-with-convention",
        paper_says="h 는 창함수 Φ(x, h) 가 컴팩트 받침을 갖는 경우 받침의 반경 (h is the radius of the "
                   "support); yet the paper's own cubic spline vanishes only for q = r/h ≥ 2.",
        correct="h is a length scale; the support radius is κh with κ = 2 for the cubic spline, 1 for "
                "the quartic spline and the windows of section 4, and no compact support for the Gaussian. "
                "Every kernel here states κ as `support`.",
        evidence="The cubic spline's profile is 1/4 (2 − q)³ > 0 on 1 < q < 2 (chapter 1 figure); the "
                 "test checks Φ > 0 strictly inside κh and Φ = 0 beyond it for every kernel.",
    ),
    Record(
        "eq:2", "2",
        "Kernel estimate ⟨f(x)⟩ = ∫ f(x') Φ(|x' − x|/h) dx' → f(x) as h → 0.",
        implementation="meshfree_lab.kernels.Kernel.__call__",
        test="tests/test_kernels.py::test_kernel_estimate_is_second_order",
        notebook=NB, verdict="holds-with-convention",
        paper_says="⟨f(x)⟩ = ∫ f(x') Φ(|x' − x|/h) dx', with Φ written as a function of q = |x' − x|/h alone.",
        correct="⟨f(x)⟩ = ∫ f(x') Φ(x' − x, h) dx' with Φ(x, h) = C h⁻ⁿ f(|x|/h); a function of q "
                "alone integrates to hⁿ, not 1, so the h⁻ⁿ factor is implied.",
        evidence="With the normalised kernel the estimate converges at fitted rate 2.00 for all five "
                 "kernels and the error equals ½ μ₂ f'' h² to 1 % (chapter 1, section 1.5).",
    ),
    Record(
        "kernel:gaussian", "2",
        "Gaussian Φ = (π h²)^(−n/2) exp(−x²/h²), exponential decay instead of compact support.",
        implementation="meshfree_lab.kernels.Gaussian",
        test="tests/test_kernels.py::test_normalisation",
        notebook=NB, verdict="holds",
        evidence="sympy: C = π^(−n/2) in 1/2/3D; quadrature mass 1 to 2e-8 (x² read as |x|²). The "
                 "library cuts it at 3h for neighbour search; the lost mass (1.2e-4 in 2D) is reported.",
    ),
    Record(
        "kernel:cubic", "2",
        "Cubic spline on 0 ≤ q ≤ 2 with C = 2/3 (1D), 10/(7π) (2D), 1/π (3D).",
        implementation="meshfree_lab.kernels.CubicSpline",
        test="tests/test_kernels.py::test_printed_cubic_constants_and_quartic_constants",
        notebook=NB, verdict="holds",
        evidence="sympy derives exactly 2/3, 10/(7π), 1/π; Cartesian quadrature confirms mass 1; C².",
    ),
    Record(
        "kernel:quartic", "2",
        "Quartic spline 1 − 6q² + 8q³ − 3q⁴ on q < 1, C fixed by property ① (not printed).",
        implementation="meshfree_lab.kernels.QuarticSpline",
        test="tests/test_kernels.py::test_printed_cubic_constants_and_quartic_constants",
        notebook=NB, verdict="holds-with-convention",
        paper_says="Φ = C/hⁿ (1 − 6q² + 8q³ − 3q⁴) for 0 < q < 1, C 'determined by property ①'.",
        correct="0 ≤ q < 1 (the origin belongs to the support), C = 5/4 (1D), 5/π (2D), 105/(16π) (3D); "
                "the profile factors as (1 − q)³(1 + 3q), Wendland's 1D C² function.",
        evidence="sympy integration of the printed profile; Cartesian quadrature in 1/2/3D; C² (sympy).",
    ),
    Record(
        "kernel:kimkim", "4",
        "Window φ(X) = (1 − |X|)^j for |X| < 1, else 0 (used with j = 4 for figure 1 and eq. 17).",
        implementation="meshfree_lab.kernels.KimKimWindow",
        test="tests/test_kernels.py::test_kimkim_window_is_only_continuous_at_origin",
        notebook=NB, verdict="holds-with-convention",
        paper_says="φ(X) = (1 − |X|)^j, unnormalised, with Φ_ρ(X) = ρ⁻ⁿ Φ(X/ρ).",
        correct="For MLS the constant cancels; normalised it is (j+1)/2, (j+1)(j+2)/(2π), "
                "(j+1)(j+2)(j+3)/(8π). It is only C⁰ at X = 0, so it violates property ③ of section 2.",
        evidence="sympy constants (5/2, 15/π, 105/(4π) for j = 4) and smoothness (C⁰ at 0, C³ at 1).",
    ),
)
