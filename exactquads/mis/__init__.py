"""Maximum independent sets on any graph: greedy, local search, exact (HiGHS or SCIP).

Graphs are CSR arrays ``(indptr, indices)``, ``scipy.sparse`` matrices or networkx
graphs on vertices ``0..n-1``. Every solver returns a :class:`MISResult` whose set was
checked independent before it was returned.
"""

from exactquads.mis.exact import exact
from exactquads.mis.greedy import greedy
from exactquads.mis.local import local_search
from exactquads.mis.result import MISResult

__all__ = ["MISResult", "exact", "greedy", "local_search"]
