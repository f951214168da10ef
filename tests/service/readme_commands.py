#!/usr/bin/env python3
"""Runs every ```sh block of README.md against the real build, so that the
README cannot go stale.

Each block runs in bash with `set -euo pipefail` in a scratch directory that
links the repository's examples/, with:
  - ./build/server/shearfoil (and build/server/shearfoil) -> the built executable;
  - localhost:8080 -> a `shearfoil serve` this script started on a free
    127.0.0.1 port with a scratch SQLite file (its `serve` lines are dropped);
  - `curl -s` -> `curl -sSf`, so an HTTP error fails the block.
Skipped, with the reason printed: the block with scripts/run.sh (it installs
packages and builds; CI runs scripts/test.sh itself) and the PostgreSQL block
(it names a database host that does not exist here).

Usage: readme_commands.py SHEARFOIL_EXE SOURCE_DIR
"""
import os
import re
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

SKIPS = [
    ("scripts/run.sh", "installs packages and builds the machine (CI runs scripts/test.sh itself)"),
    ("postgresql://", "names a PostgreSQL host that does not exist here (the pg. suites test that engine)"),
]
BLOCK_TIMEOUT = 900  # seconds; the slowest block (wind fields) takes about a minute


def blocks(readme):
    out, current, start = [], None, 0
    for number, line in enumerate(readme.splitlines(), 1):
        if current is None and line.strip() == "```sh":
            current, start = [], number
        elif current is not None and line.strip() == "```":
            out.append((start, "\n".join(current)))
            current = None
        elif current is not None:
            current.append(line)
    if current is not None:
        raise SystemExit(f"README.md: the block at line {start} is not closed")
    return out


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_healthy(port, server, deadline=30):
    end = time.time() + deadline
    while time.time() < end:
        if server.poll() is not None:
            raise SystemExit(f"shearfoil serve exited with {server.returncode}")
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/healthz", timeout=2) as r:
                if r.status == 200:
                    return
        except OSError:
            time.sleep(0.1)
    raise SystemExit("shearfoil serve did not become healthy in 30 s")


def rewrite(block, exe, port):
    lines = []
    for line in block.splitlines():
        if re.search(r"shearfoil serve\b", line) and not line.lstrip().startswith("#"):
            continue  # the server this script runs stands in for it
        lines.append(line)
    text = "\n".join(lines)
    text = re.sub(r"(?<![\w/.])(\./)?build/server/shearfoil(?![\w-])", exe, text)
    text = text.replace("localhost:8080", f"127.0.0.1:{port}")
    text = re.sub(r"\bcurl -s\b", "curl -sSf", text)
    return text


def main():
    exe, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    readme = open(os.path.join(source, "README.md"), encoding="utf-8").read()
    found = blocks(readme)
    if len(found) < 4:
        raise SystemExit(f"README.md: only {len(found)} sh blocks found")
    with tempfile.TemporaryDirectory(prefix="shearfoil-readme-") as work:
        os.symlink(os.path.join(source, "examples"), os.path.join(work, "examples"))
        port = free_port()
        server = subprocess.Popen([exe, "serve", "--port", str(port), "--db", os.path.join(work, "readme.db"),
                                   "--workers", "2"], cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        failed = 0
        try:
            wait_healthy(port, server)
            for start, block in found:
                skip = next((why for key, why in SKIPS if key in block), None)
                if skip:
                    print(f"README.md:{start}: skipped: {skip}")
                    continue
                script = "set -euo pipefail\n" + rewrite(block, exe, port)
                began = time.time()
                try:
                    r = subprocess.run(["bash", "-c", script], cwd=work, capture_output=True, text=True,
                                       timeout=BLOCK_TIMEOUT)
                    code, err = r.returncode, r.stderr
                except subprocess.TimeoutExpired:
                    code, err = "timeout", f"did not finish in {BLOCK_TIMEOUT} s"
                took = time.time() - began
                if code == 0:
                    print(f"README.md:{start}: ok ({took:.1f} s)")
                else:
                    failed += 1
                    print(f"README.md:{start}: FAILED ({code}) after {took:.1f} s\n--- block as run:\n{script}\n"
                          f"--- stderr:\n{err[-4000:]}")
        finally:
            server.terminate()
            try:
                server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                server.kill()
        if failed:
            raise SystemExit(f"{failed} README block(s) failed")
        print("every runnable README block succeeded")


if __name__ == "__main__":
    main()
