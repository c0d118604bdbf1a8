site_name: UAV swarm mission planning and simulation
site_description: A ROS 2 Jazzy node graph that plans and simulates missions for swarms of terrain-following UAVs
docs_dir: docs
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Your own mission: tutorials/your-mission.md
      - Adaptive missions and consensus: adaptive.md
      - Studies (how likely?): studies.md
      - A secure graph: security.md
      - Running one node: nodes.md
  - Concepts:
      - Architecture: architecture.md
      - Project layout: layout.md
  - Reference:
      - Configuration: configuration.md
      - Mission file: reference/mission.md
      - Node parameters: reference/nodes.md
      - Commands: reference/commands.md
  - Benchmarks: benchmarks.md
