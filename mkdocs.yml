# The documentation site: `mkdocs serve` (http://127.0.0.1:8000) or
# `mkdocs build --strict` (tests/test_docs.py builds it on every test run).
# Needs the [docs] extra: pip install '.[docs]'.
site_name: heli
site_description: Neuro-adaptive fault-tolerant control of the 2-DOF helicopter (Quanser Aero 2)
docs_dir: docs
strict: true
# a link to an anchor that no page has fails the strict build
validation:
  anchors: warn
# the API reference's Griffe extension lives beside the pages it serves, not among them
exclude_docs: |
  hooks/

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
  - The virtual Aero 2 (twin):
      - twin.md
      - The rotor step fit: twin/step-fit.md
  - Identify your own Aero 2:
      - identification.md
      - The fit to a real Aero 2: identification/fit.md
  - Fault-tolerant control that works on the machine: ftc-machine.md
  - The command line: cli.md
  - Metrics: metrics.md
  - Notebooks:
      - A first simulation: examples/01_first_simulation.ipynb
      - A sweep and its plots: examples/02_sweep.ipynb
      - A rehearsal on the virtual Aero 2: examples/03_virtual_rehearsal.ipynb
      - python-control, the baselines and the measured form: examples/04_python_control.ipynb
      - Identify a machine, then design for it: examples/05_identify_and_design.ipynb
  - API reference:
      - Overview: api.md
      - heli.config: reference/config.md
      - heli.run: reference/run.md
      - heli._core: reference/core.md
      - heli.design: reference/design.md
      - heli.sweep: reference/sweep.md
      - heli.realtime and heli.hardware: reference/realtime.md
      - heli.identify: reference/identify.md
      - heli.reproduce: reference/reproduce.md
      - Errors and warnings: reference/errors.md
  - Changelog: changelog.md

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
  # The notebooks of examples/ (docs/examples links there), executed at build.
  # tests/test_docs.py builds with HELI_DOCS_EXECUTE=false: tests/test_notebooks.py
  # executes them on its own and checks what they show.
  - mkdocs-jupyter:
      include: ["examples/*.ipynb"]
      execute: !ENV [HELI_DOCS_EXECUTE, true]
      allow_errors: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            extensions:
              - docs/hooks/native_docs.py:NativeDocstrings
              - docs/hooks/attribute_comments.py:AttributeComments
              - docs/hooks/sphinx_roles.py:SphinxRoles
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2
