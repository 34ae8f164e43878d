site_name: rein2_tiers
site_description: REIN-2 and its multi-tier factory, RL agents that generate prepared RL agents
docs_dir: docs
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Using it:
      - Training and resuming: usage.md
      - Python API: api.md
      - Generating an agent for a new task: generate.md
      - Configuration reference: config.md
      - Bundled configs and defaults: configs.md
  - The factory:
      - N tiers as a PettingZoo env: tiers.md
      - A factory whose tiers learn: factory.md
      - A family where one agent is not enough: hard_family.md
  - Results:
      - Results in brief: results.md
      - Reproducing Table 1: reproduction.md
      - Running a study: studies.md
      - Hyperparameter search: tuning.md
      - Performance: performance.md
  - Architecture: architecture.md
validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
