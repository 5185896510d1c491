"""scripts/records_table.py: the training milestones of a record."""

import numpy as np


def test_milestones_name_the_gate_the_first_full_episode_and_the_kept_start(load_script):
    script = load_script("records_table")
    metrics = {"env_steps": np.array([250_000.0, 300_000.0]), "episode_length": np.array([400.0, 1000.0]),
               "ramp_start_step": np.array([-1.0, 280_000.0])}
    assert script._milestones(metrics) == "0.28M / 0.30M"
    metrics["starts"] = {"kept": 1, "start_steps": 350_000,
                         "starts": [{"distance_m": 0.81}, {"distance_m": 6.94}]}
    assert script._milestones(metrics) == "start 1 kept (0.8, 6.9 m at 0.35M), 0.28M / 0.30M"
    metrics["starts"] = {"kept": 2, "start_steps": 800_000, "start_speed_mps": 0.72,
                         "starts": [{"distance_m": 3.0, "speed_mps": 0.504}, {"distance_m": 9.0, "speed_mps": 0.67},
                                    {"distance_m": None, "speed_mps": None}]}
    assert script._milestones(metrics) == "start 2 kept (0.50, 0.67, n/a m/s at 0.80M), 0.28M / 0.30M"
    metrics["starts"]["starts"][1]["waveform_rms_deg"] = 31.02
    metrics["starts"]["starts"].append({"distance_m": 9.0, "speed_mps": 1.08, "waveform_rms_deg": 11.8})
    metrics["starts"]["kept"] = 3
    assert script._milestones(metrics) == ("start 3 kept (0.50, 0.67, n/a, 1.08 m/s; worst waveform RMS 31, 12 deg "
                                           "at 0.80M), 0.28M / 0.30M")


def test_a_run_with_shorter_training_episodes_counts_its_own_limit(load_script):
    script = load_script("records_table")
    metrics = {"env_steps": np.array([10_000.0, 20_000.0]), "episode_length": np.array([120.0, 250.0]),
               "ramp_start_step": np.array([-1.0, -1.0])}
    assert script._milestones(metrics) == "shut / never"
    metrics["train_episode_steps"] = 250
    assert script._milestones(metrics) == "shut / 0.02M (at its 250-step limit)"
