#!/usr/bin/env python3
"""bench_dds driver: ping/pong latency and throughput, hrc::comm against the raw vendor APIs.

For every vendor pair (ping vendor -> pong vendor) and payload size it runs one ping process and one pong
process per implementation (hrc, raw), each measurement on a fresh DDS domain id, every process on the
loopback-only profiles of deploy/dds. Optionally also Cyclone's ddsperf (ping/pong, 1 KiB). Prints ONE JSON
document on stdout; progress goes to stderr. Standard library only. See docs/benchmarks.md.

  bench_dds                 # full run: 64 B, 1 KiB, 64 KiB, 1 MiB
  bench_dds --quick         # 64 B and 64 KiB, fewer round trips, shorter throughput phase (< 60 s)
  bench_dds --quick --sizes 64 --no-ddsperf
"""
import argparse
import atexit
import fcntl
import json
import os
import platform
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time

PAIRS = {  # name -> (ping vendor, pong vendor)
    "fastdds_to_fastdds": ("fastdds", "fastdds"),
    "cyclonedds_to_cyclonedds": ("cyclonedds", "cyclonedds"),
    "fastdds_to_cyclonedds": ("fastdds", "cyclonedds"),
    "cyclonedds_to_fastdds": ("cyclonedds", "fastdds"),
}
RAW_PROGRAM = {"fastdds": "bench_dds_pingpong_raw_fastdds", "cyclonedds": "bench_dds_pingpong_raw_cyclone"}
HRC_PROGRAM = "bench_dds_pingpong"
GOALS = {"latency_ratio_max": 1.10, "throughput_ratio_min": 0.90}

# (rounds, warmup) per size; quick runs use fewer.
FULL_ROUNDS = {64: (2000, 200), 1024: (2000, 200), 65536: (1000, 100), 1048576: (200, 20)}
QUICK_ROUNDS = {64: (300, 50), 1024: (300, 50), 65536: (150, 20), 1048576: (40, 5)}

_children = []  # Popen objects we started (each in its own process group)


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def kill_children():
    """Kills every process this driver started and is still running (by its own process group)."""
    killed = False
    for p in _children:
        if p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
                killed = True
            except ProcessLookupError:
                pass
            p.wait()
    _children.clear()
    return killed


def parse_size(text):
    t = text.strip().lower().rstrip("b")
    mult = 1
    if t.endswith("k"):
        mult, t = 1024, t[:-1]
    elif t.endswith("m"):
        mult, t = 1024 * 1024, t[:-1]
    return int(t) * mult


def size_label(n):
    if n >= 1048576 and n % 1048576 == 0:
        return f"{n // 1048576}MiB"
    if n >= 1024 and n % 1024 == 0:
        return f"{n // 1024}KiB"
    return f"{n}B"


class Runner:
    def __init__(self, args):
        self.args = args
        self.bin_dir = args.bin_dir
        self.profile_dir = args.profile_dir
        self.domain = args.domain_base
        self.lease = None  # the open lock file of the current domain
        self.workdir = tempfile.mkdtemp(prefix="hrc_bench_")
        self.any_killed = False
        self.spinners = []
        self.cpus = args.pin_cpus or (None, None)  # (ping CPU, pong CPU); None: the scheduler places it

    def next_domain(self):
        """The next domain id in --domain-base..--domain-max that no other process leases (the flock
        leases of the test support, common/comm/tests/support/domain_lease.hpp), leased until the next call."""
        if self.lease:
            self.lease.close()
            self.lease = None
        lease_dir = os.path.join(os.environ.get("TMPDIR") or "/tmp", f"hrc-{os.getuid()}", "dds-domains")
        os.makedirs(lease_dir, exist_ok=True)
        for _ in range(self.args.domain_max - self.args.domain_base + 1):
            d = self.domain
            self.domain = self.domain + 1 if self.domain < self.args.domain_max else self.args.domain_base
            f = open(os.path.join(lease_dir, f"{d}.lock"), "a")
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                f.close()
                continue
            self.lease = f
            return d
        sys.exit(f"bench_dds: every domain id in {self.args.domain_base}..{self.args.domain_max} is leased "
                 f"by another process (under {lease_dir})")

    def env(self, vendor, domain, raw):
        e = dict(os.environ)
        for k in ("ROS_DOMAIN_ID", "HRC_NAMESPACE"):
            e.pop(k, None)
        e["HRC_DDS"] = vendor
        e["HRC_DOMAIN_ID"] = str(domain)
        e["HRC_DDS_PROFILE"] = "localhost"
        # Raw programs read the vendor's own variables; hrc embeds the same files (deploy/dds/*_localhost.xml).
        e["CYCLONEDDS_URI"] = "file://" + os.path.join(self.profile_dir, "cyclonedds_localhost.xml")
        if raw:
            e["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.path.join(self.profile_dir, "fastdds_localhost.xml")
        else:
            e.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)  # hrc loads its embedded copy of that file
        return e

    def command(self, impl, vendor, role, size, rounds, warmup, duration, timeout, domain):
        prog = HRC_PROGRAM if impl == "hrc" else RAW_PROGRAM[vendor]
        return [os.path.join(self.bin_dir, prog), "--role", role, "--size", str(size), "--rounds", str(rounds),
                "--warmup", str(warmup), "--duration", str(duration), "--timeout", str(timeout),
                "--domain", str(domain)]

    def start(self, cmd, env, cpu=None):
        pin = None
        if cpu is not None:
            pin = lambda: os.sched_setaffinity(0, {cpu})  # noqa: E731 (runs in the child before exec)
        p = subprocess.Popen(cmd, env=env, cwd=self.workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, start_new_session=True, preexec_fn=pin)
        _children.append(p)
        return p

    def keep_cpus_awake(self, cpus):
        """One SCHED_IDLE busy loop per CPU: it runs only when nothing else wants that CPU, so a benchmark
        thread that blocks never lets its vCPU halt (on this VM, waking a halted vCPU costs tens of µs and
        varies from run to run, which dominated the round-trip medians)."""
        for cpu in cpus:
            def setup(c=cpu):
                os.sched_setaffinity(0, {c})
                os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
            # The loop ends by itself when the driver is gone, even if the driver was SIGKILLed.
            p = subprocess.Popen(["sh", "-c", f"while kill -0 {os.getpid()} 2>/dev/null; do :; done"],
                                 preexec_fn=setup, start_new_session=True)
            self.spinners.append(p)

    def stop_spinners(self):
        for p in self.spinners:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
            p.wait()
        self.spinners.clear()

    def measure_once(self, impl, ping_vendor, pong_vendor, size, rounds, warmup, duration):
        domain = self.next_domain()
        timeout = self.args.process_timeout
        ping_cpu, pong_cpu = self.cpus
        pong = self.start(self.command(impl, pong_vendor, "pong", size, rounds, warmup, duration, timeout, domain),
                          self.env(pong_vendor, domain, impl == "raw"), pong_cpu)
        ping = self.start(self.command(impl, ping_vendor, "ping", size, rounds, warmup, duration, timeout, domain),
                          self.env(ping_vendor, domain, impl == "raw"), ping_cpu)
        result, err = None, None
        try:
            out, perr = ping.communicate(timeout=timeout + 10)
            line = next((l for l in out.splitlines() if l.startswith("{")), None)
            if ping.returncode == 0 and line:
                result = json.loads(line)
            else:
                err = f"ping exit {ping.returncode}: {perr.strip()[-300:]}"
        except subprocess.TimeoutExpired:
            err = "ping timed out"
        try:
            pong.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            pass
        if kill_children():
            self.any_killed = True
        if result is not None:
            result["domain"] = domain
        return result, err

    def measure(self, impl, ping_vendor, pong_vendor, size, rounds, warmup, duration):
        for attempt in range(2):
            r, err = self.measure_once(impl, ping_vendor, pong_vendor, size, rounds, warmup, duration)
            if r is not None:
                return r
            log(f"  {impl} {ping_vendor}->{pong_vendor} {size_label(size)}: attempt {attempt + 1} failed: {err}")
        return None

    def ddsperf(self):
        exe = shutil.which("ddsperf")
        if not exe:
            return {"error": "ddsperf not installed (cyclonedds-tools)"}
        dur = self.args.ddsperf_duration
        domain = self.next_domain()
        env = self.env("cyclonedds", domain, True)
        ping_cpu, pong_cpu = self.cpus
        pong = self.start([exe, "-i", str(domain), "-D", str(dur + 3), "pong"], env, pong_cpu)
        time.sleep(0.2)
        ping = self.start([exe, "-i", str(domain), "-D", str(dur), "ping", "size", "1k"], env, ping_cpu)
        try:
            out, _ = ping.communicate(timeout=dur + 15)
        except subprocess.TimeoutExpired:
            out = ""
        try:
            pong.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            pass
        kill_children()
        # "[pid] 2.000  host:pid size 1024 mean 16.4us min 11.5us 50% 15.6us 90% 17.3us 99% 30.0us max 1511us cnt 30240"
        pat = re.compile(r"size (\d+) mean ([\d.]+)us min ([\d.]+)us 50% ([\d.]+)us 90% ([\d.]+)us "
                         r"99% ([\d.]+)us max ([\d.]+)us cnt (\d+)")
        rows = [m.groups() for m in map(pat.search, out.splitlines()) if m]
        for line in out.splitlines():
            if pat.search(line):
                log("  ddsperf: " + line.strip())
        if not rows:
            return {"error": "no latency lines in ddsperf output", "output": out[-500:]}
        med = statistics.median(float(r[3]) for r in rows)
        p99 = statistics.median(float(r[5]) for r in rows)
        cnt = sum(int(r[7]) for r in rows)
        return {
            "command": f"ddsperf -i {domain} -D {dur} ping size 1k  +  ddsperf -i {domain} -D {dur + 3} pong",
            "mode": "listener (ddsperf default), Cyclone only, localhost profile",
            "note": "ddsperf prints half the round trip ((tnow - source time)/2, DDS-INTEROP.md 5); "
                    "rtt_* = 2 x printed figures; medians over the 1 s report lines",
            "size": int(rows[0][0]),
            "intervals": len(rows),
            "one_way_median_us": round(med, 2),
            "one_way_p99_us": round(p99, 2),
            "rtt_median_us": round(2 * med, 2),
            "rtt_p99_us": round(2 * p99, 2),
            "roundtrips_per_s": round(cnt / len(rows), 1),
            "lines": [" ".join(r) for r in rows],
        }


def aggregate(runs):
    """Median of each figure over repeated runs of one implementation."""
    if not runs:
        return None
    keys = ["rtt_median_us", "rtt_p99_us", "one_way_median_us", "one_way_p99_us", "samples_per_s", "mb_per_s",
            "match_ms", "ping_cpu_us_per_rtt", "tx_cpu_us_per_sample"]
    med = {k: statistics.median(r[k] for r in runs) for k in keys}
    return {
        "median_us": round(med["rtt_median_us"], 2),
        "p99_us": round(med["rtt_p99_us"], 2),
        "one_way_median_us": round(med["one_way_median_us"], 2),
        "one_way_p99_us": round(med["one_way_p99_us"], 2),
        "samples_per_s": round(med["samples_per_s"], 1),
        "mb_per_s": round(med["mb_per_s"], 3),
        "ping_cpu_us_per_rtt": round(med["ping_cpu_us_per_rtt"], 2),
        "tx_cpu_us_per_sample": round(med["tx_cpu_us_per_sample"], 2),
        "rounds": runs[0]["rounds"],
        "runs": len(runs),
        "per_run": [{k: r[k] for k in ("rtt_median_us", "rtt_p99_us", "samples_per_s", "rx_count", "tx_sent",
                                       "timeouts", "match_ms", "domain")} for r in runs],
    }


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin-dir", default=os.environ.get("HRC_BENCH_BIN_DIR", ""),
                    help="directory of bench_dds_pingpong* (the build's bin/)")
    ap.add_argument("--profile-dir", default=os.path.normpath(os.path.join(here, "../../../deploy/dds")))
    ap.add_argument("--quick", action="store_true", help="64 B and 64 KiB, fewer round trips, 0.5 s throughput")
    ap.add_argument("--sizes", help="comma-separated payload sizes (64,1k,64k,1m)")
    ap.add_argument("--pairs", help="comma-separated subset of " + ",".join(PAIRS))
    ap.add_argument("--impls", default="hrc,raw")
    ap.add_argument("--repeat", type=int, default=1, help="runs per entry (figures are medians over runs)")
    ap.add_argument("--rounds", type=int, help="override measured round trips")
    ap.add_argument("--duration", type=float, help="throughput phase in s (default 2, quick 0.5)")
    ap.add_argument("--domain-base", type=int, default=160)
    ap.add_argument("--domain-max", type=int, default=229)
    ap.add_argument("--process-timeout", type=float, default=40.0)
    ap.add_argument("--placement", choices=["stable", "pinned", "free"], default="stable",
                    help="stable (default with 2+ CPUs): ping on the first CPU, pong on the second, and a "
                         "SCHED_IDLE busy loop on each of them so that no vCPU halts while a thread waits; "
                         "pinned: the same CPUs without the busy loops; free: the scheduler places everything. "
                         "hrc and raw are always placed alike (docs/benchmarks.md)")
    ap.add_argument("--no-ddsperf", action="store_true")
    ap.add_argument("--ddsperf-duration", type=int, help="ddsperf -D (default 10, quick 3)")
    ap.add_argument("--output", help="also write the JSON document to this file")
    args = ap.parse_args()
    if not args.bin_dir:
        ap.error("--bin-dir is required (or run the generated bin/bench_dds)")
    if not 0 <= args.domain_base <= args.domain_max <= 232:
        ap.error(f"--domain-base {args.domain_base} / --domain-max {args.domain_max}: need 0 <= base <= max <= 232")
    sizes = [parse_size(s) for s in args.sizes.split(",")] if args.sizes else (
        [64, 65536] if args.quick else [64, 1024, 65536, 1048576])
    pairs = args.pairs.split(",") if args.pairs else list(PAIRS)
    for p in pairs:
        if p not in PAIRS:
            ap.error(f"unknown pair {p}; allowed: {', '.join(PAIRS)}")
    impls = args.impls.split(",")
    avail = sorted(os.sched_getaffinity(0))
    if args.placement != "free" and len(avail) < 2:
        log(f"--placement {args.placement} needs 2 CPUs, this process may use {avail}: using free")
        args.placement = "free"
    args.pin_cpus = (avail[0], avail[1]) if args.placement != "free" else None
    duration = args.duration if args.duration is not None else (0.5 if args.quick else 2.0)
    if args.ddsperf_duration is None:
        args.ddsperf_duration = 3 if args.quick else 10
    table = QUICK_ROUNDS if args.quick else FULL_ROUNDS

    atexit.register(kill_children)
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: (kill_children(), sys.exit(130)))

    runner = Runner(args)
    atexit.register(runner.stop_spinners)
    if args.placement == "stable":
        runner.keep_cpus_awake(args.pin_cpus)
    t0 = time.time()
    load0 = os.getloadavg()
    results = {}
    n_pass = n_entries = 0
    for pi, pair in enumerate(pairs):
        ping_v, pong_v = PAIRS[pair]
        results[pair] = {}
        for si, size in enumerate(sizes):
            rounds, warmup = table.get(size, (200, 20))
            if args.rounds:
                rounds, warmup = args.rounds, max(1, args.rounds // 10)
            runs = {i: [] for i in impls}
            pairs_lat, pairs_thr = [], []  # hrc/raw of the two runs of one repetition (measured back to back)
            for rep in range(args.repeat):
                order = impls if (pi + si + rep) % 2 == 0 else list(reversed(impls))  # alternate who goes first
                this_rep = {}
                for impl in order:
                    r = runner.measure(impl, ping_v, pong_v, size, rounds, warmup, duration)
                    if r is not None:
                        runs[impl].append(r)
                        this_rep[impl] = r
                        log(f"{pair:26s} {size_label(size):>7s} {impl}: rtt median {r['rtt_median_us']:9.1f} us"
                            f"  p99 {r['rtt_p99_us']:9.1f} us  {r['samples_per_s']:10.1f} samples/s"
                            f"  {r['mb_per_s']:9.2f} MB/s  cpu {r['ping_cpu_us_per_rtt']:7.1f} us/rtt"
                            f" {r['tx_cpu_us_per_sample']:6.1f} us/tx"
                            f"  (match {r['match_ms']:.0f} ms)")
                h_r, w_r = this_rep.get("hrc"), this_rep.get("raw")
                if h_r and w_r and w_r["rtt_median_us"] > 0 and w_r["samples_per_s"] > 0:
                    pairs_lat.append(h_r["rtt_median_us"] / w_r["rtt_median_us"])
                    pairs_thr.append(h_r["samples_per_s"] / w_r["samples_per_s"])
            entry = {i: aggregate(runs[i]) for i in impls}
            entry["size_bytes"] = size
            h, w = entry.get("hrc"), entry.get("raw")
            if h and w and w["median_us"] > 0 and w["samples_per_s"] > 0:
                lat_m = h["median_us"] / w["median_us"]
                thr_m = h["samples_per_s"] / w["samples_per_s"]
                # The goal is judged on the median of the per-repetition ratios: hrc and raw of one repetition
                # run back to back, so drift of the machine between repetitions cancels out of each ratio.
                lat = statistics.median(pairs_lat) if pairs_lat else lat_m
                thr = statistics.median(pairs_thr) if pairs_thr else thr_m
                entry["ratio"] = {"latency": round(lat, 3), "throughput": round(thr, 3),
                                  "latency_of_medians": round(lat_m, 3), "throughput_of_medians": round(thr_m, 3),
                                  "latency_per_repetition": [round(x, 3) for x in pairs_lat],
                                  "throughput_per_repetition": [round(x, 3) for x in pairs_thr],
                                  "latency_p99": round(h["p99_us"] / w["p99_us"], 3) if w["p99_us"] else None,
                                  "ping_cpu": round(h["ping_cpu_us_per_rtt"] / w["ping_cpu_us_per_rtt"], 3)
                                  if w["ping_cpu_us_per_rtt"] else None,
                                  "tx_cpu": round(h["tx_cpu_us_per_sample"] / w["tx_cpu_us_per_sample"], 3)
                                  if w["tx_cpu_us_per_sample"] else None}
                entry["pass"] = {"latency": lat <= GOALS["latency_ratio_max"],
                                 "throughput": thr >= GOALS["throughput_ratio_min"]}
                entry["pass"]["all"] = entry["pass"]["latency"] and entry["pass"]["throughput"]
                n_entries += 1
                n_pass += entry["pass"]["all"]
            else:
                entry["ratio"] = None
                entry["pass"] = {"latency": False, "throughput": False, "all": False}
                n_entries += 1
            results[pair][size_label(size)] = entry

    doc = {
        "benchmark": "bench_dds ping/pong (hrc::comm vs raw vendor API)",
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "machine": platform.machine(),
                    "loadavg_start": [round(x, 2) for x in load0],
                    "loadavg_end": [round(x, 2) for x in os.getloadavg()]},
        "config": {"quick": args.quick, "sizes": sizes, "repeat": args.repeat, "throughput_duration_s": duration,
                   "qos": "reliable, volatile, keep_last(10); XCDR1; Fast writer heartbeat 100 ms",
                   "profiles": "deploy/dds/{fastdds,cyclonedds}_localhost.xml (loopback only)",
                   "placement": args.placement,
                   "cpus": {"ping": args.pin_cpus[0], "pong": args.pin_cpus[1]} if args.pin_cpus else None,
                   "rounds": {size_label(s): list(table.get(s, (200, 20))) for s in sizes}},
        "units": {"median_us": "round-trip median, us", "p99_us": "round-trip 99th percentile, us",
                  "one_way_*": "round trip / 2", "samples_per_s": "received by the pong side, reliable keep-last 10",
                  "mb_per_s": "payload bytes received per second / 1e6",
                  "ping_cpu_us_per_rtt": "CPU (user+sys, all threads) of the ping process per measured round trip",
                  "tx_cpu_us_per_sample": "CPU of the ping process per sample written in the throughput phase",
                  "ratio.tx_cpu": "hrc / raw tx_cpu_us_per_sample (the writer's cost; < 1 = hrc cheaper)",
                  "ratio.latency": "median over repetitions of hrc / raw round-trip median (the two runs of a "
                                   "repetition are back to back; the goals are judged on this)",
                  "ratio.throughput": "median over repetitions of hrc / raw samples_per_s",
                  "ratio.*_of_medians": "hrc median over runs / raw median over runs"},
        "goals": GOALS,
        "results": results,
        "summary": {"entries": n_entries, "passed": n_pass, "failed": n_entries - n_pass},
    }
    if not args.no_ddsperf:
        doc["ddsperf"] = runner.ddsperf()
    runner.stop_spinners()
    doc["elapsed_s"] = round(time.time() - t0, 1)
    if runner.any_killed and shutil.which("fastdds"):
        subprocess.run(["fastdds", "shm", "clean"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    shutil.rmtree(runner.workdir, ignore_errors=True)
    text = json.dumps(doc, indent=2)
    print(text)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
