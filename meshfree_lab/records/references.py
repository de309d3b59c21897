"""Records of the reference list and the citations in the text (book/08)."""

from meshfree_lab.paper import Record

NB = "08_errata.ipynb"

RECORDS = (
    Record("ref:list", "references", "The reference list [1]-[29] and the citations attached to them in sections 1-4."),
)
