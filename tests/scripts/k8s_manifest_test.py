"""docker/campaign-job.yaml and docker/campaign-merge-job.yaml, run as Kubernetes would run them:
each pod of the Indexed Job with JOB_COMPLETION_INDEX set and $(JOB_COMPLETION_INDEX) expanded in
its arguments, then the merge job; the merged tables must be byte for byte those of a
single-process run. No cluster is reachable here: the containers' commands run on this machine,
with the image's paths mapped to the build's (the campaign file replaced by a small one) and the
volume to a temporary folder.
    k8s_manifest_test.py PARASIM SOURCE_DIR
"""
import os
import subprocess
import sys
import tempfile
import unittest

import yaml

PARASIM, SOURCE_DIR = sys.argv[1], sys.argv[2]
IMAGE_CONFIG = "/opt/parasim/share/parasim/config/"  # install(DIRECTORY config/ ...) in the image


def load(name):
    with open(os.path.join(SOURCE_DIR, "docker", name), encoding="utf-8") as f:
        return [d for d in yaml.safe_load_all(f) if d]


def container(job):
    spec = job["spec"]["template"]["spec"]
    (c,) = spec["containers"]
    (mount,) = c["volumeMounts"]
    (volume,) = [v for v in spec["volumes"] if v["name"] == mount["name"]]
    return c, mount["mountPath"], volume["persistentVolumeClaim"]["claimName"]


class ManifestTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.campaign = os.path.join(self.dir, "small.yaml")
        with open(self.campaign, "w", encoding="utf-8") as f:
            f.write(f"mission: {SOURCE_DIR}/config/missions/ballistic.yaml\nruns: 9\nseed: 21\n"
                    "dispersions:\n"
                    "  - {path: vehicle.mass.mass_kg, normal: {sigma: 10}}\n"
                    "  - {path: initial_state.flight_path_angle_deg, uniform: {min: 5, max: 15}}\n")

    def tearDown(self):
        self.tmp.cleanup()

    # The container's command line on this machine: parasim from the build, the image's
    # campaign file replaced by the small one (after checking that the image has it), the
    # volume's mount path by the temporary folder, $(VAR) expanded as the kubelet does.
    def command(self, c, mount, env):
        self.assertEqual(c["command"], ["parasim"])
        args = []
        for a in c["args"]:
            a = str(a)
            if a.startswith(IMAGE_CONFIG):
                self.assertTrue(os.path.isfile(os.path.join(SOURCE_DIR, "config",
                                                            a[len(IMAGE_CONFIG):])), a)
                a = self.campaign
            for name, value in env.items():
                a = a.replace(f"$({name})", value)
            if a == mount or a.startswith(mount + "/"):
                a = self.dir + "/volume" + a[len(mount):]
            args.append(a)
        return [PARASIM] + args

    def run_pod(self, argv, env):
        done = subprocess.run(argv, env={**os.environ, **env}, capture_output=True, text=True,
                              timeout=120, check=False)
        self.assertEqual(done.returncode, 0, f"{argv}: {done.stderr}")

    def test_indexed_job_shards_merge_into_the_single_process_tables(self):
        shards_docs, merge_docs = load("campaign-job.yaml"), load("campaign-merge-job.yaml")
        (claim,) = [d for d in shards_docs if d["kind"] == "PersistentVolumeClaim"]
        self.assertIn("ReadWriteMany", claim["spec"]["accessModes"])
        (shards,) = [d for d in shards_docs if d["kind"] == "Job"]
        (merge,) = [d for d in merge_docs if d["kind"] == "Job"]
        self.assertEqual(shards["spec"]["completionMode"], "Indexed")
        n = shards["spec"]["completions"]
        c, mount, claim_name = container(shards)
        self.assertEqual(claim_name, claim["metadata"]["name"])
        self.assertIn(f"JOB_COMPLETION_INDEX/{n}", c["args"], "--shard must say N = completions")
        self.assertEqual(shards["spec"]["template"]["spec"]["restartPolicy"], "Never")
        outs = []
        for k in range(n):
            env = {"JOB_COMPLETION_INDEX": str(k)}
            argv = self.command(c, mount, env)
            outs.append(argv[argv.index("--out") + 1])
            self.run_pod(argv, env)
        self.assertEqual(len(set(outs)), n, "each pod writes its own folder")
        mc, mmount, mclaim = container(merge)
        self.assertEqual(mclaim, claim_name)
        margv = self.command(mc, mmount, {})
        merged = margv[margv.index("--out") + 1]
        self.assertEqual(margv[margv.index("--merge") + 1:], outs, "the merge reads every shard")
        self.run_pod(margv, {})
        single = os.path.join(self.dir, "single")
        subprocess.run([PARASIM, "campaign", self.campaign, "--out", single, "--quiet"],
                       check=True, timeout=120)
        for table in ("runs.csv", "runs.h5", "summary.md"):
            with open(os.path.join(single, table), "rb") as a, \
                    open(os.path.join(merged, table), "rb") as b:
                self.assertTrue(a.read() == b.read(), f"{table} differs")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
