# deploy/k8s/base/deployment.yaml: the render server replicas. Each replica
# holds the ponds that the Ingress hashes to it (ingress.yaml); see docs/deploy.md
# for what one replica holds.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: pond
spec:
  replicas: 2
  revisionHistoryLimit: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: pond
      app.kubernetes.io/component: server
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: pond
        app.kubernetes.io/component: server
    spec:
      # The server stops within shutdown_grace_s (4.5 s) of SIGTERM; preStop
      # waits first so the ingress drops the endpoint before it stops accepting.
      terminationGracePeriodSeconds: 20
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: pond
              app.kubernetes.io/component: server
      containers:
        - name: pond
          image: pond
          imagePullPolicy: IfNotPresent
          args: ["serve", "--listen", "0.0.0.0:8080", "--web", "/opt/pond/web"]
          env:
            # The token every replica shares (a browser's page and its /ws may
            # reach different replicas). Without it a pod on 0.0.0.0 would make
            # one of its own; without the Secret the pod does not start. Make it
            # once: kubectl create secret generic pond-token \
            #            --from-literal=token="$(openssl rand -hex 16)"
            - name: POND_TOKEN
              valueFrom:
                secretKeyRef:
                  name: pond-token
                  key: token
            # CPU nodes: the CPU backend. `auto` would pick GL on Mesa's llvmpipe,
            # 25x slower here (pond bench, splat at grid 256: 43 ms vs 1082 ms).
            - name: POND_BACKEND
              value: cpu
            # llvmpipe starts one thread per node CPU unless told: match the limit.
            - name: LP_NUM_THREADS
              valueFrom:
                resourceFieldRef:
                  containerName: pond
                  resource: limits.cpu
                  divisor: "1"
          ports:
            - name: http
              containerPort: 8080
              protocol: TCP
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /livez
              port: http
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          startupProbe:
            httpGet:
              path: /livez
              port: http
            periodSeconds: 2
            failureThreshold: 30
          lifecycle:
            preStop:
              exec:
                command: ["sleep", "5"]
          resources:
            requests:
              cpu: "2"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 2Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 256Mi
