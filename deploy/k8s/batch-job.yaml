# A myodyn batch as a Kubernetes Indexed Job: pod JOB_COMPLETION_INDEX of MYODYN_SHARDS runs
# the trials k with k mod N = index, into the shared volume; then run the merge once:
#   kubectl apply -f deploy/k8s/batch-job.yaml
#   kubectl wait --for=condition=complete job/myodyn-batch --timeout=2h
#   kubectl run myodyn-merge --rm -i --image=myodyn:0.1 --overrides='…same volume…' -- batch --merge /data/results
# completions and MYODYN_SHARDS must be equal. A failed pod is retried (backoffLimitPerIndex)
# and resumes where it stopped.
apiVersion: batch/v1
kind: Job
metadata:
  name: myodyn-batch
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: myodyn
          image: myodyn:0.1
          args: ["batch", "/data/manifest.toml", "--out", "/data/results", "--jobs", "2", "--timeout-s", "600"]
          env:
            - name: MYODYN_SHARDS
              value: "8"
          resources:
            requests: { cpu: "2", memory: "1Gi" }
            limits: { cpu: "2", memory: "1Gi" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: myodyn-data   # ReadWriteMany: every pod writes its trials here
