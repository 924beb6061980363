# ariso on Kubernetes: replicas of ariso-server as a StatefulSet (stable
# names, one cache each), the catalog in a ConfigMap, the volumes mounted
# read-only, gRPC probes on grpc.health.v1, and ingress-nginx in front with
# consistent hashing on the volume (x-ariso-volume), so each volume's
# caches stay warm on one replica.
#   kubectl apply -f deploy/k8s/ariso.yaml
# The image is deploy/Containerfile's. Memory requests: the volumes'
# samples + --cache-mb + --work-mb + 10 % (docs/reliability.md); here
# volumes up to 1 GiB, 4096 + 4096 MiB.
apiVersion: v1
kind: ConfigMap
metadata:
  name: ariso-catalog
  labels: {app: ariso}
data:
  catalog.toml: |
    # Paths are relative to this file's folder: /etc/ariso; the volumes are
    # mounted at /data.
    [[volume]]
    id = "torus"
    path = "synth:torus:128"
    isovalue = 0.0
    description = "ring R 0.55, r 0.25 around z, 128^3"

    [[volume]]
    id = "head"
    path = "/data/ct_head_cranium0051.nrrd"
    isovalue = 300
    description = "clinical CT head, 256x256x108"
---
# Headless: stable per-replica names (ariso-0.ariso, ...).
apiVersion: v1
kind: Service
metadata:
  name: ariso
  labels: {app: ariso}
spec:
  clusterIP: None
  selector: {app: ariso}
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: ariso
  labels: {app: ariso}
spec:
  serviceName: ariso
  replicas: 3
  selector:
    matchLabels: {app: ariso}
  template:
    metadata:
      labels: {app: ariso}
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
      terminationGracePeriodSeconds: 15
      containers:
        - name: ariso-server
          image: ariso-server:latest
          args:
            - --listen=0.0.0.0:50051
            - --catalog=/etc/ariso/catalog.toml
            - --cache-mb=4096
            - --work-mb=4096
            - --max-inflight=4
            - --queue=64
          ports:
            - name: grpc
              containerPort: 50051
          # While the server loads its volumes, health answers NOT_SERVING
          # and the probes fail; the startup probe allows 10 minutes of it.
          startupProbe:
            grpc: {port: 50051}
            periodSeconds: 5
            failureThreshold: 120
          readinessProbe:
            grpc: {port: 50051}
            periodSeconds: 5
          livenessProbe:
            grpc: {port: 50051}
            periodSeconds: 10
            failureThreshold: 3
          resources:
            requests: {cpu: "2", memory: 9Gi}
            limits: {memory: 10Gi}
          volumeMounts:
            - name: catalog
              mountPath: /etc/ariso
              readOnly: true
            - name: volumes
              mountPath: /data
              readOnly: true
      volumes:
        - name: catalog
          configMap: {name: ariso-catalog}
        - name: volumes
          persistentVolumeClaim:
            claimName: ariso-volumes
            readOnly: true
---
# The volumes' files, shared read-only by every replica.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: ariso-volumes
  labels: {app: ariso}
spec:
  accessModes: [ReadOnlyMany]
  resources:
    requests: {storage: 20Gi}
---
# ingress-nginx routes by the hash of x-ariso-volume to the replicas'
# endpoints, over gRPC (HTTP/2 with TLS at the ingress).
apiVersion: networking.k8s.io/v1
kind: Ingress
metadata:
  name: ariso
  labels: {app: ariso}
  annotations:
    nginx.ingress.kubernetes.io/backend-protocol: "GRPC"
    nginx.ingress.kubernetes.io/upstream-hash-by: "$http_x_ariso_volume"
    nginx.ingress.kubernetes.io/proxy-read-timeout: "600"
    nginx.ingress.kubernetes.io/proxy-send-timeout: "600"
spec:
  ingressClassName: nginx
  tls:
    - hosts: [ariso.example.org]
      secretName: ariso-tls
  rules:
    - host: ariso.example.org
      http:
        paths:
          - path: /
            pathType: Prefix
            backend:
              service:
                name: ariso
                port: {name: grpc}
