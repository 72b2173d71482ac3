"""Bad files raise m2r.InputError with the CLI's message: str(e) is the text after "m2r: error: " on the
stderr of `m2r validate` (assemblies, scenes, worlds) for the same file; e.file and e.line name where."""
import pathlib

import pytest

import m2r
from conftest import SOURCE_DIR

BAD = sorted((SOURCE_DIR / "tests" / "data" / "bad").glob("*.yaml"))


def cli_error(m2r_cli, *args):
    r = m2r_cli(*args, check=False)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert lines and lines[0].startswith("m2r: error: "), r.stderr
    return lines[0][len("m2r: error: "):]


def raises_cli_message(m2r_cli, load, path, *cli_args):
    """load(str(path)) raises m2r.InputError whose text is the CLI's message for `m2r *cli_args`
    (default: validate path); returns the error."""
    expected = cli_error(m2r_cli, *(cli_args or ("validate", path)))
    with pytest.raises(m2r.InputError) as e:
        load(str(path))
    assert str(e.value) == expected
    return e.value


@pytest.mark.parametrize("path", BAD, ids=[p.name for p in BAD])
def test_bad_assemblies_raise_the_cli_message(path, m2r_cli):
    err = raises_cli_message(m2r_cli, m2r.load_assembly, path)
    assert isinstance(err, Exception) and not isinstance(err, ValueError)
    if err.file:
        assert str(err).startswith(err.file + ":")
    if err.line > 0:
        assert f":{err.line}:" in str(err)


def test_missing_file_and_folder(m2r_cli, tmp_path):
    for path in (tmp_path / "nothere.yaml", tmp_path):
        # kinematics: a command that reads an assembly only
        raises_cli_message(m2r_cli, m2r.load_assembly, path, "kinematics", path)


def test_bad_module_file(m2r_cli, tmp_path, source_dir):
    text = (source_dir / "modules" / "m2rbot.yaml").read_text()
    bad = tmp_path / "heavy.yaml"
    # The first frame's mass of the shipped file made negative: the loader names the file, line and value.
    assert "    mass: 0.5 " in text
    bad.write_text(text.replace("    mass: 0.5 ", "    mass: -0.5 ", 1))
    asm = tmp_path / "one.yaml"
    asm.write_text("name: one\nmodules: [m1]\n")
    err = raises_cli_message(m2r_cli, m2r.load_module, bad, "validate", asm, "--module", bad)
    assert err.file == str(bad) and err.line > 0


def test_bad_scene_and_world(m2r_cli, tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("name: s\nfloor: {size: [2, 2]}\nassemblies:\n  - assembly: {name: a, modules: [m1]}\n"
                     "    pose: {x: 5, y: 0, yaw: 0}\n")
    raises_cli_message(m2r_cli, m2r.load_scene, scene)
    world = tmp_path / "world.yaml"
    world.write_text("floor: {size: [2, 2]}\nassemblies:\n  - assembly: {name: a, modules: [m1]}\n"
                     "    pose: {x: 0, y: 0, yaw: 0}\nsimulation: {time_step: -1}\n")
    assert raises_cli_message(m2r_cli, m2r.load_world, world).line == 5


def test_bad_recording_and_plan(tmp_path):
    rec = tmp_path / "r.jsonl"
    rec.write_text('{"format":"m2r-recording","version":99}\n')
    with pytest.raises(m2r.InputError, match=str(rec)):
        m2r.read_recording(str(rec))
    plan = tmp_path / "p.json"
    plan.write_text("[1, 2]\n")
    with pytest.raises(m2r.InputError, match=str(plan)):
        m2r.load_plan(str(plan))


def test_parse_assembly_names_the_source():
    with pytest.raises(m2r.InputError) as e:
        m2r.parse_assembly("name: x\nmodules: [m1, m1]\n", "mine.yaml")
    assert str(e.value).startswith("mine.yaml:2: ")
    assert e.value.file == "mine.yaml" and e.value.line == 2
