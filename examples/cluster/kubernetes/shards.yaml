# One pass of a sharded lumel bake as a Kubernetes Indexed Job: pod i bakes shard i of
# @SHARDS@ (`--shard auto` reads JOB_COMPLETION_INDEX, and the count from LUMEL_SHARD_COUNT)
# and writes its part beside the others on a shared volume. run.sh fills in the @…@ fields and
# chains the passes with merge.yaml; see docs/cluster.md.
apiVersion: batch/v1
kind: Job
metadata:
  name: lumel-@BAKE@-pass@PASS@
  labels: { app: lumel, bake: "@BAKE@" }
spec:
  completionMode: Indexed
  completions: @SHARDS@
  parallelism: @SHARDS@
  # A failed or evicted shard is retried on its own (Kubernetes 1.29 and later); the others
  # keep their parts.
  backoffLimitPerIndex: 2
  template:
    metadata:
      labels: { app: lumel, bake: "@BAKE@" }
    spec:
      restartPolicy: Never
      containers:
        - name: lumel
          image: @IMAGE@
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mkdir -p /data/@BAKE@ &&
              lumel bake "$SCENE" --bounces @BOUNCES@ @FLAGS@ --quiet --shard auto @PREVIOUS@
              -o /data/@BAKE@/pass@PASS@-$JOB_COMPLETION_INDEX.lumelpart
          env:
            - name: SCENE
              value: "@SCENE@"
            - name: LUMEL_SHARD_COUNT
              value: "@SHARDS@"
          resources:
            requests: { cpu: "@CPUS@", memory: 2Gi }
            limits: { cpu: "@CPUS@" }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: @CLAIM@ }
