# The docs site: `pip install ".[docs]"`, then `mkdocs build --strict` (what CI runs) or
# `mkdocs serve`. docs/hooks.py generates one page per registered environment from the
# Rust config structs, one API page per public module, and adds rmp_core's rustdoc (built
# by cargo doc) under rustdoc/; without cargo (or with RMP_DOCS_RUSTDOC=skip) it skips
# rustdoc and says so.
site_name: rmp-gym
site_description: The Reaction Mass Pendulum as a Gymnasium / stable-baselines3 environment, with a Rust core
docs_dir: docs
exclude_docs: |
  hooks.py
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Install: install.md
  - Using it: usage.md
  - Environments: []  # filled by docs/hooks.py, one page per registered env id
  - Tasks: tasks.md
  - Controllers: controllers.md
  - Physics: physics.md
  - Results:
      - Learned vs Lyapunov: benchmark.md
      - Training: training.md
      - Throughput: performance.md
      - Humanoid: humanoid.md
  - Result files: []  # filled by docs/hooks.py: results/README.md, then each results/ table
  - Examples: examples.md
  - Errata: errata.md
  - Reliability: reliability.md
  - Python API: []  # filled by docs/hooks.py: api.md, then one page per public module
  - Rust API: rust.md
  - Architecture: architecture.md  # ARCHITECTURE.md, brought in by docs/hooks.py
  - Development: development.md
  - Citing: citing.md
hooks:
  - docs/hooks.py
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [rmp_gym/python]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
