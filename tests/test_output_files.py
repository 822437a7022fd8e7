"""Output files: regular files only, the path in every failure, the umask's permissions,
one writer per sweep CSV, and no finished point lost when the CSV cannot be written."""

import csv
import errno
import os
import resource
import shutil
import stat
import subprocess
import sys

import pytest

import catapult_opt
from catapult_opt.cli import main
from catapult_opt.errors import OutputError, SweepError
from catapult_opt.files import FileLock, write_json

MASSES = [150.0, 160.0, 170.0]


@pytest.fixture
def fifo(tmp_path):
    path = tmp_path / "pipe"
    os.mkfifo(path)
    return path


@pytest.mark.parametrize("option", ["--json", "--design"])
def test_an_output_that_is_not_a_regular_file_is_refused_and_left_alone(tmp_path, fifo, capsys,
                                                                       option):
    link = tmp_path / "link.json"
    link.symlink_to(fifo)
    for target in (fifo, link):
        assert main(["optimise", "paper_min_rail", option, str(target)]) == 2
        captured = capsys.readouterr()
        assert f"output {target} is not a regular file" in captured.err
        assert captured.out == ""  # refused before any work
        assert stat.S_ISFIFO(os.stat(target).st_mode)  # still the pipe, not replaced


def test_a_pipe_is_not_written_by_the_api_either(fifo):
    with pytest.raises(OutputError, match=f"{fifo}: is not a regular file"):
        write_json(fifo, {"a": 1})
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_an_empty_output_name_is_refused(capsys):
    assert main(["simulate", "paper_example", "--json", ""]) == 2
    assert "--json '': expected a file name" in capsys.readouterr().err


def test_a_file_too_big_for_its_disk_quota_names_the_path_and_keeps_the_old_file(tmp_path):
    """A real EFBIG: the process may write at most 1000 bytes to any file."""
    out = tmp_path / "run.json"
    out.write_text("old\n")

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))

    r = subprocess.run([sys.executable, "-m", "catapult_opt", "simulate", "paper_example",
                        "--json", str(out)], capture_output=True, text=True, preexec_fn=limit,
                       env={**os.environ, "MPLCONFIGDIR": str(tmp_path / "mpl")})
    assert r.returncode == 2, r.stderr
    assert f"error: {out}: cannot write it: File too large" in r.stderr
    assert "Traceback" not in r.stderr and "--debug" not in r.stderr
    assert out.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".run.json")] == []


def test_a_full_disk_names_the_path_and_keeps_the_old_file(tmp_path, monkeypatch, capsys):
    """ENOSPC as the data reach the disk (os.fsync), after the work is done."""
    out = tmp_path / "run.json"
    out.write_text("old\n")

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    assert main(["simulate", "paper_example", "--json", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"error: {out}: cannot write it: No space left on device" in err
    assert out.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["run.json"]  # no temporary file left


def test_new_files_get_the_umask_permissions_and_old_ones_keep_theirs(tmp_path):
    old = os.umask(0o022)
    try:
        write_json(tmp_path / "new.json", {"a": 1})
        kept = tmp_path / "kept.json"
        kept.write_text("{}")
        kept.chmod(0o640)
        write_json(kept, {"a": 2})
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "new.json").st_mode) == 0o644
    assert stat.S_IMODE(os.stat(kept).st_mode) == 0o640


def test_a_second_writer_of_a_sweep_csv_is_refused(tmp_path, capsys):
    out = tmp_path / "s.csv"
    with FileLock(out):  # another sweep, writing it now
        assert main(["sweep", "paper_example", "--task", "simulate", "--vary",
                     "uav.mass=150,160", "--csv", str(out)]) == 2
        err = capsys.readouterr().err
        assert f"{out}: another process (pid {os.getpid()}) is writing it" in err
        assert not out.exists()
    assert main(["sweep", "paper_example", "--task", "simulate", "--vary", "uav.mass=150,160",
                 "--csv", str(out)]) in (0, 1)  # now alone, it runs
    assert len(list(csv.DictReader(out.open()))) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["s.csv"]  # the lock is gone


def test_a_csv_whose_directory_is_replaced_by_a_file_is_rescued(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    folder = tmp_path / "out"
    out = folder / "s.csv"

    def replace_folder(row, done, total):
        if done == 1:
            shutil.rmtree(folder)
            folder.write_text("a file where the folder was\n")

    with pytest.raises(OutputError) as caught:
        catapult_opt.sweep("paper_example", {"uav.mass": MASSES}, task="simulate",
                           csv_path=out, on_row=replace_folder)
    rescue = tmp_path / "s.rescued.csv"
    assert str(out) in str(caught.value) and str(rescue) in str(caught.value)
    rows = list(csv.DictReader(rescue.open()))
    assert [float(r["uav.mass"]) for r in rows] == MASSES  # every finished point kept
    # and the rescue resumes like the CSV it stands for
    again = catapult_opt.sweep("paper_example", {"uav.mass": MASSES}, task="simulate",
                               csv_path=rescue, resume=True)
    assert again.resumed == 3 and again.solved == []


def test_a_csv_whose_directory_disappears_is_written_again(tmp_path):
    folder = tmp_path / "out"
    out = folder / "s.csv"

    def remove_folder(row, done, total):
        if done == 1:
            shutil.rmtree(folder)

    catapult_opt.sweep("paper_example", {"uav.mass": MASSES}, task="simulate", csv_path=out,
                       on_row=remove_folder)
    assert [float(r["uav.mass"]) for r in csv.DictReader(out.open())] == MASSES


def test_a_locked_csv_is_refused_by_the_api_too(tmp_path):
    out = tmp_path / "s.csv"
    with FileLock(out), pytest.raises(SweepError, match="is writing it"):
        catapult_opt.sweep("paper_example", {"uav.mass": MASSES}, task="simulate",
                           csv_path=out)
