# Merges the shards written by sweep-job.yaml into /data/sweep-fig7/merged (every variant's
# CSV and summary, sweep.json, sweep.csv). Apply once job/arns-fig7 is complete; a missing,
# duplicate or foreign shard fails the pod with exit 2 and a message naming the files.
apiVersion: batch/v1
kind: Job
metadata:
  name: arns-fig7-merge
spec:
  completions: 1
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: arns-sim:latest
          imagePullPolicy: IfNotPresent
          command:
            - arns
            - sweep-merge
            - /data/sweep-fig7/merged
            - /data/sweep-fig7/shards
          resources:
            requests:
              cpu: 100m
              memory: 64Mi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: arns-sweep
