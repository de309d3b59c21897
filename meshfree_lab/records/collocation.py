"""Records of section 4: meshfree point collocation and the duct flow (book/06, book/07)."""

from meshfree_lab.paper import Record

NB_POISSON = "06_collocation_poisson.ipynb"
NB_DUCT = "07_duct_flow.ipynb"

RECORDS = (
    Record("eq:collocation-rows", "4", "Collocation of −Δu = f, u = g on Γ_D, ∂u/∂n = h on Γ_N: −Σ u_j(Ψ_j^[2,0] + Ψ_j^[0,2])(X_I) = f, Σ u_j ∇Ψ_j·n = h, Σ u_j Ψ_j^[0,0] = g."),
    Record("eq:17", "4", "Duct flow: Δψ = 0 in (−3,3)×(−1,1) minus the disk of radius 1/2, ψ = 0 on the disk, ψ = y on the outer boundary."),
    Record("fig:2", "4", "Figure 2: stream lines (contours of ψ) of the duct flow (not reproduced in the text)."),
    Record("claim:collocation-convergence", "4", "Interpolation converges as nodes are added [13]; collocation needs no integration cells."),
)
