# The TRKG data set. Bump trkg_version when the content changes; the loaded graph records it.
schema: road/trkg-manifest
trkg_version: "1.1.0"
files:
  regulations: regulations.yaml
  information: information.yaml
  standards: standards.yaml
  scenes: scenes.yaml
