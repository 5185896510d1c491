"""scripts/rebuild_results.py: generated tables in RESULTS.md come from their commands, and RESULTS.md's are current."""

import subprocess
import sys
from pathlib import Path

import pytest

from planargait.errors import InputError

SCRIPT = Path(__file__).resolve().parents[2] / "scripts" / "rebuild_results.py"


TEXT = """# Results
<!-- table: scripts/results_table.py --method="a b" results/records/x -->
| stale |
<!-- end table -->
prose
<!-- figure: scripts/reinforce_curves.py --out docs/f "l=r" -->
"""


def test_a_table_block_gets_its_commands_output_and_a_figure_is_drawn_only_when_asked(load_script):
    script = load_script("rebuild_results")
    calls = []

    def run(command):
        calls.append([Path(command[0]).name, *command[1:]])
        return "| fresh |\n| row |\n"

    new, changed = script.rebuild(TEXT, run, draw_figures=False)
    assert new == TEXT.replace("| stale |", "| fresh |\n| row |")
    assert [b.line for b in changed] == [2]
    assert calls == [["results_table.py", "--method=a b", "results/records/x"]]
    again, changed = script.rebuild(new, run, draw_figures=True)
    assert again == new and changed == []
    assert calls[-1] == ["reinforce_curves.py", "--out", "docs/f", "l=r"]


@pytest.mark.parametrize("text, problem", [
    ("<!-- table: scripts/results_table.py x -->\n| t |\n", "no '<!-- end table -->'"),
    # an end marker missing: pairing the table with the next one's end would delete the prose between
    ("<!-- table: scripts/results_table.py x -->\nprose\n<!-- table: scripts/results_table.py y -->\n"
     "<!-- end table -->\n", "line 1: a table with no '<!-- end table -->'"),
    ("<!-- table: rm -rf / -->\n<!-- end table -->\n", "not a script under scripts/"),
    ("<!-- table: ../outside.py -->\n<!-- end table -->\n", "not a script under scripts/"),
    ('<!-- table: scripts/results_table.py "open -->\n<!-- end table -->\n', "does not parse"),
])
def test_a_bad_marker_is_one_clear_error_and_runs_nothing(load_script, text, problem):
    ran = []
    with pytest.raises(InputError, match=problem):
        load_script("rebuild_results").rebuild(text, ran.append, draw_figures=True)
    assert ran == []


def test_a_script_that_breaks_is_one_line_naming_the_marker(load_script, tmp_path):
    script = load_script("rebuild_results")
    broken = script.REPO / "scripts" / "records_table.py"
    text = f"intro\n<!-- table: scripts/{broken.name} \"x=no-such-record-test\" -->\n<!-- end table -->\n"
    with pytest.raises(InputError, match=r"line 2: records_table.py failed \(.*no evaluation/gait.json"):
        script.rebuild(text, script.run_script, draw_figures=False)


def test_results_md_tables_are_what_the_committed_records_give():
    done = subprocess.run([sys.executable, str(SCRIPT), "--check"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
