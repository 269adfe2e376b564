"""What the machine gives a job: its share of the CPUs and a check that its buffers fit in memory.

Thread counts of 0 (the defaults: torch_threads, env.nthread) mean "this job's share": the CPUs this
process may run on (its affinity mask) divided by the jobs a parallel launcher runs side by side, so
two jobs on a 2-core machine get one thread each without being told (one more busy process on a
2-core machine took the learn phase from ~0.4 s to 6-16 s per iteration). Collection (the MuJoCo pool) and learning
(torch) alternate, so both get the whole share.
"""

from __future__ import annotations

import dataclasses
import os
import warnings
from pathlib import Path

import psutil

from gait_sweep.config import Config, ConfigError
from gait_sweep.run.progress import SWEEP_JOBS_ENV


def die_with_parent() -> None:
    """Linux: have the kernel kill this process (SIGKILL) when the process that started it ends, so a
    parallel launcher's workers never train on as orphans after their sweep is killed (the run
    directory's lock goes with them and the same sweep command resumes the job)."""
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
    except OSError:  # not Linux: nothing to arm
        return
    parent = os.getppid()
    libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent ended before the request was armed
        os.kill(os.getpid(), signal.SIGKILL)


def available_cpus() -> int:
    """The CPUs this process may use: its affinity mask, and inside a SLURM job no more than the job
    was given (SLURM_CPUS_PER_TASK): a cluster that does not bind tasks to CPUs (TaskPlugin=task/none)
    leaves every CPU in the mask, and jobs that each take them all oversubscribe the node."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        n = os.cpu_count() or 1
    given = os.environ.get("SLURM_CPUS_PER_TASK", "")
    return max(1, min(n, int(given))) if given.isdigit() and int(given) > 0 else n


def cpu_share(parallel_jobs: int = 1) -> int:
    """Threads for one of `parallel_jobs` jobs side by side on this machine (at least 1)."""
    return max(1, available_cpus() // max(1, parallel_jobs))


def onnx_session(path: str | Path, threads: int, spinning: bool = False):
    """An onnxruntime CPU session on `threads` threads: a job's share, as torch keeps to it (onnxruntime's
    own default is every core, which two jobs side by side oversubscribe). Its idle threads sleep unless
    `spinning` (onnxruntime's default): spinning between the small batches of a rollout they starve the
    simulation's threads (`gait-sweep bench --onnx-spinning` measures it)."""
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.intra_op_num_threads = options.inter_op_num_threads = threads
    for pool in ("intra", "inter"):
        options.add_session_config_entry(f"session.{pool}_op.allow_spinning", "1" if spinning else "0")
    return ort.InferenceSession(str(path), options, providers=["CPUExecutionProvider"])


def concurrent_jobs(launcher: dict, multirun: bool) -> int:
    """How many jobs of this sweep run side by side on this machine: joblib's n_jobs (-1: one per CPU),
    every job of the sweep for submitit's local launcher, else 1 (SLURM and Ray give each job its own
    CPUs, which the affinity mask already says)."""
    if not multirun:
        return 1
    target = str(launcher.get("_target_", ""))
    if "JoblibLauncher" in target:
        n = int(launcher.get("n_jobs", 1) or 1)
        return n if n > 0 else available_cpus()
    if target.endswith("submitit_launcher.LocalLauncher"):
        # all of the sweep's jobs start at once and see every CPU
        return int(os.environ.get(SWEEP_JOBS_ENV, "1"))
    return 1


# loky (joblib's executor) ends a worker whose memory grew by more than 300 MB over a task, as a
# training job's does, starts another and warns; the jobs still to run go to the new worker
LOKY_WORKER_REPLACED = "A worker stopped while some jobs were given to the executor"


def expect_worker_replacement() -> None:
    """In a joblib sweep's own process: a worker replaced after its job is no fault, so no warning."""
    warnings.filterwarnings("ignore", message=LOKY_WORKER_REPLACED, category=UserWarning)


def with_threads(cfg: Config, parallel_jobs: int = 1) -> Config:
    """The config with automatic thread counts (0) replaced by this job's share of the CPUs."""
    share = cpu_share(parallel_jobs)
    env = dataclasses.replace(cfg.env, nthread=cfg.env.nthread or share)
    return dataclasses.replace(cfg, env=env, torch_threads=cfg.torch_threads or share)


def memory_estimate_bytes(cfg: Config) -> int:
    """The buffers that grow with train.num_envs (so a lower bound on what training allocates): per env
    the MuJoCo state, sensor and control rows of every physics sub-step (float64) and rsl-rl's rollout
    storage (float32: actor and critic observations, actions with their mean and std, six scalars)."""
    import mujoco

    from gait_sweep.sim.observations import size
    from gait_sweep.sim.robot import STATE_SPEC, build_model

    m = build_model(cfg.robot, cfg.control, cfg.env)
    per_env_physics = 8 * (cfg.env.decimation + 2) * (mujoco.mj_stateSize(m, STATE_SPEC) + m.nsensordata + m.nu)
    obs = size(cfg)
    per_env_storage = 4 * cfg.train.num_steps_per_env * (2 * obs + 3 * m.nu + 6)
    return cfg.train.num_envs * (per_env_physics + per_env_storage)


def available_memory_bytes() -> int:
    """What the OS can give a new process without swapping (psutil's available memory)."""
    return int(psutil.virtual_memory().available)


def check_memory(cfg: Config) -> None:
    """Refuse, before the run directory is claimed, a budget whose buffers cannot fit in memory."""
    need, have = memory_estimate_bytes(cfg), available_memory_bytes()
    if need > have:
        raise ConfigError(f"train.num_envs: {cfg.train.num_envs} envs x {cfg.train.num_steps_per_env} steps need about "
                          f"{need / 2**30:.1f} GiB, and {have / 2**30:.1f} GiB are available; lower train.num_envs")


# CPU flags of bfloat16 matrix instructions (x86: AVX-512 BF16, AMX; Arm: the BF16 extension)
BF16_FLAGS = frozenset({"avx512_bf16", "amx_bf16", "bf16"})


def cpu_flags(cpuinfo: Path = Path("/proc/cpuinfo")) -> frozenset[str] | None:
    """The first CPU's feature flags from /proc/cpuinfo (x86 "flags", Arm "Features"); None where the
    file does not say (not Linux)."""
    try:
        lines = cpuinfo.read_text().splitlines()
    except OSError:
        return None
    for line in lines:
        key, _, value = line.partition(":")
        if key.strip() in ("flags", "Features"):
            return frozenset(value.split())
    return None


def bf16_warning(cfg: Config, flags: frozenset[str] | None) -> str | None:
    """A line for a bfloat16 update on a CPU without bfloat16 matrix instructions, where torch emulates
    it: the update ran 0.06x as fast as fp32 on such a CPU (docs/results/throughput.md)."""
    if not cfg.ppo.mixed_precision or cfg.device != "cpu" or flags is None or flags & BF16_FLAGS:
        return None
    return ("warning: ppo.mixed_precision=true on a CPU without bfloat16 matrix instructions "
            f"(none of {', '.join(sorted(BF16_FLAGS))} among its flags): the update will be many times slower "
            "than fp32, not faster")


def check_device(cfg: Config) -> None:
    """Refuse, before the run directory is claimed, a network device this machine does not have."""
    import torch

    if cfg.device == "cpu":
        return
    if not torch.cuda.is_available():
        raise ConfigError(f"device: {cfg.device!r}, but this machine's torch sees no CUDA device "
                          f"(torch {torch.__version__}); use device=cpu")
    index = int(cfg.device.split(":")[1]) if ":" in cfg.device else 0
    if index >= torch.cuda.device_count():
        raise ConfigError(f"device: {cfg.device!r}, but this machine has {torch.cuda.device_count()} CUDA device(s)")
