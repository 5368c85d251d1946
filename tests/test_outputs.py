"""Outputs never harm what the toolkit did not write (issue 25, items 1 and 10).

A regular file or a new path is replaced atomically; a character device or a FIFO is written to
directly and stays what it was; ``-`` is stdout; a directory, socket or block device is refused;
modes follow the umask (or the replaced file's mode).
"""

from __future__ import annotations

import json
import os
import socket
import stat
import threading

import pytest

from attsync_verify.cli import main
from attsync_verify.errors import ConfigError
from attsync_verify.io import check_writable, output_kind, write_atomic


def test_a_new_file_gets_the_umask_mode_and_a_replaced_file_keeps_its_mode(tmp_path):
    old = os.umask(0o022)
    try:
        p = write_atomic(tmp_path / "a.json", "{}")
        assert stat.S_IMODE(p.stat().st_mode) == 0o644
        os.chmod(p, 0o600)
        write_atomic(p, "[]")
        assert p.read_text() == "[]" and stat.S_IMODE(p.stat().st_mode) == 0o600
    finally:
        os.umask(old)
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_symlink_is_written_through_and_kept(tmp_path):
    target = tmp_path / "target.json"
    target.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(target)
    write_atomic(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


def test_dev_null_stays_a_character_device():
    before = os.stat("/dev/null")
    assert output_kind("/dev/null") == "stream"
    check_writable("/dev/null")
    write_atomic("/dev/null", "x" * 1000)
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev and after.st_ino == before.st_ino


class _Reader:
    """The read end of a FIFO, opened before the writer (non-blocking open, then blocking reads on a
    thread), so the writer never races the reader."""

    def __init__(self, fifo):
        self.fd = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)
        os.set_blocking(self.fd, True)
        self.data = b""
        self.thread = threading.Thread(target=self._read)

    def _read(self):  # EOF before the writer has connected is not the end: wait for data, then to EOF
        import time

        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            chunk = os.read(self.fd, 65536)
            if chunk:
                self.data += chunk
            elif self.data:
                return
            else:
                time.sleep(0.005)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.thread.join(10)
        os.close(self.fd)


def test_a_fifo_stays_a_fifo_and_receives_the_data(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with _Reader(fifo) as r:
        write_atomic(fifo, '{"a": 1}')
        r.thread.start()
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert r.data == b'{"a": 1}'


def test_a_fifo_with_no_reader_is_an_error_not_a_hang(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(ConfigError, match="no reader"):
        write_atomic(fifo, "x")
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_socket_and_a_directory_are_refused(tmp_path):
    path = tmp_path / "s"
    sock = socket.socket(socket.AF_UNIX)
    try:
        sock.bind(str(path))
        with pytest.raises(ConfigError, match="socket"):
            check_writable(path)
        with pytest.raises(ConfigError, match="not a regular file"):
            write_atomic(path, "x")
        assert stat.S_ISSOCK(os.stat(path).st_mode)
    finally:
        sock.close()
    with pytest.raises(ConfigError, match="directory"):
        check_writable(tmp_path)


def test_simulate_json_to_dev_null_and_to_stdout(capsys):
    assert main(["simulate", "--preset", "paper-sim2", "--t-end", "1", "--json", "/dev/null"]) == 0
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    capsys.readouterr()
    assert main(["simulate", "--preset", "paper-sim2", "--t-end", "1", "--json", "-"]) == 0
    out, err = capsys.readouterr()
    rec = json.loads(out)              # stdout holds the JSON alone; the summary line went to stderr
    assert rec["status"] == "ok" and "paper-sim2: status ok" in err


def test_simulate_json_to_a_fifo_leaves_the_fifo(tmp_path):
    fifo = tmp_path / "out.json"
    os.mkfifo(fifo)
    with _Reader(fifo) as r:
        r.thread.start()
        assert main(["simulate", "--preset", "paper-sim2", "--t-end", "1", "--json", str(fifo)]) == 0
    assert stat.S_ISFIFO(os.stat(fifo).st_mode) and json.loads(r.data)["status"] == "ok"
