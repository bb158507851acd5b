"""A real one-node Slurm cluster for a test, in a temporary folder: its own
munged (own key and socket), slurmctld and slurmd (as root, ports chosen
free), proctrack/linuxproc and task/none so no cgroups are needed. Used as a
context manager; everything is stopped and removed on exit."""
import os
import shutil
import socket
import subprocess
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class SlurmCluster:
    def __init__(self, cpus=8):
        self.cpus = cpus

    def __enter__(self):
        # A short path: munge's socket must fit a Unix socket's 108 bytes.
        self.root = tempfile.mkdtemp(prefix="vkm-slurm-")
        os.chmod(self.root, 0o700)
        r = self.root
        for d in ("state", "spool", "munge"):
            os.makedirs(os.path.join(r, d))
        os.chmod(os.path.join(r, "munge"), 0o700)
        key = os.path.join(r, "munge", "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o600)
        self.socket = os.path.join(r, "munge", "munge.sock")
        subprocess.run(["munged", "--force", f"--key-file={key}", f"--socket={self.socket}",
                        f"--pid-file={r}/munge/munged.pid", f"--log-file={r}/munge/munged.log",
                        f"--seed-file={r}/munge/munge.seed"], check=True)
        host = socket.gethostname().split(".")[0]
        self.conf = os.path.join(r, "slurm.conf")
        with open(self.conf, "w") as f:
            f.write(f"""ClusterName=vkmtest
SlurmctldHost={host}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.socket}
StateSaveLocation={r}/state
SlurmdSpoolDir={r}/spool
SlurmctldPidFile={r}/slurmctld.pid
SlurmdPidFile={r}/slurmd.pid
SlurmctldLogFile={r}/slurmctld.log
SlurmdLogFile={r}/slurmd.log
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobRequeue=1
SlurmdParameters=config_overrides
NodeName={host} CPUs={self.cpus} RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
""")
        self.env = dict(os.environ, SLURM_CONF=self.conf)
        subprocess.run(["slurmctld", "-f", self.conf], check=True, env=self.env)
        subprocess.run(["slurmd", "-f", self.conf], check=True, env=self.env)
        deadline = time.time() + 60
        while time.time() < deadline:
            r = self.run("sinfo", "-h", "-o", "%t", check=False)
            if r.returncode == 0 and r.stdout.strip() in ("idle", "mix", "alloc"):
                return self
            time.sleep(0.5)
        raise RuntimeError("the test cluster did not come up: " + self.logs())

    def run(self, *args, check=True):
        return subprocess.run(list(args), capture_output=True, text=True, env=self.env, check=check, timeout=120)

    def logs(self):
        text = ""
        for name in ("slurmctld.log", "slurmd.log"):
            p = os.path.join(self.root, name)
            if os.path.exists(p):
                text += f"--- {name}\n" + open(p).read()[-3000:]
        return text

    def jobs(self):
        """{job id (e.g. 5_2): state} of the queue."""
        out = self.run("squeue", "-h", "-r", "-o", "%i %T").stdout.split("\n")
        return dict(line.split() for line in out if line.strip())

    def __exit__(self, *exc):
        self.run("scancel", "--full", "--user=root", check=False)
        self.run("scontrol", "shutdown", check=False)
        time.sleep(1)
        for pid_file in ("slurmd.pid", "slurmctld.pid", "munge/munged.pid"):
            p = os.path.join(self.root, pid_file)
            if os.path.exists(p):
                try:
                    os.kill(int(open(p).read().strip()), 15)
                except (ValueError, ProcessLookupError):
                    pass
        time.sleep(0.5)
        shutil.rmtree(self.root, ignore_errors=True)
        return False
