# Merges the shards of docker/campaign-job.yaml once that Job is complete: the whole campaign's
# runs.csv, runs.h5 and summary.md in /data/ard, byte for byte those of a run on one machine.
#   kubectl apply -f docker/campaign-merge-job.yaml
#   kubectl wait --for=condition=complete job/parasim-campaign-merge
# then copy /data/ard out of the volume (e.g. kubectl cp from a pod that mounts it).
apiVersion: batch/v1
kind: Job
metadata:
  name: parasim-campaign-merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 1000
      containers:
        - name: merge
          image: parasim:latest
          command: [parasim]
          args:
            - campaign
            - /opt/parasim/share/parasim/config/campaigns/ard_dispersions.yaml
            - --out
            - /data/ard
            - --failed-runs-ok
            - --quiet
            - --merge                   # one folder per shard: 0 to N - 1
            - /data/ard/shard-0
            - /data/ard/shard-1
            - /data/ard/shard-2
            - /data/ard/shard-3
          resources:
            requests: {cpu: "1", memory: 1Gi}
          volumeMounts:
            - {name: results, mountPath: /data}
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: parasim-campaign
