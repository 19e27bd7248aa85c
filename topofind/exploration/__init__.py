"""Performance-driven exploration of a design space (``topofind.exploration``; paper §5).

A *study* (`study`) names a start topology, rule sequences and the downstream settings; each
design runs through the pipeline (`pipeline`: rules -> dense mesh -> relaxed pattern -> metrics ->
sized frames M1-M3) on any `concurrent.futures.Executor` (`executors`), its stages cached by a
content hash of their inputs (`cache`); `report` writes the table, gallery, map and HTML page.
"""
