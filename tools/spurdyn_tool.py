"""What the Python tools share: finding the spurdyn executable, running one
of its commands on a study, and reading a study's keys and geometry."""
import configparser
import json
import os
import shutil
import subprocess
import sys


class Failure(Exception):
    """A refusal or failure with the exit status it stands for."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


def spurdyn_command(path=None):
    """The executable: path if given, else the build next to the tools, else
    the one on PATH."""
    if path:
        return path
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "src", "spurdyn")
    if os.access(here, os.X_OK):
        return os.path.normpath(here)
    found = shutil.which("spurdyn")
    if not found:
        raise Failure(1, "spurdyn not found: build it (meson compile -C build) or give --spurdyn")
    return found


def run(exe, command, study, sets, *extra):
    """stdout of `spurdyn COMMAND [STUDY] --set ... EXTRA`; its stderr and
    exit status as a Failure when it fails."""
    cmd = [exe, command] + ([study] if study else []) + sum((["--set", s] for s in sets), [])
    r = subprocess.run(cmd + list(extra), capture_output=True, text=True)
    if r.returncode:
        raise Failure(r.returncode, r.stderr.strip() or "spurdyn %s failed" % command)
    return r.stdout


def read_dump(exe, study, sets):
    """The resolved study: every key, as INI."""
    dump = configparser.ConfigParser(comment_prefixes=(";", "#"), inline_comment_prefixes=None)
    dump.read_string(run(exe, "mesh", study, sets, "--dump-study"))
    return dump


def read_study(exe, study, sets):
    """The resolved study (every key, as INI) and `spurdyn mesh --json`."""
    return read_dump(exe, study, sets), json.loads(run(exe, "mesh", study, sets, "--json",
                                                       "--quiet"))


def main_exit(name, main):
    """Runs main(argv) and exits with its status; a Failure prints as
    `name: message` and exits with its own."""
    try:
        sys.exit(main(sys.argv[1:]))
    except Failure as e:
        print("%s: %s" % (name, e), file=sys.stderr)
        sys.exit(e.status)
