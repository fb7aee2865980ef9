"""The pure core: item catalogue, scenes and scene graphs, the belief over them, Eq. 1
entropy and its injection, and sampling hypotheses. Plain Python over plain data: no
subprocess, no pybullet, no torch."""
