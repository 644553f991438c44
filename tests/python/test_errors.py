"""Errors as Python exceptions: every bad input of the command line's tests
(tests/cli/test_bad_input.sh) fed through Python raises ConfigError or FileError with
the very message the command line prints, and nothing crashes the interpreter."""

import re
import shlex

import pytest

import polydem
from conftest import SHORT, SOURCE_DIR, set_arguments

BAD_INPUT = SOURCE_DIR / "tests" / "cli" / "test_bad_input.sh"


def bad_input_script():
    return BAD_INPUT.read_text()


def job_files():
    """The configuration files the script writes: name -> text."""
    return dict(re.findall(r"cat >(jobs/\S+) <<'EOF'\n(.*?)^EOF$", bad_input_script(), re.S | re.M))


def bad_commands():
    """The `run` and `resume` command lines the script expects to be refused, with
    "${SHORT[@]}" spelled out; those that need an earlier run or are about the
    command line's own options (--threads -3) are left out."""
    short = "--preset tiny " + " ".join(shlex.quote(a) for a in set_arguments(SHORT))
    commands = []
    for line in re.findall(r"^  -- ((?:run|resume) .*)$", bad_input_script(), re.M):
        line = line.replace('"${SHORT[@]}"', short)
        if "--threads -3" in line or "runs/existing" in line or "runs/foreign" in line:
            continue
        commands.append(shlex.split(line))
    return commands


def python_call(args):
    """The same request through the module."""
    command, rest = args[0], args[1:]
    options = {"set": [], "threads": 1, "progress": False}
    positional = []
    i = 0
    while i < len(rest):
        if rest[i] == "--set":
            options["set"].append(rest[i + 1])
            i += 2
        elif rest[i] in ("--out", "--preset", "--threads"):
            options[rest[i][2:]] = rest[i + 1]
            i += 2
        elif rest[i] == "--force":
            options["force"] = True
            i += 1
        else:
            positional.append(rest[i])
            i += 1
    if command == "resume":
        return lambda: polydem.resume(positional[0], set=options["set"], progress=False)
    preset = options.pop("preset", None)
    if positional:
        return lambda: polydem.run(positional[0], preset=preset, **options)
    return lambda: polydem.run(preset, **options)


@pytest.fixture()
def jobs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "jobs").mkdir()
    (tmp_path / "runs" / "empty").mkdir(parents=True)
    for name, text in job_files().items():
        (tmp_path / name).write_text(text)
    return tmp_path


def test_the_script_still_has_its_cases():
    assert len(job_files()) >= 8
    assert len(bad_commands()) >= 20


@pytest.mark.parametrize("args", bad_commands(), ids=lambda a: " ".join(a)[:80])
def test_bad_input_raises_the_command_lines_message(args, jobs, cli):
    refused = cli(*args, check=False, cwd=jobs)
    assert refused.returncode == 2, refused.stderr
    with pytest.raises(polydem.Error) as raised:
        python_call(args)()
    assert isinstance(raised.value, (polydem.ConfigError, polydem.FileError))
    assert refused.stderr == f"polydem: error: {raised.value}\n"
    assert not (jobs / "runs" / "a").exists()


def test_config_error_is_a_value_error_with_file_line_and_suggestion(jobs):
    with pytest.raises(ValueError) as raised:
        polydem.run("jobs/unknown_key.toml", out="runs/a")
    assert isinstance(raised.value, polydem.ConfigError)
    message = str(raised.value)
    assert "jobs/unknown_key.toml:6:" in message and "did you mean 'contact.mu'" in message


def test_a_scene_file_error_is_a_config_error(tmp_path):
    (tmp_path / "scene.toml").write_text("[scene]\nduration = -1.0\ndt = 1e-6\n")
    with pytest.raises(polydem.ConfigError, match="scene.duration"):
        polydem.Scene.from_file(tmp_path / "scene.toml")
    with pytest.raises(polydem.ConfigError, match="unknown preset"):
        polydem.Scene.from_preset("gigantic")


def test_damaged_files_are_file_errors(tmp_path):
    (tmp_path / "state-000000000000.pdw").write_bytes(b"\0" * 100)
    with pytest.raises(polydem.FileError):
        polydem.load_world(str(tmp_path / "state-000000000000.pdw"))
    with pytest.raises(polydem.FileError):
        polydem.load_world(str(tmp_path / "missing.pdw"))
    with pytest.raises(polydem.FileError):
        polydem.Run(tmp_path / "nowhere")


def test_a_damaged_checkpoint_refuses_the_resume(tmp_path, cli):
    cli("run", "--preset", "tiny", *set_arguments(SHORT), "--out", tmp_path / "r", "--threads", 1)
    for checkpoint in (tmp_path / "r" / "checkpoints").glob("checkpoint-*.pdc"):
        data = bytearray(checkpoint.read_bytes())
        data[len(data) // 2] ^= 0xFF
        checkpoint.write_bytes(bytes(data))
    refused = cli("resume", tmp_path / "r", check=False)
    with pytest.raises(polydem.FileError) as raised:
        polydem.Run(tmp_path / "r").resume(progress=False)
    assert refused.stderr.endswith(f"polydem: error: {raised.value}\n")
