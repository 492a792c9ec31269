# A parasim campaign as a Kubernetes Indexed Job (docs/campaign.md, "On a cluster"): N pods, pod
# K running `parasim campaign --shard K/N` with K read from JOB_COMPLETION_INDEX (set by the Job
# controller in every pod of an Indexed Job), each writing /data/ard/shard-K on a volume that
# every pod mounts. When the Job is complete, docker/campaign-merge-job.yaml merges the shards:
#   kubectl apply -f docker/campaign-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/parasim-campaign-shards
#   kubectl apply -f docker/campaign-merge-job.yaml
# The image is docker/Dockerfile's (push it where the cluster pulls from and name it in
# `image:`). To change the number of shards, change `completions`, the N of `--shard` and the
# merge job's list of folders together. A shard whose runs partly failed still completes
# (--failed-runs-ok: the failures are rows of the tables); a pod that fails is retried with the
# same index, and redoes only the runs its folder's journal does not hold (runs.partial.csv).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: parasim-campaign
spec:
  accessModes: [ReadWriteMany]          # every shard's pod and the merge mount it
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: parasim-campaign-shards
spec:
  completionMode: Indexed
  completions: 4                        # N: the number of shards
  parallelism: 4                        # pods at once
  backoffLimit: 8
  template:
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 1000                   # the image's user `parasim` writes to the volume
      containers:
        - name: shard
          image: parasim:latest
          command: [parasim]
          args:
            - campaign
            - /opt/parasim/share/parasim/config/campaigns/ard_dispersions.yaml
            - --out
            - /data/ard/shard-$(JOB_COMPLETION_INDEX)
            - --shard
            - JOB_COMPLETION_INDEX/4    # K from the variable, N = completions
            - --jobs
            - "2"                       # = the CPU limit (the container sees the node's cores)
            - --failed-runs-ok
            - --quiet
          resources:
            requests: {cpu: "2", memory: 1Gi}
            limits: {cpu: "2", memory: 2Gi}
          volumeMounts:
            - {name: results, mountPath: /data}
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: parasim-campaign
