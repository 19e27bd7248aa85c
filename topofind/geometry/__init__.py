"""Domains, surfaces and the medial-axis decomposition (docs/algorithms.md §4, paper §3.1).

Main entry points: `topofind.geometry.domain.Domain` / `load_domain`,
`topofind.geometry.decomposition.decompose`, `topofind.geometry.surfaces.load_surface`,
`topofind.examples.british_museum.british_museum_domain`, `topofind.geometry.draw.draw_decomposition`.
"""
