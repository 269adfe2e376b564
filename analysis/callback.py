"""A Hydra callback that builds the analysis report when a multirun sweep ends.

Enabled in conf/config.yaml (hydra.callbacks.report); `analysis_report=false` on the command line
skips it. A report failure is printed, never raised: the sweep's runs are already safe on disk.
"""

from __future__ import annotations

import traceback
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig


class ReportCallback(Callback):
    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        if not config.get("analysis_report", True):
            return
        from analysis.report import build_report
        from gait_sweep.run.stopping import sweep_stopping

        sweep_dir = Path(config.hydra.sweep.dir)
        if sweep_stopping(sweep_dir):
            return  # stopped: its report comes when the same command has finished it
        try:
            rep = build_report(sweep_dir)
            print(f"sweep report: {rep.files['report.html']}", flush=True)
        except Exception:  # noqa: BLE001
            print(f"sweep report failed (build it with `python -m analysis {sweep_dir}`):\n"
                  f"{traceback.format_exc()}", flush=True)
