# The documentation site: `mkdocs serve` (http://127.0.0.1:8000) or
# `mkdocs build --strict` (tests/test_docs.py builds it on every test run).
# Needs the [docs] extra: pip install '.[docs]'.
site_name: heli
site_description: Neuro-adaptive fault-tolerant control of the 2-DOF helicopter (Quanser Aero 2)
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

nav:
  - Home: index.md
  - Scenario files: scenario.md
  - The model as implemented: model.md
  - Paper map: paper-map.md
  - Errata and open choices: errata.md
  - RBF networks: networks.md
  - Measured signals: measured-signals.md
  - "Baselines: LQR and PID": baselines.md
  - The wind (Section V): wind.md
  - heli reproduce: reproduce.md
  - Sweeps: sweeps.md
  - The real-time loop: realtime.md
  - The virtual Aero 2 (twin): twin.md
  - Identify your own Aero 2: identification.md
  - Fault-tolerant control that works on the machine: ftc-machine.md
  - API reference: api.md

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
