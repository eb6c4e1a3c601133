"""Run a Python snippet in a child process under resource limits, so that a regression fails by
error (MemoryError, SIGXCPU) rather than by a clock: address space = what the imports took +
``extra_mb``; CPU time = what the imports took + ``cpu_s`` seconds."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

PRELUDE = """
import json, resource, sys, tracemalloc
{imports}
def _vm_bytes():
    for line in open('/proc/self/status'):
        if line.startswith('VmSize:'):
            return int(line.split()[1]) * 1024
_used = resource.getrusage(resource.RUSAGE_SELF)
resource.setrlimit(resource.RLIMIT_AS, (_vm_bytes() + {extra_mb} * 2**20,) * 2)
_cpu = int(_used.ru_utime + _used.ru_stime) + {cpu_s}
resource.setrlimit(resource.RLIMIT_CPU, (_cpu, _cpu + 1))
tracemalloc.start()
"""


def run_bounded(imports: str, body: str, *, extra_mb: int = 100, cpu_s: int = 10) -> dict:
    """Run ``body`` after ``imports`` in a child under the limits; ``body`` sets ``out`` (a JSON-able
    dict); returns it with ``peak_mb`` (tracemalloc's peak of the body).  Fails on a non-zero exit."""
    code = PRELUDE.format(imports=imports, extra_mb=extra_mb, cpu_s=cpu_s) + textwrap.dedent(body) + (
        "\nout['peak_mb'] = tracemalloc.get_traced_memory()[1] / 2**20\nprint(json.dumps(out))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=str(ROOT),
                          timeout=300)
    assert proc.returncode == 0, f"child failed ({proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])
