description: The simulator alone, waiting for commands on road/policy/action (drive it with `road run driver`).
nodes:
  - kind: sim
    name: road_sim
    parameters:
      scenario: intersection
      seed: 0
