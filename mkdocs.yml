site_name: legforce
site_description: Structural and terrain-contact solver for walking robots
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
  - pymdownx.superfences
  - pymdownx.highlight
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            docstring_style: numpy
            show_if_no_docstring: true
            members_order: source
            filters: ["!^_"]
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - How-to guides:
      - Describe a modular robot: modular-robot.md
      - Bring a URDF or library robot: urdf-robot.md
      - Terrains: terrains.md
      - Stances and placement: placement.md
      - Choose a force method: force-methods.md
      - Is this leg strong enough?: structure.md
      - Sections, stresses and sizing in detail: leg-structure.md
      - Gaits: gaits.md
      - Stability and overturning: stability.md
      - What can it carry?: capacity.md
      - The stair-climbing WMR: wmr.md
      - The leg mechanism: leg.md
      - The leg's cam: leg_cam.md
      - The 3-D view: view.md
      - Sweeps on Dask: dask.md
  - Theory:
      - The seeds' equations: theory.md
      - Conventions: conventions.md
      - References: references.md
  - Validation: validation.md
  - Reference:
      - Command line: cli.md
      - Outputs, exit codes, option bounds: cli-outputs.md
      - Checks and limits of descriptions: limits.md
      - Python API: api.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Layout, dependencies, status: project.md
  - Changelog: changelog.md
