description: The full graph — simulator, live ViT judge (explained by the knowledge-graph rules), PPO policy acting.
nodes:
  - kind: sim
    name: road_sim
    parameters:
      scenario: intersection
      seed: 7
  - kind: judge
    name: road_judge
    parameters:
      backend: vit
      explain_with_rules: true
  - kind: policy
    name: road_policy
    parameters:
      policy: ros_ws/models/policy_intersection_road.pt
      episodes: 4
    exit_when_finished: true
