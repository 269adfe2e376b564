"""A real single-node SLURM for the tests: munged, slurmctld and slurmd from Debian's packages
(slurmctld, slurmd, slurm-client, munge), started as root in a temporary directory with their own
key, socket, ports and slurm.conf, and stopped afterwards. Nothing under /etc is touched: clients
find the cluster through SLURM_CONF.

`start_cluster(root)` returns the environment to run clients in, or raises ClusterUnavailable with
the reason (not root, a binary missing, a daemon that does not come up); the fixture skips on it.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

BINARIES = ("munged", "slurmctld", "slurmd", "sbatch", "squeue", "scontrol", "sinfo", "scancel")
SBIN = ("/usr/sbin", "/usr/bin")


class ClusterUnavailable(RuntimeError):
    """Why a cluster could not be started here."""


def _which(name: str) -> str | None:
    return shutil.which(name) or next((f"{d}/{name}" for d in SBIN if os.access(f"{d}/{name}", os.X_OK)), None)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _memory_mb() -> int:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemTotal:"):
            return int(line.split()[1]) // 1024 - 1024  # leave the system its margin
    return 2048


def start_cluster(root: Path) -> tuple[dict[str, str], list[int]]:
    """Start munged, slurmctld and slurmd under `root`; returns (client environment, daemon pids)."""
    if os.geteuid() != 0:
        raise ClusterUnavailable("needs root to run slurmd")
    missing = [b for b in BINARIES if _which(b) is None]
    if missing:
        raise ClusterUnavailable(f"not installed: {', '.join(missing)} (apt-get install slurmctld slurmd "
                                 "slurm-client munge)")
    for d in ("state", "spool", "log", "munge"):
        (root / d).mkdir(parents=True, exist_ok=True)
    (root / "munge").chmod(0o700)
    key = root / "munge.key"
    key.write_bytes(os.urandom(1024))
    key.chmod(0o600)
    sock = root / "munge" / "munge.socket"
    subprocess.run([_which("munged"), "--force", f"--socket={sock}", f"--key-file={key}",
                    f"--pid-file={root / 'munge' / 'munged.pid'}", f"--log-file={root / 'munge' / 'munged.log'}",
                    f"--seed-file={root / 'munge' / 'munged.seed'}"], check=True, capture_output=True, timeout=30)
    host = socket.gethostname().split(".")[0]
    conf = root / "slurm.conf"
    conf.write_text("\n".join([
        "ClusterName=gaitsweeptest", f"SlurmctldHost={host}", "SlurmUser=root", "SlurmdUser=root",
        "AuthType=auth/munge", f"AuthInfo=socket={sock}",
        f"StateSaveLocation={root / 'state'}", f"SlurmdSpoolDir={root / 'spool'}",
        f"SlurmctldPidFile={root / 'slurmctld.pid'}", f"SlurmdPidFile={root / 'slurmd.pid'}",
        f"SlurmctldLogFile={root / 'log' / 'slurmctld.log'}", f"SlurmdLogFile={root / 'log' / 'slurmd.log'}",
        f"SlurmctldPort={_free_port()}", f"SlurmdPort={_free_port()}",
        "ProctrackType=proctrack/linuxproc", "TaskPlugin=task/none", "SelectType=select/cons_tres",
        "SelectTypeParameters=CR_Core", "JobAcctGatherType=jobacct_gather/none",
        "AccountingStorageType=accounting_storage/none", "MpiDefault=none", "ReturnToService=2",
        "SchedulerType=sched/backfill", "KillWait=10", "MinJobAge=30",
        f"NodeName={host} CPUs={os.cpu_count()} RealMemory={_memory_mb()} State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP", ""]))
    env = {**os.environ, "SLURM_CONF": str(conf)}
    for daemon in ("slurmctld", "slurmd"):
        subprocess.run([_which(daemon), "-f", str(conf)], check=True, capture_output=True, env=env, timeout=30)
    deadline = time.time() + 30
    while time.time() < deadline:
        r = subprocess.run([_which("sinfo"), "-h", "-o", "%t"], capture_output=True, text=True, env=env, timeout=10)
        if r.returncode == 0 and r.stdout.strip() == "idle":
            return env, _pids(root)
        time.sleep(0.5)
    stop_cluster(root, _pids(root))
    log = (root / "log" / "slurmctld.log").read_text()[-1500:] if (root / "log" / "slurmctld.log").is_file() else ""
    raise ClusterUnavailable(f"the node did not come up idle within 30 s: {log}")


def _pids(root: Path) -> list[int]:
    out = []
    for f in (root / "slurmd.pid", root / "slurmctld.pid", root / "munge" / "munged.pid"):
        try:
            out.append(int(f.read_text().split()[0]))
        except (OSError, ValueError, IndexError):
            pass
    return out


def _cluster_processes(root: Path) -> list[int]:
    """Every process of this cluster: its daemons (their command lines name `root`) and whatever its
    jobs started (they inherit SLURM_CONF=root/slurm.conf), slurmstepd's orphans included."""
    mark, conf = str(root), f"SLURM_CONF={root / 'slurm.conf'}".encode()
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            env = (proc / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if mark in cmd or conf in env:
            found.append(int(proc.name))
    return found


def stop_cluster(root: Path, pids: list[int]) -> None:
    """Cancel every job and wait for them to end, then stop the daemons; anything of the cluster still
    alive after that (a job step whose slurmstepd went first) is killed."""
    env = {**os.environ, "SLURM_CONF": str(root / "slurm.conf")}
    squeue = _which("squeue") or "squeue"
    subprocess.run([_which("scancel") or "scancel", "--user=root"], capture_output=True, env=env, timeout=30)
    deadline = time.time() + 30
    while time.time() < deadline:
        r = subprocess.run([squeue, "-h"], capture_output=True, text=True, env=env, timeout=10)
        if r.returncode != 0 or not r.stdout.strip():
            break
        time.sleep(0.5)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pid in set(pids) | set(_cluster_processes(root)):
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.time() + 10
        while time.time() < deadline and _cluster_processes(root):
            time.sleep(0.2)
