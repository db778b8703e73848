"""Tier 3: every scene script in yade_scripts/ runs a few steps under `yade -n -x`, found
automatically (a new script is tested without editing this file)."""
import os
import pathlib
import subprocess

import pytest

SCRIPTS = sorted((pathlib.Path(__file__).parent.parent / "yade_scripts").glob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_scene_script_runs_a_few_steps(script, tmp_path):
    env = dict(os.environ, DEBRISFLOW_MAX_STEPS="20", YADE_BATCH="")
    proc = subprocess.run(["yade", "-n", "-x", str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert list(tmp_path.glob("*.h5")), "the scene wrote no HDF5 file"


def test_unknown_table_column_is_rejected(tmp_path):
    script = SCRIPTS[0]
    table = tmp_path / "bad.table"
    table.write_text("description no_such_column\nrow1 1\n")
    env = dict(os.environ, DEBRISFLOW_MAX_STEPS="1", YADE_BATCH=f"{table}:2")
    proc = subprocess.run(["yade", "-n", "-x", str(script)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode != 0
    assert "no_such_column" in proc.stdout + proc.stderr


def test_the_readme_console_example_prints_what_the_readme_says(tmp_path):
    """The README's "A scene in the console" session, run line by line: each expression's
    value is the line the README shows after it."""
    readme = (pathlib.Path(__file__).parent.parent / "README.md").read_text()
    block = readme.split("## A scene in the console", 1)[1].split("\n\n", 2)[1].splitlines()
    program, checks = ["from yade import O"], []
    for k, line in enumerate(block):
        if line.strip().startswith(">>> "):
            code = line.strip()[4:].split("  #")[0]
            shown = block[k + 1].strip() if k + 1 < len(block) else ""
            if shown and not shown.startswith(">>>"):
                checks.append(code)
                program.append(f"print(repr({code}) == {shown!r} or repr({code}))")
            else:
                program.append(code)
    assert checks, "no example output found in the README"
    proc = subprocess.run(["/usr/bin/python3", "-c", "\n".join(program)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip().splitlines()[-len(checks):] == ["True"] * len(checks), proc.stdout
