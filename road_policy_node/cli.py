"""``road policy train`` and ``road evaluate`` (registered into the ``road`` CLI)."""

from __future__ import annotations

import shlex
import sys
from dataclasses import fields
from pathlib import Path


def _train_args(parser) -> None:
    from road_policy_node.train import TrainConfig

    defaults = TrainConfig()
    parser.add_argument("--scenario", choices=["intersection", "roundabout"], default=defaults.scenario)
    parser.add_argument("--reward", choices=["road", "baseline"], default=defaults.reward,
                        help="road: crash penalty scaled by the judge's liability ratio; baseline: uniform")
    parser.add_argument("--total-steps", type=int, default=defaults.total_steps, help=f"(default {defaults.total_steps})")
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--sims", type=int, default=defaults.sims, help="simulator processes feeding the learner (default 2)")
    parser.add_argument("--backend", choices=["auto", "vit", "rules"], default=defaults.backend,
                        help="judge backend (auto: the ViT when ros_ws/models has its checkpoint, else the rules)")
    parser.add_argument("--core", choices=["stock", "fast"], default=defaults.core, help="simulation core")
    parser.add_argument("--n-steps", type=int, default=defaults.n_steps, help="rollout length per update, all simulators (Table 3: 4096)")
    parser.add_argument("--learning-rate", type=float, default=defaults.learning_rate)
    parser.add_argument("--checkpoint-every", type=int, default=defaults.checkpoint_every)
    parser.add_argument("--kg-uri", default=defaults.kg_uri,
                        help="rule backend's KG: '' embedded FalkorDB (default), bolt://..., or memory")
    parser.add_argument("--out", type=Path, required=True, help="run directory (re-use it to resume)")


def cmd_train(args) -> int:
    from road_policy_node.train import TrainConfig, train

    names = {f.name for f in fields(TrainConfig)}
    config = TrainConfig(**{k: v for k, v in vars(args).items() if k in names})
    command = "road " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    path = train(config, args.out, command=command)
    print(f"policy written to {path}")
    return 0


def cmd_evaluate(args) -> int:
    from road_policy_node.evaluate import evaluate, print_result

    result = evaluate(args.policy, args.scenario, args.episodes, seed=args.seed, sims=args.sims,
                      backend=args.backend, core=args.core, progress=not args.json, kg_uri=args.kg_uri)
    print_result(result, args.json)
    if args.output:
        from road import atomic

        atomic.write_json(Path(args.output), result.as_dict())
    return 0


def cmd_experiment(args) -> int:
    from road_policy_node.experiment import run_experiment

    table = run_experiment(args.scenario, args.seeds, args.steps, args.out, parallel=args.parallel,
                           episodes=args.episodes, sims=args.sims, core=args.core, backend=args.backend,
                           n_steps=args.n_steps)
    print(table.read_text())
    print(f"table: {table}  csv: {table.with_suffix('.csv')}  plot: {table.parent / 'convergence.png'}")
    if args.ship:
        from road_policy_node.experiment import ship

        command = "road " + " ".join(shlex.quote(a) for a in sys.argv[1:])
        for path in ship(args.scenario, args.out, args.ship, command):
            print(f"shipped {path}")
    return 0


def register(subparsers) -> None:
    policy = subparsers.add_parser("policy", help="train a driving policy with PPO through the graph")
    verbs = policy.add_subparsers(dest="verb", required=True, metavar="VERB")
    train = verbs.add_parser("train", help="PPO (Table 3 defaults) on simulator nodes + judge; resumable",
                             description="Starts --sims simulator processes and an in-process judge per simulator, "
                                         "trains SB3 PPO on the combined reward, checkpoints atomically every "
                                         "--checkpoint-every steps and resumes from --out after an interruption.")
    _train_args(train)
    train.set_defaults(func=cmd_train)

    evaluate = subparsers.add_parser("evaluate", help="Table 6 columns (CR TO SU, PR SH SE) for a policy",
                                     description="Runs EPISODES episodes through sim + judge nodes and prints crash, "
                                                 "timeout and success rates, and the judge's responsibility split of crashes.")
    evaluate.add_argument("--policy", required=True, help="policy.pt file, or scripted:<aggressive|cautious|random|idle|mixed>")
    evaluate.add_argument("--scenario", choices=["intersection", "roundabout"], required=True)
    evaluate.add_argument("--episodes", type=int, default=100)
    evaluate.add_argument("--seed", type=int, default=1000, help="simulator seeds (use ones never trained on)")
    evaluate.add_argument("--sims", type=int, default=2)
    evaluate.add_argument("--backend", choices=["auto", "vit", "rules"], default="auto")
    evaluate.add_argument("--core", choices=["stock", "fast"], default="stock")
    evaluate.add_argument("--kg-uri", default="", help="rule backend's KG: '' embedded FalkorDB, bolt://..., or memory")
    evaluate.add_argument("--json", action="store_true", help="print the result as JSON")
    evaluate.add_argument("--output", help="also write the result as JSON to this file")
    evaluate.set_defaults(func=cmd_evaluate)

    experiment = subparsers.add_parser("experiment", help="ours vs baseline over K seeds: train, evaluate, table, plot",
                                       description="Trains the ROAD and the baseline reward for --seeds seeds each "
                                                   "(--parallel processes at a time, resumable), evaluates every policy on "
                                                   "held-out seeds, and writes OUT/table.md, OUT/table.csv (mean and 95%% "
                                                   "interval over seeds) and OUT/convergence.png.")
    experiment.add_argument("--scenario", choices=["intersection", "roundabout"], required=True)
    experiment.add_argument("--seeds", type=int, default=3)
    experiment.add_argument("--steps", type=int, default=20_000, help="training steps per run")
    experiment.add_argument("--episodes", type=int, default=50, help="evaluation episodes per policy")
    experiment.add_argument("--parallel", type=int, default=2, help="training processes at a time")
    experiment.add_argument("--sims", type=int, default=1, help="simulators per training process")
    experiment.add_argument("--core", choices=["stock", "fast"], default="stock")
    experiment.add_argument("--backend", choices=["auto", "vit", "rules"], default="auto")
    experiment.add_argument("--n-steps", type=int, default=4096, help="PPO rollout length (Table 3: 4096)")
    experiment.add_argument("--out", type=Path, required=True)
    experiment.add_argument("--ship", type=Path, metavar="MODELS_DIR",
                            help="copy the seed-0 policies (with manifests), the table and the plot here, e.g. ros_ws/models")
    experiment.set_defaults(func=cmd_experiment)
