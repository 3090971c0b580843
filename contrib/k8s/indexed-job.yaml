# A chaoslab batch as a Kubernetes Indexed Job: `completions` tasks, each with its
# JOB_COMPLETION_INDEX (set by Kubernetes in Indexed mode) and the same count given as
# --task-count, writing its shard file into one shared volume. The image is yours: any image with
# the chaoslab binary (e.g. `cargo install --path .` into a Debian slim image).
#
#   kubectl apply -f contrib/k8s/indexed-job.yaml
#   kubectl get job chaoslab-sweep -w                 # watch: COMPLETIONS 16/16
#   kubectl logs job/chaoslab-sweep                   # one pod's note
# then merge, from any pod or machine that mounts the volume:
#   chaoslab sweep swimmer --grid … (the same arguments) --out /out/mu-tau --merge
apiVersion: batch/v1
kind: Job
metadata:
  name: chaoslab-sweep
spec:
  completionMode: Indexed
  completions: 16          # must equal --task-count below
  parallelism: 16
  backoffLimitPerIndex: 2  # a failed index is retried alone; it resumes its own shard file
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: chaoslab
          image: registry.example/chaoslab:latest
          command: ["chaoslab"]
          args:
            - sweep
            - swimmer
            - --grid
            - controller.mu_c=0.1:0.4:7
            - --grid
            - controller.tau_e_cycles=2,5,10
            - --seeds
            - "30"
            - --cycles
            - "1500"
            - --task-count
            - "16"
            - --jobs
            - "1"
            - --quiet
            - --out
            - /out/mu-tau
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: chaoslab-out   # ReadWriteMany: every pod writes into the same folder
