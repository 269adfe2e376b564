"""The gait-error probe: contact sets sorted against the tracker's, and a committed policy's own gait
judged under both forms of the gait-error factor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from studies.gait_error_probe import CLASSES, contact_classes, main
from tests.test_rewards import signals

POLICY = Path(__file__).resolve().parents[1] / "docs/results/convergence/policies/trot_100hz_s1"


def test_a_contact_set_is_sorted_against_the_desired_set_its_overlap_and_its_flight():
    lf_rh, rf_lh = [True, False, False, True], [False, True, True, False]
    contact = np.array([lf_rh, [True] * 4, [False] * 4, [True, True, False, True]])
    s = signals(4, contact=contact, gait_desired=np.array([lf_rh] * 4), gait_next=np.array([rf_lh] * 4))
    assert [CLASSES[i] for i in contact_classes(s)] == ["on_set", "overlap", "flight", "other"]


def test_the_probe_runs_a_committed_trot_and_the_tolerant_form_never_pays_less(tmp_path, capsys):
    assert main([str(POLICY), "--duration", "0.4", "--out", str(tmp_path)]) == 0
    table = pd.read_csv(tmp_path / "gait_error_probe.csv")
    assert table["vx"].tolist() == [1.0, 2.0, 3.0] and set(table["policy"]) == {"policies/trot_100hz_s1"}
    assert table[list(CLASSES)].sum(axis=1).to_numpy() == pytest.approx(1.0)
    assert (table["factor_transition"] >= table["factor_set"] - 1e-12).all()
    assert (table["factor_set"] <= 1.0).all() and (table["factor_set"] >= np.exp(-4.0)).all()
    assert table["steps"].tolist() == [5 * 20] * 3  # 5 episodes of 20 policy steps, none ended
    assert "| policies/trot_100hz_s1 | trot | 1.0 |" in (tmp_path / "gait_error_probe.md").read_text()


def test_the_probe_names_a_folder_without_a_policy(tmp_path, capsys):
    from gait_sweep.cli import dispatch

    assert dispatch(["gait-error-probe", str(tmp_path)]) == 2
    assert capsys.readouterr().err.strip() == (f"error: {tmp_path}: no exported policy (a policy.json, its folder, "
                                               f"or a folder of them)")
