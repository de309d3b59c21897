"""Records of section 2, first part: the delta function and the kernels (book/01)."""

from meshfree_lab.paper import Record

NB = "01_delta_and_kernels.ipynb"

RECORDS = (
    Record("eq:1", "2", "f(x) = ∫ f(x') δ(x' − x) dx'; δ is the limit of a box of width ε and height 1/ε."),
    Record("claim:kernel-properties", "2", "A window Φ(x, h) satisfies ① ∫Φ dx = 1, ② Φ → δ as h → 0, ③ Φ ∈ C₀ᵏ, k ≥ 1."),
    Record("eq:2", "2", "Kernel estimate ⟨f(x)⟩ = ∫ f(x') Φ(|x' − x|/h) dx' → f(x) as h → 0."),
    Record("kernel:gaussian", "2", "Gaussian Φ = (π h²)^(−n/2) exp(−x²/h²), exponential decay instead of compact support."),
    Record("kernel:cubic", "2", "Cubic spline on 0 ≤ q ≤ 2 with C = 2/3 (1D), 10/(7π) (2D), 1/π (3D)."),
    Record("kernel:quartic", "2", "Quartic spline 1 − 6q² + 8q³ − 3q⁴ on q < 1, C fixed by property ① (not printed)."),
    Record("kernel:kimkim", "4", "Window φ(X) = (1 − |X|)^j for |X| < 1, else 0 (used with j = 4 for figure 1 and eq. 17)."),
)
