# acf sweep as a Kubernetes Indexed Job: pod K-1 (JOB_COMPLETION_INDEX, 0-based) flies
# shard K/N of the sweep into /results/sweep/shard-K/ (part.json and the bag) on a
# volume all pods share. completions and parallelism are N, and N is also written in
# the command (--shard .../4): change the three together.
#
# The image is one you build: the release binaries of this repository
# (`cargo build --release --workspace`) in /opt/acf-rotor/target/release/ and its
# params/ in /opt/acf-rotor/params/. The shards run --in-process: no DDS, no network.
# The claim acf-results must be ReadWriteMany (every pod writes into it).
#
#   kubectl apply -f deploy/kubernetes/sweep_indexed_job.yaml
#
# The merge step: Kubernetes does not start one Job after another, so wait for this
# one, then create the merge Job (sweep_merge_job.yaml, `acf sweep merge` of every
# part into /results/sweep/merged/):
#
#   kubectl wait --for=condition=complete job/acf-sweep-shards --timeout=24h
#   kubectl create -f deploy/kubernetes/sweep_merge_job.yaml
#
# A shard that fails is retried (backoffLimitPerIndex, Kubernetes 1.29 or later) from a
# clean directory; one that keeps failing fails the Job, and the merge would refuse
# the missing part.
apiVersion: batch/v1
kind: Job
metadata:
  name: acf-sweep-shards
  labels:
    app: acf-sweep
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 1
  template:
    metadata:
      labels:
        app: acf-sweep
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: acf-rotor:latest
          workingDir: /opt/acf-rotor
          command:
            - /bin/sh
            - -c
            - |
              set -eu
              K=$((JOB_COMPLETION_INDEX + 1))
              rm -rf "/results/sweep/shard-$K"
              mkdir -p /results/sweep
              exec ./target/release/acf sweep params/table2_correlation_rotor.yaml \
                --in-process --workers 2 --quiet \
                --shard "$K/4" --out "/results/sweep/shard-$K"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: acf-results
