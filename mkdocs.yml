# The documentation site: `mkdocs build --strict` (scripts/test.sh, ctest docs.site_builds) writes
# it to site/; `mkdocs serve` shows it while you edit. Transcripts and tables that programs print
# are in docs/generated/, written by scripts/docs.sh and included with --8<-- (pymdownx.snippets,
# paths from the repository's top).
site_name: ffrig
site_description: Data-driven iterative feedforward tuning on a lab rig of LCM processes
docs_dir: docs
site_dir: site
use_directory_urls: false   # the built site opens from file:// as well
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
nav:
  - Home: index.md
  - Getting started:
      - First session: getting-started.md
      - Installing: installing.md
  - The study:
      - The paper's study: study.md
      - Task flexibility against ILC: flexibility.md
      - The mathematics: mathematics.md
      - Alarms and their calibration: alarms.md
      - Sweeps on Dask: sweep.md
      - Rational feedforward: rational.md
      - Multi-axis stages: multi-axis.md
      - "Multi-axis: the mathematics": multi-axis-math.md
  - The rig:
      - Processes and sessions: rig/index.md
      - Clocks: rig/clocks.md
      - Channels: rig/channels.md
      - Session files: rig/files.md
      - Watching in a browser: rig/view.md
      - Faults: rig/faults.md
      - Security: rig/security.md
  - Stages:
      - Your own stage: own-stage.md
      - A flexible stage: two-mass.md
  - Python: python.md
  - Importing and exporting: importing.md
  - Configuration reference: configuration.md
  - Performance: performance.md
  - Developing:
      - Where to change what: developing.md
      - How the controller is built: controller.md
      - Tests and documentation: testing.md
      - The paper's setup: paper-setup.md
      - Changes: changelog.md
