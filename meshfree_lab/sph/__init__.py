"""Smoothed particle hydrodynamics (section 2 of the paper).

Submodules are imported by their full path, e.g. ``meshfree_lab.sph.riemann``;
this package file stays light.  Dynamics (equations of motion (5)–(10'),
artificial viscosity, time integration, the Sod shock tube, the tensile
instability) live in ``equations``, ``viscosity``, ``integrate``, ``riemann``,
``shock_tube_sod`` and ``tensile``.

``shock_tube`` (the Sod problem driver, defined in ``shock_tube_sod``) is exposed
here and imported lazily on first use, so importing one submodule never pulls in
the others.
"""

__all__ = ["shock_tube"]


def __getattr__(name):
    if name == "shock_tube":
        from meshfree_lab.sph.shock_tube_sod import shock_tube

        return shock_tube
    raise AttributeError(f"module 'meshfree_lab.sph' has no attribute {name!r}")
