# The documentation site: `tools/docs.sh` builds it into build/site (offline,
# strict: a broken link, anchor or missing page fails); tools/test.sh does the same.
site_name: hilsim
site_description: A real-time, partitioned engine simulator for HIL benches
docs_dir: docs
site_dir: build/site
theme:
  name: readthedocs
  navigation_depth: 3
strict: true
use_directory_urls: false
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
nav:
  - Home: index.md
  - Getting started:
      - Running hilsim: running.md
      - Real time and check-host: real-time.md
      - Configuration reference: configuration.md
      - Layout: layout.md
  - The plant:
      - Engine model: engine-model.md
      - Parameter reference: parameters.md
      - Solvers: solvers.md
  - The bench:
      - "CAN: the frame contract": can.md
      - Closed loop and scenarios: closed-loop.md
      - ECU diagnostics: diagnostics.md
      - Failure testing: faults.md
      - Lock-step: lockstep.md
      - Campaigns: campaigns.md
  - Files and logs:
      - LCM log: lcm.md
      - Measurement files: measurement-files.md
  - FMUs:
      - Import an FMU: fmu-import.md
      - Export the engine: fmu-export.md
  - Testing:
      - The guest harness: guest-harness.md
      - Benchmarks: benchmarks.md
      - Results sheet: results.md
