# The documentation site: mkdocs build --strict (the [docs] extra); .ci/run builds it after the tests.
site_name: HeliMan-Gym
site_description: Shipboard helicopter deck-handling simulator (Linn & Langlois 2006) and Gymnasium benchmark
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  templates/
  *.py
nav:
  - Home: index.md
  - Examples: examples.md
  - Architecture: architecture.md
  - Environments: environments.md
  - Training: training.md
  - Algorithms, rl-zoo3, TensorBoard: algorithms.md
  - Benchmarks: benchmarks.md
  - Control design: control.md
  - Simulator: simulator.md
  - Validation: validation.md
  - Model: model.md
  - Distributed campaigns and sweeps: distributed.md
  - Security and trust: security.md
  - Time-step convergence: convergence_table.md
  - Stability of the towed aircraft: stability_table.md
  - Stiffness of the linearised plant: stiffness_table.md
  - Integrator accuracy: integrator_accuracy.md
  - API reference:
      - Overview: api/index.md
      - Plant and control systems (heliman_env.model): api/model.md
      - Environments (heliman_env.envs): api/envs.md
      - Controllers and I/O: api/controllers.md
      - SB3 and rl-zoo3 (heliman_env.sb3, heliman_env.zoo): api/sb3.md
      - Simulator (heliman_env.sim): api/sim.md
      - Benchmark harness (heliman_env.bench): api/bench.md
      - Rendering (heliman_env.view): api/view.md
      - Agents (agents): api/agents.md
      - Baselines (baselines): api/baselines.md
theme:
  name: readthedocs
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
