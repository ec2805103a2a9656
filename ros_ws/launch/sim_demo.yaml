description: The simulator driven by a scripted ego for a few episodes (backbone demo and tests).
nodes:
  - kind: sim
    name: road_sim
    parameters:
      scenario: intersection
      seed: 7
      density: 1.5
  - kind: driver
    name: road_driver
    parameters:
      driver: aggressive
      episodes: 4
    exit_when_finished: true
