"""`gait-sweep COMMAND [args]`: one command for the whole tool, the way git or uv are one command.

Without a command (or with `train`), the arguments are Hydra overrides and the run trains, selects and
evaluates, as `python -m gait_sweep [overrides]` always did; every other command is a module's own
command line, run as `gait-sweep <command> --help` describes. Expected failures of any command end in
one line, `error: ...`, and exit 2.
"""

from __future__ import annotations

import importlib
import os
import sys
from typing import NamedTuple


class Command(NamedTuple):
    module: str
    summary: str


COMMANDS: dict[str, Command] = {
    "train": Command("gait_sweep.__main__", "train, select and evaluate a run or a sweep (Hydra overrides; the default)"),
    "evaluate": Command("gait_sweep.run.evaluate", "evaluate a run, a sweep or an exported policy again (other commands, "
                                               "physics step, gait)"),
    "schedule": Command("gait_sweep.run.schedule", "gait changes within an episode: a pinned schedule of (time, gait, "
                                               "command), each change's success, duration and speed dip"),
    "select": Command("gait_sweep.run.selection", "re-score a run's checkpoints and choose one (selection.json)"),
    "export": Command("gait_sweep.policy.export", "a run's policy as policy.onnx, policy.json (sidecar) and policy.xml"),
    "kit": Command("gait_sweep.run.kit", "each job of a sweep kept to carry it on on another machine: unfinished "
                                     "ones with their last checkpoint, finished ones with their results"),
    "status": Command("gait_sweep.run.status", "where a sweep stands: each job finished, running, failed, "
                                           "interrupted or not started, and the time left"),
    "replay": Command("gait_sweep.policy.replay", "run an exported policy in plain MuJoCo with onnxruntime"),
    "animate": Command("gait_sweep.policy.animate", "an MP4 or GIF of a run or exported policy at any command"),
    "report": Command("analysis.__main__", "Tables 2-3, figures, animations and report.html of a sweep or reports"),
    "three-way": Command("analysis.three_way", "Tables 2-3 three ways: the paper, torque output, PD targets"),
    "action-space": Command("analysis.action_space", "CoT of the same gaits under PD targets against torques"),
    "levers": Command("analysis.levers", "a lever table: each sweep's gait rows, every seed, against the gait targets"),
    "policies": Command("analysis.policies", "one policy for all gaits against one policy per gait"),
    "curves": Command("analysis.studycurves", "training curves of study rows or any sweeps"),
    "trainlog": Command("analysis.load.trainlog", "a training metric at given iterations"),
    "study": Command("studies.study", "the learning-quality studies: rows of overrides in a queue, tabulated"),
    "convergence": Command("studies.convergence", "CoT at finer physics steps and other solver settings"),
    "budget": Command("studies.budget", "a long training's checkpoints evaluated: CoT and gait match against samples"),
    "cheapest-ramp": Command("studies.cheapest_ramp", "a speed ramp run with the cheapest gait at each speed, against "
                                                  "each gait alone"),
    "prior-probe": Command("studies.prior_probe", "how much of each gait the gait-following prior runs alone"),
    "gait-error-probe": Command("studies.gait_error_probe", "what the gait-error factor makes of a policy's own gait, "
                                                        "in each form"),
    "gate-use": Command("studies.gate_use", "which experts a mixture-of-experts policy uses for each gait"),
    "selection-check": Command("studies.selection_check", "re-score every checkpoint at full length"),
    "bench": Command("gait_sweep.tools.bench", "throughput: env and training against raw mujoco.rollout"),
    "tb-summary": Command("gait_sweep.run.tb_summary", "a finished run's config and metrics for TensorBoard's HParams"),
    "foxglove-layout": Command("gait_sweep.logs.foxglove_layout", "the Foxglove layout for the MCAP logs"),
}


def usage() -> str:
    width = max(map(len, COMMANDS))
    lines = ["usage: gait-sweep [COMMAND] [args]     (also: python -m gait_sweep [COMMAND] [args])", "",
             "Train quadruped gaits with PPO in MuJoCo and measure their Cost of Transport.", "",
             "Commands:"]
    lines += [f"  {name:<{width}}  {cmd.summary}" for name, cmd in COMMANDS.items()]
    lines += ["", "Examples:",
              "  gait-sweep gait=trot constraints=hard                  one run (Hydra overrides)",
              "  gait-sweep -m gait=canter,pace,trot constraints=soft,hard   a grid and its report",
              "  gait-sweep -m +experiment=laptop control=torque        the paper's 36-job grid, torque output",
              "  gait-sweep evaluate RUN_DIR eval.physics_timestep=0.0005",
              "  gait-sweep export RUN_DIR && gait-sweep replay RUN_DIR/export/policy.json --vx 1",
              "",
              "The config: `gait-sweep --cfg job` prints it composed, `gait-sweep train --help` lists its groups,",
              "`gait-sweep --hydra-help` Hydra's own options. Each command: `gait-sweep COMMAND --help`."]
    return "\n".join(lines)


def dispatch(argv: list[str]) -> int | None:
    """Run `argv`'s command; None when argv is a training command line (Hydra's, for the caller)."""
    if argv[:1] in (["-h"], ["--help"]):
        print(usage())
        return 0
    if not argv or argv[0] not in COMMANDS or argv[0] == "train":
        return None
    name, rest = argv[0], argv[1:]
    from gait_sweep.config import ConfigError
    from gait_sweep.run.outcome import OutcomeError

    module = importlib.import_module(COMMANDS[name].module)
    try:
        code = module.main(rest)
    except (ConfigError, OutcomeError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader left (`| head`): what it wanted was printed
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # so the exit's flush cannot fail again
        return 0
    return int(code or 0)
