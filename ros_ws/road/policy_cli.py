"""``road policy train`` and ``road evaluate`` (registered into the ``road`` CLI)."""

from __future__ import annotations

import shlex
import sys
from dataclasses import fields
from pathlib import Path

from msgs_json.vocabulary import CORES, EGO_ORIGINS, JUDGE_BACKENDS, SCENARIOS
from road_policy_node.reward import REWARD_MODES

DURATION_HELP = "episode length [s] before a timeout; 0: the scenario's own (intersection 13 s, roundabout 20 s)"
EGO_ORIGIN_HELP = ("intersection: the arm the ego starts on, or random per episode (south, the default, and north are "
                   "the minor road; from west or east the ego has the right of way)")
TURN_SIGNALS_HELP = ("observe every vehicle's destination direction (cos_d, sin_d): the ego's route and the others' "
                     "turn signals; the policy records it and is evaluated with it")
ACTION_HELP = ("step: one of the map's actions at every decision (default); plan: 'hold SLOWER for k decisions, then "
               "FASTER', k chosen from the episode's first observation. With plan, --total-steps, --n-steps and "
               "--checkpoint-every count plans, one per episode")
PLAN_START_HELP = ("--action plan: before PPO, replay every plan on the pool's first N seeds in this process and fit "
                   "the policy to the plans that arrive (where none does, to the best return under --reward) "
                   "(default 0: PPO from scratch; 2000 as the probe that beat always FASTER)")
PLAN_START_TARGETS_HELP = ("what the supervised start fits: arrivals (default: the plans that arrived on each seed, "
                           "whatever the reward, so ROAD and the baseline start alike) or returns (each plan's return "
                           "under the run's reward, the logits regressed on them: the start weighs crash penalties as "
                           "the reward does)")
LAMBDA_HELP = ("lambda of ROAD's crash penalty lambda * P_baseline * liability ratio (default 1; the baseline reward "
               "ignores it): above 1 a crash the ego is to blame for costs ROAD more than the baseline's penalty")
ARRIVAL_HELP = ("reward on reaching the destination, under both rewards (default 40, Table 3's): a crash forfeits it "
                "alike under ROAD and the baseline, so a smaller one lets the penalty they differ by weigh more")


def _train_args(parser) -> None:
    from road_policy_node.train import TrainConfig

    defaults = TrainConfig()
    parser.add_argument("--scenario", choices=SCENARIOS, default=defaults.scenario)
    parser.add_argument("--reward", choices=REWARD_MODES, default=defaults.reward,
                        help="road: crash penalty scaled by the judge's liability ratio; baseline: uniform")
    parser.add_argument("--lambda", dest="responsibility_weight", metavar="LAMBDA", type=float, default=defaults.responsibility_weight,
                        help=LAMBDA_HELP)
    parser.add_argument("--arrival-reward", type=float, default=defaults.arrival_reward, help=ARRIVAL_HELP)
    parser.add_argument("--total-steps", type=int, default=defaults.total_steps, help=f"(default {defaults.total_steps})")
    parser.add_argument("--seed", type=int, default=defaults.seed)
    parser.add_argument("--shared-extractor", dest="share_extractor", action="store_true",
                        help="attention: one extractor for the policy and the value head (SB3's default) instead of "
                             "one each (ROAD's default: shared, the value loss drowned the policy's features)")
    parser.add_argument("--seed-pool", type=int, default=defaults.seed_pool,
                        help="train on a fixed pool of this many simulator seeds (Table 3: 2000); 0: a fresh seed per "
                             f"episode (default {defaults.seed_pool})")
    parser.add_argument("--seed-pool-start", type=int, default=defaults.seed_pool_start,
                        help=f"first seed of the pool (Table 3: 5; default {defaults.seed_pool_start})")
    parser.add_argument("--policy-net", choices=["attention", "mlp"], default=defaults.policy_net,
                        help="attention: ego-attention over the vehicles' rows; mlp: an MLP on the flat table "
                             f"(default {defaults.policy_net})")
    parser.add_argument("--sims", type=int, default=defaults.sims, help="simulator processes feeding the learner (default 2)")
    parser.add_argument("--envs-per-sim", type=int, default=defaults.envs_per_sim, metavar="N",
                        help="environments each simulator process steps, commanded in one message per step: the "
                             f"learner steps sims x N (default {defaults.envs_per_sim}; --n-steps must divide by sims x N)")
    parser.add_argument("--backend", choices=["auto", *JUDGE_BACKENDS], default=defaults.backend,
                        help="judge backend (auto: the ViT when ros_ws/models has its checkpoint, else the rules)")
    parser.add_argument("--core", choices=CORES, default=defaults.core,
                        help=f"simulation core (default {defaults.core}); may change when a run resumes, the cores are equivalent")
    parser.add_argument("--n-steps", type=int, default=defaults.n_steps, help="rollout length per update, all simulators (Table 3: 4096)")
    parser.add_argument("--learning-rate", type=float, default=defaults.learning_rate)
    parser.add_argument("--ent-coef", type=float, default=defaults.ent_coef,
                        help=f"entropy bonus in PPO's loss (default {defaults.ent_coef})")
    parser.add_argument("--checkpoint-every", type=int, default=defaults.checkpoint_every)
    parser.add_argument("--duration", type=float, default=defaults.duration, help=DURATION_HELP)
    parser.add_argument("--ego-origin", choices=EGO_ORIGINS, default=defaults.ego_origin, help=EGO_ORIGIN_HELP)
    parser.add_argument("--turn-signals", action="store_true", help=TURN_SIGNALS_HELP)
    parser.add_argument("--action", choices=["step", "plan"], default=defaults.action, help=ACTION_HELP)
    parser.add_argument("--max-hold", type=int, default=defaults.max_hold,
                        help=f"--action plan: the longest hold, plans k = 0..MAX_HOLD (default {defaults.max_hold})")
    parser.add_argument("--plan-start-seeds", type=int, default=defaults.plan_start_seeds, help=PLAN_START_HELP)
    parser.add_argument("--plan-start-targets", choices=["arrivals", "returns"], default=defaults.plan_start_targets,
                        help=PLAN_START_TARGETS_HELP)
    parser.add_argument("--kg-uri", default=defaults.kg_uri,
                        help="rule backend's KG: '' embedded FalkorDB (default), bolt://..., or memory")
    parser.add_argument("--out", type=Path, required=True, help="run directory (re-use it to resume)")


def cmd_train(args) -> int:
    from road.training_graph import open_graph_env
    from road_policy_node.train import TrainConfig, train

    names = {f.name for f in fields(TrainConfig)}
    config = TrainConfig(**{k: v for k, v in vars(args).items() if k in names})
    command = "road " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    path = train(config, args.out, open_graph_env, command=command)
    print(f"policy written to {path}")
    return 0


def _labelled_run(text: str) -> tuple[str, Path]:
    import argparse

    label, sep, run = text.partition("=")
    if not sep or not label or not run:
        raise argparse.ArgumentTypeError(f"expected LABEL=RUN_DIR, got {text!r}")
    return label, Path(run)


def cmd_curves(args) -> int:
    from road_policy_node.curves import plot_learning_curves

    runs = dict(args.run)
    missing = [str(run) for run in runs.values() if not (run / "episodes.csv").is_file()]
    if missing:
        print(f"road policy curves: no episodes.csv in {', '.join(missing)} (a road policy train --out directory)",
              file=sys.stderr)
        return 2
    path = plot_learning_curves(runs, args.out, args.title or "learning curves", window=args.window)
    print(f"learning curves written to {path}")
    return 0


def cmd_behaviour(args) -> int:
    from road_policy_node.behaviour import write_report

    for path in write_report(dict(args.policy), args.scenario, args.episodes, args.seed, args.out, core=args.core,
                             strip_at=args.strip_seed, duration=args.duration, ego_origin=args.ego_origin):
        print(f"written {path}")
    return 0


def cmd_hindsight(args) -> int:
    from road_policy_node.hindsight import write_report

    for path in write_report(args.scenario, args.episodes, args.seed, args.out, core=args.core,
                             duration=args.duration, max_hold=args.max_hold, ego_origin=args.ego_origin):
        print(f"written {path}")
    return 0


def cmd_evaluate(args) -> int:
    from road.evaluate import evaluate, print_result

    result = evaluate(args.policy, args.scenario, args.episodes, seed=args.seed, sims=args.sims,
                      backend=args.backend, core=args.core, progress=not args.json, kg_uri=args.kg_uri,
                      duration=args.duration, ego_origin=args.ego_origin)
    print_result(result, args.json)
    if args.output:
        from road_runtime import atomic

        atomic.write_json(Path(args.output), result.as_dict())
    return 0


def cmd_experiment(args) -> int:
    from road.experiment import ExperimentConfig, run_experiment

    names = {f.name for f in fields(ExperimentConfig)}
    config = ExperimentConfig(**{k: v for k, v in vars(args).items() if k in names})
    table = run_experiment(config, args.out)
    print(table.read_text())
    print(f"table: {table}  csv: {table.with_suffix('.csv')}  plot: {table.parent / 'convergence.png'}")
    if args.ship:
        from road.experiment import ship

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
    curves = verbs.add_parser("curves", help="success and crash rate along training, several runs on one figure",
                              description="Reads each run directory's episodes.csv (written by road policy train, "
                                          "also while it runs) and plots rolling success and crash rates against "
                                          "training steps, e.g. --run mlp=runs/a --run attention=runs/b.")
    curves.add_argument("--run", type=_labelled_run, action="append", required=True, metavar="LABEL=RUN_DIR",
                        help="a labelled run directory (repeat for each run)")
    curves.add_argument("--out", type=Path, required=True, help="PNG file to write")
    curves.add_argument("--window", type=int, default=100, help="episodes per rolling window (default 100)")
    curves.add_argument("--title", default="", help="figure title")
    curves.set_defaults(func=cmd_curves)
    behaviour = verbs.add_parser(
        "behaviour", help="yield / proceed rates at conflict points, time to enter, key-frame strips",
        description="Runs each policy in-process on the same simulator seeds and finds every encounter: the ego "
                    "and a vehicle whose routes meet, both near the point at once. The law (kg/right_of_way.py: "
                    "R52.i1, i3, i4 at the intersection, R51.i2 at the roundabout) says who may go first; the "
                    "tracks say who did. Writes OUT/behaviour_<scenario>.{md,json,png} and a key-frame strip of one "
                    "seed, one row per policy (the first seed where they differ, or --strip-seed).")
    behaviour.add_argument("--policy", type=_labelled_run, action="append", required=True, metavar="LABEL=POLICY_PT",
                           help="a labelled policy file, or a scripted reference such as always-faster=scripted:aggressive "
                                "(repeat: e.g. road=... baseline=...)")
    behaviour.add_argument("--scenario", choices=["intersection", "roundabout"], required=True)
    behaviour.add_argument("--episodes", type=int, default=100, help="episodes per policy (default 100)")
    behaviour.add_argument("--seed", type=int, default=5000,
                           help="first simulator seed; episode k uses seed+k (default 5000: outside road experiment's training "
                                "pool, seeds 5-2004)")
    behaviour.add_argument("--core", choices=CORES, default="fast")
    behaviour.add_argument("--duration", type=float, default=0.0, help=DURATION_HELP)
    behaviour.add_argument("--ego-origin", choices=EGO_ORIGINS, default="south", help=EGO_ORIGIN_HELP)
    behaviour.add_argument("--strip-seed", type=int, default=None, help="seed of the key-frame strip")
    behaviour.add_argument("--out", type=Path, required=True, help="directory to write into")
    behaviour.set_defaults(func=cmd_behaviour)
    hindsight = verbs.add_parser(
        "hindsight", help="share of seeds that some wait-then-go plan solves: what timing alone allows",
        description="Replays each simulator seed under open-loop plans (FASTER at every decision, then hold SLOWER or "
                    "IDLE for 1..MAX_HOLD decisions and FASTER after) until one arrives, and writes "
                    "OUT/hindsight_<scenario>.{md,json}: how often never waiting arrives, and how often some plan "
                    "does. A reference for a trained policy's success rate.")
    hindsight.add_argument("--scenario", choices=["intersection", "roundabout"], required=True)
    hindsight.add_argument("--episodes", type=int, default=100, help="seeds to probe (default 100)")
    hindsight.add_argument("--seed", type=int, default=5000, help="first seed (default 5000, as road policy behaviour)")
    hindsight.add_argument("--max-hold", type=int, default=6, help="longest hold tried, in decisions (default 6)")
    hindsight.add_argument("--duration", type=float, default=0.0,
                           help=DURATION_HELP)
    hindsight.add_argument("--ego-origin", choices=EGO_ORIGINS, default="south", help=EGO_ORIGIN_HELP)
    hindsight.add_argument("--core", choices=CORES, default="fast")
    hindsight.add_argument("--out", type=Path, required=True, help="directory to write into")
    hindsight.set_defaults(func=cmd_hindsight)

    evaluate = subparsers.add_parser("evaluate", help="Table 6 columns (CR TO SU, PR SH SE) for a policy",
                                     description="Runs EPISODES episodes through sim + judge nodes and prints crash, "
                                                 "timeout and success rates, and the judge's responsibility split of crashes.")
    evaluate.add_argument("--policy", required=True, help="policy.pt file, or scripted:<aggressive|cautious|random|idle|mixed>")
    evaluate.add_argument("--scenario", choices=SCENARIOS, required=True)
    evaluate.add_argument("--episodes", type=int, default=100)
    evaluate.add_argument("--seed", type=int, default=1000, help="simulator seeds (use ones never trained on)")
    evaluate.add_argument("--sims", type=int, default=2)
    evaluate.add_argument("--backend", choices=["auto", *JUDGE_BACKENDS], default="auto")
    evaluate.add_argument("--core", choices=CORES, default="stock")
    evaluate.add_argument("--kg-uri", default="", help="rule backend's KG: '' embedded FalkorDB, bolt://..., or memory")
    evaluate.add_argument("--duration", type=float, default=0.0,
                          help="episode length [s] before a timeout (default: the one the policy file was trained "
                               "with; 0 there: the scenario's own, intersection 13 s, roundabout 20 s)")
    evaluate.add_argument("--ego-origin", choices=EGO_ORIGINS, default=None,
                          help="intersection: the ego's arm (default: the one the policy file was trained with; "
                               "south for files from before the setting)")
    evaluate.add_argument("--json", action="store_true", help="print the result as JSON")
    evaluate.add_argument("--output", help="also write the result as JSON to this file")
    evaluate.set_defaults(func=cmd_evaluate)

    experiment = subparsers.add_parser("experiment", help="ours vs baseline over K seeds: train, evaluate, table, plot",
                                       description="Trains the ROAD and the baseline reward for --seeds seeds each "
                                                   "(--parallel processes at a time, resumable) on a fixed pool of training "
                                                   "scenarios, in rounds until each run's success rate has settled (it moved "
                                                   "by at most 2 points over the last 20% of training) or --max-steps; "
                                                   "evaluates every policy on seeds outside the pool, and writes "
                                                   "OUT/table.md, OUT/table.csv (mean and 95% interval over seeds, Welch's "
                                                   "p per column) and OUT/convergence.png. Defaults are the paper's Table 3.")
    from road.experiment import ExperimentConfig

    paper = ExperimentConfig()
    experiment.add_argument("--scenario", choices=SCENARIOS, required=True)
    experiment.add_argument("--seeds", type=int, default=paper.seeds, help=f"training seeds per reward (default {paper.seeds})")
    experiment.add_argument("--steps", type=int, default=paper.steps,
                            help=f"first training budget per run (default {paper.steps})")
    experiment.add_argument("--max-steps", type=int, default=paper.max_steps,
                            help=f"most steps a run gets while its success rate has not settled (default {paper.max_steps})")
    experiment.add_argument("--step-increment", type=int, default=paper.step_increment,
                            help=f"steps added to an unconverged run per round (default {paper.step_increment})")
    experiment.add_argument("--episodes", type=int, default=paper.episodes, help=f"evaluation episodes per policy (default {paper.episodes})")
    experiment.add_argument("--parallel", type=int, default=paper.parallel, help="training processes at a time")
    experiment.add_argument("--sims", type=int, default=paper.sims, help="simulators per training process")
    experiment.add_argument("--envs-per-sim", type=int, default=paper.envs_per_sim, metavar="N",
                            help="environments each training simulator steps, commanded in one message per step "
                                 f"(default {paper.envs_per_sim}; 4 trained about 1.5x faster than 1 in road bench train)")
    experiment.add_argument("--core", choices=CORES, default=paper.core,
                            help=f"simulation core (default {paper.core}); a rerun may change it, its runs resume on the new one")
    experiment.add_argument("--backend", choices=["auto", *JUDGE_BACKENDS], default=paper.backend,
                            help="judge in training and evaluation (the paper: vit; auto = vit when shipped)")
    experiment.add_argument("--n-steps", type=int, default=paper.n_steps, help=f"PPO rollout length (Table 3: {paper.n_steps})")
    experiment.add_argument("--seed-pool", type=int, default=paper.seed_pool,
                            help=f"training scenarios (Table 3: {paper.seed_pool} seeds from {paper.seed_pool_start})")
    experiment.add_argument("--seed-pool-start", type=int, default=paper.seed_pool_start)
    experiment.add_argument("--policy-net", choices=["attention", "mlp"], default=paper.policy_net)
    experiment.add_argument("--shared-extractor", dest="share_extractor", action="store_true",
                            help="attention: one extractor for the policy and the value head (SB3's default)")
    experiment.add_argument("--duration", type=float, default=paper.duration,
                            help=DURATION_HELP + "; an ablation: Table 3 has none")
    experiment.add_argument("--lambda", dest="responsibility_weight", metavar="LAMBDA", type=float, default=paper.responsibility_weight,
                            help=LAMBDA_HELP + "; an ablation: the paper's is 1")
    experiment.add_argument("--arrival-reward", type=float, default=paper.arrival_reward,
                            help=ARRIVAL_HELP + "; an ablation: the paper's is 40")
    experiment.add_argument("--ego-origin", choices=EGO_ORIGINS, default=paper.ego_origin,
                            help=EGO_ORIGIN_HELP + " in training and evaluation; an ablation: the paper's ego is on the minor road")
    experiment.add_argument("--turn-signals", action="store_true", help=TURN_SIGNALS_HELP + " (an ablation)")
    experiment.add_argument("--action", choices=["step", "plan"], default=paper.action,
                            help=ACTION_HELP + "; --steps, --max-steps and --step-increment too")
    experiment.add_argument("--max-hold", type=int, default=paper.max_hold, help="--action plan: the longest hold")
    experiment.add_argument("--plan-start-seeds", type=int, default=paper.plan_start_seeds, help=PLAN_START_HELP)
    experiment.add_argument("--plan-start-targets", choices=["arrivals", "returns"], default=paper.plan_start_targets,
                            help=PLAN_START_TARGETS_HELP)
    experiment.add_argument("--eval-seed", type=int, default=paper.eval_seed, help="base seed of the evaluation episodes")
    experiment.add_argument("--validation-seed", type=int, default=paper.validation_seed,
                            help="base seed of the validation episodes that choose the shipped seed")
    experiment.add_argument("--out", type=Path, required=True)
    experiment.add_argument("--ship", type=Path, metavar="MODELS_DIR",
                            help="copy each reward's best seed by validation (with manifests), the table and the plot here, e.g. ros_ws/models")
    experiment.set_defaults(func=cmd_experiment)
