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
  - User guide:
      - Install: guide/install.md
      - Quickstart: guide/quickstart.md
      - Concepts: guide/concepts.md
      - Bundled configs: guide/configs.md
      - Configuration reference: config.md
      - CLI and run directories: guide/cli.md
      - Python API: guide/api.md
      - Generating agents for new tasks: guide/generate.md
      - Racing baselines: guide/race.md
      - Studies: guide/studies.md
      - Hyperparameter search: guide/tuning.md
      - Running on a Ray cluster: guide/cluster.md
      - Troubleshooting: guide/troubleshooting.md
      - Architecture: architecture.md
  - Research record:
      - Table 1: record/table1.md
      - The race: record/race.md
      - The race on MountainCar: record/race_mountaincar.md
      - The factory: record/factory.md
      - Transfer: record/transfer.md
      - Transfer, more families: record/families.md
      - Performance: record/performance.md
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
