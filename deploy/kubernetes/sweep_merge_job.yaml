# The merge step of sweep_indexed_job.yaml: `acf sweep merge` of every shard's
# part.json into /results/sweep/merged/ (sweep.json, bag, plots), created once the
# Indexed Job has completed:
#
#   kubectl wait --for=condition=complete job/acf-sweep-shards --timeout=24h
#   kubectl create -f deploy/kubernetes/sweep_merge_job.yaml
#
# The merge refuses, naming the part file, a missing or duplicate shard, parts of
# another N, and parts of another sweep.
apiVersion: batch/v1
kind: Job
metadata:
  name: acf-sweep-merge
  labels:
    app: acf-sweep
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: acf-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: acf-rotor:latest
          workingDir: /opt/acf-rotor
          command:
            - /bin/sh
            - -c
            - |
              set -eu
              exec ./target/release/acf sweep merge /results/sweep/shard-*/part.json \
                --out /results/sweep/merged
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: acf-results
