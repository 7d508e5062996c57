site_name: LocoTraction
site_description: Heavy-haul locomotive traction and rail-wear control — a Gymnasium environment built from Y. Tian's thesis
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
nav:
  - Home: index.md
  - Environment:
      - The env: environment.md
      - Parameter sets: parameter_sets.md
  - Baselines:
      - Controllers: baselines.md
      - Gains, thesis vs designed: baselines/report.md
  - Training and benchmark:
      - How to: agents.md
      - Attempts: training.md
      - Benchmark suite v1: suite.md
      - Benchmark suite v2: suite_v2.md
      - Noise floor (which digits reproduce): noise.md
      - Benchmark tables: benchmark/benchmark.md
      - Benchmark tables, suite v0: benchmark/suite_v0/benchmark.md
      - Benchmark tables, v0: benchmark/v0/benchmark.md
      - Upper bound: benchmark/upper_bound/benchmark.md
      - Attempt-15 agents: benchmark/attempts15/benchmark.md
      - Sweep, wear weight: sweeps/wear_weight.md
  - Results: results.md
  - Validation:
      - Against the thesis: validation.md
      - Integrator order: validation/order.md
  - Model: model.md
  - Drives: drives.md
  - Performance: performance.md
  - Testing: testing.md
  - Code layout: layout.md
  - API reference: api.md
  - Changelog: changelog.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            members_order: source
markdown_extensions:
  - tables
  - admonition
  - pymdownx.superfences
validation:
  nav:
    omitted_files: info
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
