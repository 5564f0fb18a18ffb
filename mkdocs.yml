# The user guides in docs/, built by `make docs` into site/ (tests build it with --strict).
site_name: breakfast-cli
site_description: A household robot that learns, serves and creates breakfasts, as a CLI with a PyBullet household
docs_dir: docs
site_dir: site
theme:
  name: mkdocs
  navigation_depth: 3
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - admonition
# Broken links, missing pages and anchors that do not exist fail `mkdocs build --strict`.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Using it:
      - How it works: method.md
      - Command reference: commands.md
      - Contracts for scripts: contracts.md
      - The store and your own household: store.md
  - The robot:
      - The robot and what it knows: robot.md
      - Perception and datasets: perception.md
      - Videos and recordings: recordings.md
      - Episodes for robot learning (LeRobot): lerobot.md
      - The Gymnasium environment: env.md
      - On a Fetch, over ROS 1: ros.md
  - Experiments:
      - Results beside the paper: results.md
      - Creativity: creativity.md
      - The STM study: stm.md
      - Running a study (breakfast gui): gui.md
      - Clusters and shards: clusters.md
      - 'Same seed, any machine': reproducibility.md
  - Development:
      - Code layout: layout.md
      - Benchmarks: benchmarks.md
      - 'Speed: one setup': speed.md
