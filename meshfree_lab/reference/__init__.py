"""Independent references: sympy exact solutions and scikit-fem FEM solutions.

Nothing here imports a meshfree method it is used to check.
"""
