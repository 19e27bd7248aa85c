"""Performance-driven exploration of a design space (``topofind.exploration``; paper §5).

A *study* (`study`) names a start topology, rule sequences and the downstream settings; a design
with a site-less sequence and ``enumerate`` is a family, expanded into its members before any
design runs (`families`). Where the
domain and surface come from is resolved once (`source`); each design runs through the typed
stages of one pipeline (`pipeline`: rules -> dense mesh -> relaxed pattern -> metrics -> sized
frames M1-M3), the same stages `topofind design` writes out file by file (`design`), on any
`concurrent.futures.Executor` (`executors`). The stages' results and the design's record are
dataclasses (`records`: `GeometryResult`, `SizingResult`, `DesignRecord`, `Status`), turned into
JSON only at the edges; the stages are cached by a content hash of their inputs in verified
JSON + npz entries (`cache`); `run` schedules a study and `report` writes the table, gallery, map
and HTML page.
"""
