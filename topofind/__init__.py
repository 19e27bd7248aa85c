"""topofind: topology finding of structural patterns (Oval et al., AAG 2018).

The pipeline flows one way: boundary -> skeleton -> coarse mesh -> (rules) -> dense mesh ->
pattern -> relaxed pattern -> metrics -> report. Sub-packages:

* `topofind.engine`: the coarse quad mesh and the rewrite engine (matching, propagation, strip
  collapse, rule sequences);
* `topofind.grammar`: the rule DSL (lark grammar, AST, static checks);
* `topofind.rules`: the built-in rule library (A-K and variants);
* `topofind.formats`: reading and writing meshes (topofind JSON, COMPAS JSON, OBJ);
* `topofind.geometry`: domains, surfaces and the medial-axis decomposition.
"""

__version__ = "0.1.0"
