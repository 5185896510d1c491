"""scripts/reinforce_tables.py: the numbers of one trial's record, known answers."""


def test_a_trial_record_gives_its_first_full_episode_tail_means_and_held_out_walks(tmp_path, load_script):
    record = tmp_path / "reinforce-ablation-condition-walks-seed-0"
    (record / "evaluation").mkdir(parents=True)
    rows = ["env_steps,episodes,episode_length,return"]
    for i in range(1, 11):  # 10 rows at 100k steps apart; the episodes reach 1000 steps at 700k
        rows.append(f"{i * 100_000},{i * 10},{1000 if i >= 7 else 100 * i},{10.0 * i}")
    (record / "metrics.csv").write_text("\n".join(rows) + "\n")
    (record / "evaluation" / "episodes.csv").write_text(
        "episode,seed,steps,fell,speed_mps,distance_m\n"
        "0,1000,1000,False,0.9,15.0\n"   # walks
        "1,1001,1000,False,0.2,3.0\n"    # stands
        "2,1002,120,True,1.0,2.0\n")     # falls
    numbers = load_script("reinforce_tables").trial_numbers(record, episode_steps=1000)
    assert numbers["first_full_episode_env_steps"] == 700_000
    assert numbers["final_return"] == 95.0 and numbers["final_steps_per_episode"] == 1000.0  # the rows at 0.9M and 1M
    assert (numbers["held_out_walks"], numbers["held_out_falls"], numbers["held_out_episodes"]) == (1, 1, 3)
    assert abs(numbers["held_out_distance_m"] - 20 / 3) < 1e-9


def test_an_ablation_row_keeps_each_seed_in_its_place_and_a_condition_not_run_says_so(load_script):
    script = load_script("reinforce_tables")
    seed_1 = {"first_full_episode_env_steps": None, "final_return": 12.4, "final_steps_per_episode": None,
              "held_out_walks": 2, "held_out_falls": 3, "held_out_distance_m": 1.25, "held_out_speed_mps": 0.5}
    text = script.markdown({"walks": [None, seed_1], "gamma_099": [None, None]}, episode_steps=500, eval_episodes=5)
    lines = text.splitlines()
    assert "first 500-step training episode" in lines[0] and "(of 5)" in lines[0]
    assert lines[2] == "| `walks` | 1 of 2 | – ; never | – ; 12 | – ; n/a | – ; 2 / 3 | – ; 1.2 | – ; 0.50 |"
    assert lines[3] == "| `gamma_099` | 0 of 2 | " + " | ".join(["not run"] * 6) + " |"
