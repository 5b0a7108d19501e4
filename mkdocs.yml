# The documentation site: `make docs` builds it into site/ (strict: a broken link, a missing reference or a
# docstring the API reference cannot read fails the build; `make test` builds it too).
site_name: wec-fmu
site_description: Wave-energy converters as a block diagram of FMUs, and the co-simulation master that runs them
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
hooks:
  - docs/hooks.py
plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.ipynb"]
      execute: !ENV [WEC_FMU_DOCS_EXECUTE, false]   # make docs executes them; make test runs them with nbmake
      allow_errors: false
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - The paper's buoy: tutorials/paper_buoy.ipynb
      - A BEM body in irregular seas: tutorials/bem_irregular.ipynb
      - RM3 against WEC-Sim: tutorials/rm3_wecsim.ipynb
      - Tuning a PTO and the annual energy: tutorials/pto_aep.ipynb
      - Our FMUs in other tools: tutorials/other_tools.ipynb
  - User guide:
      - Python: user-guide/python.md
      - The command: user-guide/command.md
      - File formats: user-guide/files.md
      - Hydrodynamics: user-guide/hydrodynamics.md
      - Devices: user-guide/devices.md
      - Control: user-guide/control.md
      - Studies: user-guide/studies.md
      - Safety: user-guide/safety.md
      - Other masters and tools: interop.md
  - Theory: theory.md
  - Validation: validation.md
  - Performance: performance.md
  - Reference:
      - Python API: reference/api.md
      - Command: reference/cli.md
      - FMU variables: reference/fmus.md
  - Development: development.md
