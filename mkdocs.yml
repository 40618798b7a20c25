site_name: gravturn
site_description: Rocket gravity-turn trajectories by analytic power-series methods
site_dir: site
docs_dir: docs
strict: true
# the scripts beside the pages (the figure script, the griffe extension) are not part of the site
exclude_docs: |
  *.py

nav:
  - Home: index.md
  - Install: install.md
  - Tutorial: tutorial.md
  - Theory: theory.md
  - Errata of the paper: errata.md
  - Command line: cli.md
  - Python API: api.md
  - Architecture: architecture.md
  - Benchmarks: benchmarks.md

theme:
  name: material
  features:
    - content.code.copy
    - navigation.sections
    - toc.follow

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details

extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/griffe_sphinx_roles.py:SphinxRoles
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            show_symbol_type_heading: true
            show_symbol_type_toc: true
            show_signature_annotations: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
