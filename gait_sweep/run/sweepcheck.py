"""Check every job of a multirun before the first one starts (a Hydra callback, conf/config.yaml's
hydra.callbacks.validate): a bad value in any job of the sweep (`seed=-1,0`, `train.num_envs=0,1024`)
stops the sweep with the job and field named, before anything is trained, instead of failing that
job after the earlier ones ran.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path
from typing import Any

from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from gait_sweep.run.progress import announce_sweep
from gait_sweep.run.resources import expect_worker_replacement
from gait_sweep.run.stopping import STOP_MARKER, stop_sweep_on_signal


def sweep_overrides(task: list[str], params: dict | None = None) -> list[list[str]]:
    """Every job's overrides of a sweep: the command line's `task` overrides and hydra.sweeper.params
    (a command-line value wins over the param of the same key), sweeps expanded: one list per job,
    each value written as Hydra's sweeper passes it to the job (`3e-4` as 0.0003, `false` as False),
    so that a job's recorded overrides.yaml and directory name read the same."""
    items = [f"{k}={v}" for k, v in (params or {}).items()] + [str(t) for t in task]
    axes: dict[str, list[str]] = {}
    for o in OverridesParser.create().parse_overrides(items):
        if o.is_sweep_override():
            values = list(o.sweep_string_iterator())
        elif "=" in o.input_line:
            values = [o.get_value_element_as_str()]
        else:
            values = [None]  # a deletion, e.g. ~key
        axes[o.get_key_element()] = values
    jobs = []
    for combo in itertools.product(*axes.values()):
        jobs.append([k if v is None else f"{k}={v}" for k, v in zip(axes, combo)])
    return jobs


class ValidateSweep(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        from hydra import compose
        from omegaconf import open_dict

        from gait_sweep.config import ConfigError, validate
        from gait_sweep.run.resources import check_device

        hydra_cfg = config.hydra
        jobs = sweep_overrides(list(hydra_cfg.overrides.task), dict(hydra_cfg.sweeper.get("params") or {}))
        for overrides in jobs:
            try:
                cfg = compose(config_name=hydra_cfg.job.config_name, overrides=overrides)
                with open_dict(cfg):
                    cfg.pop("hydra", None)
                check_device(validate(cfg))
            except ConfigError as exc:
                print(f"config error in sweep job {' '.join(overrides)}: {exc}\n(no job of the sweep was started)",
                      file=sys.stderr, flush=True)
                sys.exit(2)
        # the jobs inherit this: submitit's local ones, which start together, take their share of the
        # CPUs, and every job's progress line counts against it
        announce_sweep(len(jobs), Path(hydra_cfg.sweep.dir), [str(t) for t in hydra_cfg.overrides.task])
        (Path(hydra_cfg.sweep.dir) / STOP_MARKER).unlink(missing_ok=True)  # a stop whose sweep was then killed
        launcher = hydra_cfg.launcher
        if "JoblibLauncher" in str(launcher.get("_target_", "")) and launcher.get("n_jobs") != 1:
            stop_sweep_on_signal(Path(hydra_cfg.sweep.dir))  # one job at a time runs here: its own handler
            expect_worker_replacement()
