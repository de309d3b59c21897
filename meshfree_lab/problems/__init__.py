"""The paper's numerical examples: the duct flow (17) of section 4."""

from meshfree_lab.problems.duct import PROBES, DuctFlow, duct_flow, duct_nodes

__all__ = ["duct_flow", "DuctFlow", "PROBES", "duct_nodes"]
