"""``road_policy``: the deployment-style inference loop — a saved PPO policy drives, nothing learns.

Training is ``road policy train`` (the learner owns its simulators and judges); this node is what a
launched graph runs to act with a trained policy.
"""

from __future__ import annotations

from rcl_interfaces.msg import ParameterDescriptor

from road_policy_node.lockstep import LockStepDriver
from road_policy_node.policy_io import load_policy


class PolicyNode(LockStepDriver):
    def __init__(self, node_name: str = "road_policy", **kwargs):
        super().__init__(node_name, **kwargs)
        path = self.declare_parameter("policy", "", ParameterDescriptor(
            description="policy file written by `road policy train` (policy.pt)", read_only=True)).value
        mode = self.declare_parameter("mode", "act", ParameterDescriptor(
            description="act: drive with the saved policy (training runs through `road policy train`)", read_only=True)).value
        self.deterministic = self.declare_parameter("deterministic", True, ParameterDescriptor(
            description="take the most probable action instead of sampling", read_only=True)).value
        if mode != "act":
            raise ValueError(f"mode={mode!r}: a launched policy node only acts; train with `road policy train`")
        if not path:
            raise ValueError("parameter 'policy' is required: the path of a policy.pt file")
        self.policy = load_policy(path)  # PolicyFileError names the file
        self.drive = self.policy.driver(self.deterministic)
        self.scenario = self.policy.metadata["scenario"]
        self.get_logger().info(f"acting with {path} ({self.scenario}, {self.policy.metadata.get('reward')} reward)")

    def choose_action(self, observation: dict) -> int:
        if observation["scenario"] != self.scenario:
            # Acting on another map's observations would be meaningless: stop instead of driving blind.
            self.get_logger().error(f"policy was trained on {self.scenario}, the simulator runs {observation['scenario']}; stopping")
            self.finished = True
            return observation["action_names"].index("IDLE")
        if tuple(observation["features"]) != self.policy.features:
            self.get_logger().error(f"policy was trained on the columns {list(self.policy.features)}, the simulator observes "
                                    f"{observation['features']} (its turn_signals parameter); stopping")
            self.finished = True
            return observation["action_names"].index("IDLE")
        return self.drive(observation)


def main(args=None) -> int:
    """``ros2 run road_policy_node policy``: exits once its episodes are done."""
    from road_runtime.node_main import run_node_main

    return run_node_main(PolicyNode, args, exit_when_finished=True)


if __name__ == "__main__":
    raise SystemExit(main())
