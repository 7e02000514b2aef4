# The merge step of paper_indexed_job.yaml: `acf paper merge` of every shard's part
# into /results/paper/paper.md, paper.json and the plots, created once the Indexed Job
# has completed:
#
#   kubectl wait --for=condition=complete job/acf-paper-shards --timeout=24h
#   kubectl create -f deploy/kubernetes/paper_merge_job.yaml
#
# The merge refuses, naming the part file, a missing or duplicate shard and parts of
# another N.
apiVersion: batch/v1
kind: Job
metadata:
  name: acf-paper-merge
  labels:
    app: acf-paper
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: acf-paper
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
              exec ./target/release/acf paper merge /results/paper/part-*-of-4.json \
                --out /results/paper
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: acf-results
