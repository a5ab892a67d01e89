# The documentation site: docs/*.md and an API reference built from the docstrings by
# mkdocstrings (griffe reads the sources statically: no import, no numba compilation).
# Build: pip install ".[docs]" && mkdocs build --strict   (tests/test_docs_site.py does it)
site_name: cfdyn
site_description: Nonlinear dynamics of curve-face gear drives
docs_dir: docs
site_dir: site
theme:
  name: readthedocs
  navigation_depth: 3
strict: true
validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
nav:
  - Home: index.md
  - The model: model.md
  - Analyses: analysis.md
  - Periodic orbits and continuation: orbits.md
  - Every attractor, at a speed and over it: attractors.md
  - Campaigns: campaigns.md
  - Against the test rig: validation.md
  - Accuracy: accuracy.md
  - Performance: performance.md
  - The Python API: api.md
  - API reference:
      - "cfdyn (public API)": reference/api.md
      - Results: reference/results.md
      - Campaigns: reference/campaigns.md
      - Analyses and orbits: reference/analyses.md
      - Models and parameters: reference/models.md
plugins:
  - search
  - autorefs
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              warn_missing_types: false
              warn_unknown_params: true
              returns_named_value: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: false
            line_length: 100
            separate_signature: true
            show_symbol_type_heading: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            show_if_no_docstring: false
            inherited_members: false
