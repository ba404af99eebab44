# The barrier after one pass of a sharded lumel bake: merges the pass's parts into the state
# the next pass reads, or after the last pass into the .glb and its lightmaps. run.sh fills in
# the @…@ fields once the pass's Indexed Job (shards.yaml) is complete.
apiVersion: batch/v1
kind: Job
metadata:
  name: lumel-@BAKE@-merge@PASS@
  labels: { app: lumel, bake: "@BAKE@" }
spec:
  backoffLimit: 2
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
            - lumel merge /data/@BAKE@/pass@PASS@-*.lumelpart --quiet -o @OUTPUT@
          resources:
            requests: { cpu: "@CPUS@", memory: 4Gi }
          volumeMounts:
            - { name: data, mountPath: /data }
      volumes:
        - name: data
          persistentVolumeClaim: { claimName: @CLAIM@ }
