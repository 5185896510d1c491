"""The scripts under scripts/ report bad input as the command line does: one line, exit 2, nothing written."""

import runpy
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"


@pytest.mark.parametrize("script, args, message", [
    ("record_run.py", ["{missing}", "no-such-record-test"], "no such policy file or run folder"),
    ("pipeline_curves.py", ["--out", "{tmp}/curves", "label=no-such-record-test"], "no record no-such-record-test"),
    ("records_table.py", ["label=no-such-record-test"], "no evaluation/gait.json"),
    ("records_table.py", ["no-label"], "is not LABEL=RECORD"),
    ("records_table.py", ["--waveforms", "middle", "label=ppo-humanlike-pd3-fast-s1"], "give a leg, left or right"),
    ("reinforce_tables.py", ["walkers", "label=no-such-record-test"], "give LABEL=RECORD"),
    ("rebuild_results.py", ["{missing}"], "no such file"),
    ("validate_checkpoints.py", ["{missing}"], "no checkpoints"),
    ("validate_checkpoints.py", ["{missing}", "--seed", "995", "--episodes", "10"], "reaches the held-out seeds"),
    ("validate_checkpoints.py", ["{missing}", "--targets", "fast"], "no such set of targets"),
    ("validate_checkpoints.py", ["{missing}", "--every", "0"], "give a whole number of 1 or more"),
    ("start_gate.py", ["{missing}", "ckpt_000000000100.safetensors"], "no such checkpoint"),
    ("start_gate.py", ["{missing}", "policy.safetensors"], "no such checkpoint"),
    ("start_gate.py", ["{missing}", "ckpt_000000000100.safetensors", "--seed", "1000"], "reaches the held-out seeds"),
    ("swing_timing.py", ["--match", "("], "is not a regular expression"),
    ("swing_timing.py", ["--match", "no-such-record-test"], "walkers match"),
    ("select_checkpoint.py", ["{missing}", "{missing}/ckpt.safetensors", "{tmp}/out"], "cannot be read"),
])
def test_a_script_given_a_missing_input_says_so_in_one_line(tmp_path, script, args, message, capsys, monkeypatch):
    args = [a.format(missing=tmp_path / "missing", tmp=tmp_path) for a in args]
    if script == "record_run.py":  # one script as a user meets it, the others run in-process as __main__
        result = subprocess.run([sys.executable, str(SCRIPTS / script), *args], capture_output=True, text=True)
        code, stderr = result.returncode, result.stderr
    else:
        monkeypatch.setattr(sys, "argv", [str(SCRIPTS / script), *args])
        with pytest.raises(SystemExit) as stopped:
            runpy.run_path(str(SCRIPTS / script), run_name="__main__")
        code, stderr = stopped.value.code, capsys.readouterr().err
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in stderr
    assert not (SCRIPTS.parent / "results" / "records" / "no-such-record-test").exists()
    assert list(tmp_path.iterdir()) == []
