site_name: topofind
site_description: Topology finding of structural patterns
repo_url: ""
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
nav:
  - Home: index.md
  - The rule language: rule-language.md
  - Sequences: sequences.md
  - Viewing meshes and choosing sites: viewer.md
  - Design studies: studies.md
  - Searching the design space: search.md
  - File formats: formats.md
  - Domains and surfaces: domain-format.md
  - Architecture: architecture.md
  - Algorithms: algorithms.md
  - Structural methods: structural.md
  - The British Museum example: british-museum.md
  - API reference:
      - topofind.engine: api/engine.md
      - topofind.grammar: api/grammar.md
      - topofind.geometry: api/geometry.md
      - topofind.formats: api/formats.md
      - topofind.dense: api/dense.md
      - topofind.patterns: api/patterns.md
      - topofind.relaxation: api/relaxation.md
      - topofind.formfinding: api/formfinding.md
      - topofind.analysis: api/analysis.md
      - topofind.metrics: api/metrics.md
      - topofind.som: api/som.md
      - topofind.exploration: api/exploration.md
      - topofind.search: api/search.md
      - topofind.viewer: api/viewer.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          # the package as installed: engine/, grammar/ and rules/ are mapped into it by
          # pyproject.toml, so `make docs` lays out build/docs-src/topofind with links to them
          paths: [build/docs-src]
          options:
            docstring_style: numpy
            show_source: false
            show_submodules: true
            members_order: source
            heading_level: 2
markdown_extensions:
  - admonition
  - toc:
      permalink: true
