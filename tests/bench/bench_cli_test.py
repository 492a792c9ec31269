#!/usr/bin/env python3
"""The benchmark programs' command lines, run as a user runs them.

Each program must answer --help with its flags (exit 0) and refuse an unknown flag and a value
its flag does not allow with exit 2, before anything is measured (within seconds, and without
starting a server or a run); two in-process programs are also run for real with small values,
so that the parsed values reach the measurement.

Arguments: NAME=PATH for each program (the build's executables).
"""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

PROGRAMS = {}

# A flag each program has, and a value it must refuse (out of range, not a number, not allowed).
BAD_VALUES = {
    "parasim_sm1_bench": None,  # Google Benchmark's own flags: --help and unknown flags only
    "parasim_sm2_bench": None,
    "parasim_output_bench": ["--model", "sm3"],
    "parasim_server_scaling_bench": ["--seconds", "nan"],
    "parasim_tick_cost_bench": ["--rate", "0"],
    "parasim_lockstep_bench": ["--steps", "0"],
    "parasim_fanout_bench": ["--subscribers", "-1"],
    "parasim_hil_loop_bench": ["--cycles", "many"],
    "parasim_ctl_latency_bench": ["--domain", "233"],
    "parasim_step_history": ["--modes", "30,-1"],
    "parasim_campaign_bench": ["--models", "sm1,sm3"],
}


def run(path, *args, timeout=30):
    return subprocess.run([path, *args], capture_output=True, text=True, timeout=timeout)


class BenchCommandLineTest(unittest.TestCase):
    def test_every_program_is_checked(self):
        self.assertEqual(sorted(PROGRAMS), sorted(BAD_VALUES))

    def test_help_lists_the_flags_and_exits_0(self):
        for name, path in PROGRAMS.items():
            with self.subTest(program=name):
                result = run(path, "--help")
                self.assertEqual(result.returncode, 0, result.stderr)
                text = result.stdout + result.stderr
                flag = BAD_VALUES[name]
                if flag:
                    self.assertIn("Usage:", text)
                    self.assertIn("--help", text)
                    self.assertIn(flag[0], text)
                else:
                    self.assertIn("--benchmark_filter", text)

    def test_an_unknown_flag_is_bad_usage(self):
        for name, path in PROGRAMS.items():
            with self.subTest(program=name):
                result = run(path, "--no-such-flag")
                self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
                self.assertIn("--no-such-flag", result.stderr)
                self.assertEqual(result.stdout, "")  # nothing measured

    def test_a_value_the_flag_does_not_allow_is_bad_usage(self):
        for name, path in PROGRAMS.items():
            flag = BAD_VALUES[name]
            if not flag:
                continue
            with self.subTest(program=name, args=flag):
                result = run(path, *flag)
                self.assertEqual(result.returncode, 2, result.stdout + result.stderr)
                self.assertIn(flag[0], result.stderr)  # the message names the flag
                self.assertIn(flag[1].split(",")[-1], result.stderr)  # and the value
                self.assertEqual(result.stdout, "")

    def test_the_tick_cost_program_runs_with_the_values_given(self):
        result = run(PROGRAMS["parasim_tick_cost_bench"], "--rate", "20", "--until", "2",
                     "--top", "3")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("one tick = 50 ms of simulated time, 40 ticks to 2.0 s", result.stdout)
        self.assertIn("the 3 costliest ticks", result.stdout)

    def test_the_step_history_writes_its_csv_and_refuses_an_unwritable_one(self):
        path = PROGRAMS["parasim_step_history"]
        with tempfile.TemporaryDirectory() as folder:
            missing = os.path.join(folder, "no", "steps.csv")
            result = run(path, "--csv", missing)
            self.assertEqual(result.returncode, 2)
            self.assertIn(missing, result.stderr)
            self.assertEqual(result.stdout, "")  # refused before the run

            out = os.path.join(folder, "steps.csv")
            result = run(path, "--csv", out, "--bands", "2", timeout=120)
            self.assertEqual(result.returncode, 0, result.stderr)
            self.assertIn("main open 2/2", result.stdout)
            with open(out, newline="") as f:
                rows = list(csv.DictReader(f))
            self.assertGreater(len(rows), 1000)
            # Steps past a root are cut back to it, so the times are not monotone; they span
            # the descent, mortar fire to the ground (about 795 s).
            times = [float(r["t_s"]) for r in rows]
            self.assertLess(min(times), 0.1)
            self.assertGreater(max(times), 700)
            self.assertTrue(all(1 <= int(r["order"]) <= 5 for r in rows))


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        name, _, path = arg.partition("=")
        PROGRAMS[name] = path
    unittest.main(argv=sys.argv[:1], verbosity=2)
