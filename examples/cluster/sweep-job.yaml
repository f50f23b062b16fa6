# Fig. 7's family as a Kubernetes Indexed Job: 3 pods, one shard each (JOB_COMPLETION_INDEX
# = K, ARNS_SHARD_COUNT = N = completions), writing to a shared volume; merge-job.yaml then
# merges the shards. The plan (the `--set` arguments) is the one of sweep.sbatch.
#   kubectl apply -f sweep-job.yaml
#   kubectl wait --for=condition=complete --timeout=1h job/arns-fig7
#   kubectl apply -f merge-job.yaml
# The image is built from the Containerfile beside this file (see README.md).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: arns-sweep
spec:
  # Every pod of the Job writes its shard here, possibly from different nodes.
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: arns-fig7
spec:
  completionMode: Indexed
  completions: 3
  parallelism: 3
  # A failed pod is retried; a retried shard reuses the variants it had completed.
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: sweep
          image: arns-sim:latest
          imagePullPolicy: IfNotPresent
          command:
            - arns
            - sweep
            - paper-fig7
            - --set
            - arns.control.classes[2].k_q.p=0.01,0.02,0.04
            - --set
            - arns.control.classes[2].q_recovery_accel_rad_per_s2=0.001,0.002
            - --set
            - duration_s=4
            - --shard
            - auto
            - --jobs
            - "1"
            - --out
            - /data/sweep-fig7/shards
          env:
            # Must equal `completions`: the pod sees its index, not the Job's size.
            - name: ARNS_SHARD_COUNT
              value: "3"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              memory: 512Mi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: arns-sweep
