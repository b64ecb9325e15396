# The documentation site: `make docs` builds it into site/ (mkdocs build --strict: a warning fails the build).
# Nothing here downloads at build time: no external fonts (theme.font: false), only the offline search plugin.
site_name: pickcell
site_description: A behaviour-tree task framework for robotic pick-and-sort cells (push-to-pick with a composite hand).
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false

theme:
  name: material
  font: false
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow

plugins:
  - search

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:           # --8<-- "FILE" shows a file of docs/examples/ or cell/examples/ (the tests run it)
      base_path: [docs/examples, cell/examples]
      check_paths: true
  - pymdownx.highlight
  - pymdownx.inlinehilite

validation:
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Using the cell:
      - Scenario files: scenarios.md
      - Objects and the object library: objects.md
      - Writing trees: writing-trees.md
      - Tree reference: tree-reference.md
      - Embedding in a controller: embedding.md
      - The cell on a line (PackML, OPC UA): line.md
      - Real cells: real-cell.md
  - How it works:
      - Perception and Φ: perception.md
      - Grasping and motion: grasping.md
      - Architecture and backends: architecture.md
  - Learning and experiments:
      - The paper's experiments: experiments.md
      - Training: training.md
      - The Gymnasium environment: gymnasium.md
      - Clusters (Ray): cluster.md
  - Benchmarks: benchmarks.md
