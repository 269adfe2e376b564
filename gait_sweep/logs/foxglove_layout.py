"""The Foxglove layout for a gait_sweep log (docs/foxglove/layout.json), built from the log's own
topic and field names so the two cannot drift apart:

- a 3D panel following env <k>'s base: the robot, the floor, ground reaction and velocity arrows;
- plots of forward speed against the command, the 12 joint torques, and the energy of eq. 23;
- the feet's contact states beside the gait tracker's desired set.

    gait-sweep foxglove-layout [--env K] [--out docs/foxglove/layout.json]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from gait_sweep.config import LEGS, joint_names
from gait_sweep.mdp.energy import ENERGY_DEFINITIONS

JOINTS = joint_names()
PALETTE = ["#4e98e2", "#f5774d", "#f7df71", "#5cd6a9", "#9e6ee6", "#e3629b"]


def _series(path: str, label: str, k: int) -> dict:
    return {"value": path, "enabled": True, "label": label, "color": PALETTE[k % len(PALETTE)],
            "timestampMethod": "receiveTime"}


def message_paths(layout: dict) -> list[str]:
    """Every message path a layout's plots and state panels read (tests check them against a log)."""
    return [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]


def build_layout(env: int = 0) -> dict:
    step, frame = f"/env{env}/step", f"env{env}/base"
    panels = {
        "3D!robot": {
            "followTf": frame, "followMode": "follow-position",
            "cameraState": {"distance": 3.0, "perspective": True, "phi": 65, "thetaOffset": 45,
                            "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
                            "fovy": 45, "near": 0.01, "far": 200},
            # 13 link frames per env: no frame labels, small axes, so the robot's shapes are what one sees
            "scene": {"transforms": {"showLabel": False, "axisScale": 0.3}}, "transforms": {}, "layers": {},
            "publish": {},
            "topics": {t: {"visible": True} for t in ("/floor", f"/env{env}/robot", f"/env{env}/arrows")},
            "foxglovePanelTitle": f"env{env}: robot, ground reaction (orange), command (green) and velocity (blue)",
        },
        "Plot!speed": {
            "paths": [_series(f"{step}.base.lin_vel[0]", "forward speed (m/s)", 0),
                      _series(f"{step}.command[0]", "command vx (m/s)", 1)],
            "showLegend": True, "foxglovePanelTitle": "forward speed against the command",
        },
        "Plot!torque": {
            "paths": [_series(f"{step}.joints.torque[{j}]", name, j) for j, name in enumerate(JOINTS)],
            "showLegend": True, "foxglovePanelTitle": "joint torques (N m)",
        },
        "Plot!energy": {
            "paths": [_series(f"{step}.energy.{e}", e, k) for k, e in enumerate(ENERGY_DEFINITIONS)],
            "showLegend": True, "foxglovePanelTitle": "energy since the episode began (J, eq. 23)",
        },
        "StateTransitions!contact": {
            "paths": [_series(f"{step}.feet.contact[{k}]", f"{leg} contact", k) for k, leg in enumerate(LEGS)]
            + [_series(f"{step}.desired_contact[{k}]", f"{leg} desired", k) for k, leg in enumerate(LEGS)],
            "isSynced": True, "foxglovePanelTitle": "feet in contact against the gait's desired set",
        },
    }
    plots = {"direction": "column", "splitPercentage": 33,
             "first": "Plot!speed",
             "second": {"direction": "column", "splitPercentage": 50, "first": "Plot!torque", "second": "Plot!energy"}}
    return {
        "configById": panels, "globalVariables": {}, "userNodes": {}, "playbackConfig": {"speed": 1.0},
        "layout": {"direction": "row", "splitPercentage": 55,
                   "first": {"direction": "column", "splitPercentage": 70, "first": "3D!robot",
                             "second": "StateTransitions!contact"},
                   "second": plots},
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="gait-sweep foxglove-layout", description=__doc__.split("\n")[0])
    ap.add_argument("--env", type=int, default=0, help="the logged env to follow")
    ap.add_argument("--out", type=Path, default=None, help="file to write (default: stdout)")
    args = ap.parse_args(argv)
    text = json.dumps(build_layout(args.env), indent=2) + "\n"
    if args.out is None:
        print(text, end="")
    else:
        args.out.write_text(text)


if __name__ == "__main__":
    main()
