# acf paper as a Kubernetes Indexed Job: pod K-1 (JOB_COMPLETION_INDEX, 0-based) flies
# shard K/N of the paper's cases into /results/paper/ (its runs under runs/ and its
# part-K-of-N.json) on a volume all pods share. completions and parallelism are N, and
# N is also written in the command (--shard .../4): change the three together. The
# paper's six cases take 1 to 15 minutes each on 2 cores.
#
# The image is one you build: the release binaries of this repository
# (`cargo build --release --workspace`) in /opt/acf-rotor/target/release/ and its
# params/ in /opt/acf-rotor/params/. The cases run --in-process: no DDS, no network.
# The claim acf-results must be ReadWriteMany (every pod writes into it).
#
#   kubectl apply -f deploy/kubernetes/paper_indexed_job.yaml
#
# The merge step: Kubernetes does not start one Job after another, so wait for this
# one, then create the merge Job (paper_merge_job.yaml, `acf paper merge` of every part
# into /results/paper/paper.md and paper.json):
#
#   kubectl wait --for=condition=complete job/acf-paper-shards --timeout=24h
#   kubectl create -f deploy/kubernetes/paper_merge_job.yaml
apiVersion: batch/v1
kind: Job
metadata:
  name: acf-paper-shards
  labels:
    app: acf-paper
spec:
  completionMode: Indexed
  completions: 4
  parallelism: 4
  backoffLimitPerIndex: 1
  template:
    metadata:
      labels:
        app: acf-paper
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
              mkdir -p /results/paper
              exec ./target/release/acf paper --shard "$K/4" --out /results/paper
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
